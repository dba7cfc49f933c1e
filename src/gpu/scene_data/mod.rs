//! The scene as the shaders read it: geometry flattened into ABI vertices and indices, and the
//! per-frame objects, materials, lights and uniforms.  Pure data conversion, no device: both
//! renderers (the compute path and the native baseline) build their uploads from here.
//!
//! - [`geometry`]: the distinct meshes, flattened and stored once;
//! - [`chunks`]: the sets of triangles on the device at one time;
//! - [`convert`]: lights into their ABI form;
//! - [`specialize`]: the specialization key of a scene;
//! - [`cull`]: whole objects outside the view frustum.

mod chunks;
mod convert;
mod cull;
mod geometry;
mod specialize;

pub(super) use chunks::{Chunk, ChunkLimits, CHUNK_BLOCK};
pub(super) use convert::light_gpu;
use convert::v4;
pub(super) use cull::sphere_outside;
pub(super) use geometry::Geometry;
pub(super) use specialize::{mask, one_material, spec_key};

use super::pipeline::{SpecKey, GENERAL};
use super::skips::Skips;
use crate::abi::*;
use crate::raster;
use crate::scene::shadow::ShadowView;
use crate::scene::{Antialias, Scene, Shading, TextureFilter, PBR_MIN_ROUGHNESS};

/// The per-frame part of the scene: what the shaders read besides the geometry.
pub(super) struct SceneData {
    pub(super) frame: FrameUniforms,
    pub(super) objects: Vec<ObjectGpu>,
    pub(super) materials: Vec<MaterialGpu>,
    pub(super) lights: Vec<LightGpu>,
    /// The background as the shader's packUnorm4x8 would write it.
    pub(super) background_rgba8: u32,
    /// The objects to draw, in order: all but those culled whole (all with the mesh-frustum
    /// skip off).
    pub(super) visible: Vec<usize>,
    /// Triangles of objects culled whole by their bounding sphere.
    pub(super) culled_triangles: u64,
    /// Objects culled whole.
    pub(super) culled_objects: u64,
    /// Specialization of the lighting stages.
    pub(super) spec: SpecKey,
}

impl SceneData {
    /// The scene through its camera, at `width` x `height`.
    pub(super) fn new(
        scene: &Scene,
        geometry: &Geometry,
        skips: Skips,
        width: u32,
        height: u32,
    ) -> Self {
        Self::build(scene, geometry, skips, width, height, None)
    }

    /// The scene as shadow map `view` sees it, at `size` x `size`: depth only, every material
    /// two-sided (a map holds the nearest surface whichever way it faces), no lights, no
    /// wireframe, one sample per texel (the lookup compares against one depth per texel).
    pub(super) fn shadow_map(
        scene: &Scene,
        geometry: &Geometry,
        skips: Skips,
        view: &ShadowView,
        size: u32,
    ) -> Self {
        Self::build(scene, geometry, skips, size, size, Some(view))
    }

    fn build(
        scene: &Scene,
        geometry: &Geometry,
        skips: Skips,
        width: u32,
        height: u32,
        map: Option<&ShadowView>,
    ) -> Self {
        // A shadow map's view: the light's camera, its own projection when perspective (square
        // maps), the fitted orthographic one otherwise.
        let view_proj = match map {
            None => scene.view_projection(width, height),
            Some(v) if v.ortho => v.view_proj,
            Some(v) => v.camera.projection(width as f32 / height as f32) * v.camera.view(),
        };
        let viewer = map.map_or(scene.camera.viewer(), |v| v.camera.eye.extend(1.0));
        let depth_only = map.is_some();
        let no_lights: &[crate::scene::Light] = &[];
        let scene_lights = if depth_only {
            no_lights
        } else {
            &scene.lights[..]
        };
        let wireframe = if depth_only { None } else { scene.wireframe };
        let antialias = if depth_only {
            Antialias::default()
        } else {
            scene.antialias
        };
        let mut objects = Vec::with_capacity(scene.objects.len());
        let mut visible = Vec::with_capacity(scene.objects.len());
        let mut culled_triangles = 0;
        let mut culled_objects = 0;
        let ndc = raster::ndc_scale(width, height);
        let sides = if skips.triangle_frustum {
            [1.0, 1.0]
        } else {
            [ndc[2], ndc[3]]
        };
        // Objects whose material has maps that do not apply to them (no texture coordinates)
        // use a copy of the material without maps, appended after the scene's.
        let mut untextured: Vec<(usize, u32)> = Vec::new();
        for (i, (o, range)) in scene.objects.iter().zip(&geometry.objects).enumerate() {
            let nm = o.normal_matrix();
            let material = &scene.materials[o.material];
            let material_index = if material.maps.any() && !super::textures::maps_apply(o, material)
            {
                let next = (scene.materials.len() + untextured.len()) as u32;
                match untextured.iter().find(|(m, _)| *m == o.material) {
                    Some(&(_, copy)) => copy,
                    None => {
                        untextured.push((o.material, next));
                        next
                    }
                }
            } else {
                o.material as u32
            };
            let mvp = view_proj * o.transform;
            objects.push(ObjectGpu {
                mvp: mvp.to_cols_array_2d(),
                model: o.transform.to_cols_array_2d(),
                normal0: v4(nm.x_axis, 0.0),
                normal1: v4(nm.y_axis, 0.0),
                normal2: v4(nm.z_axis, 0.0),
                material: material_index,
                flags: mask([
                    (!(material.two_sided || depth_only), OBJECT_CULL_BACK),
                    (
                        raster::material_alpha_threshold(material) > 0,
                        OBJECT_CUTOUT,
                    ),
                ]),
                pad0: 0,
                pad1: 0,
            });
            if skips.mesh_frustum && sphere_outside(&mvp, range.center, range.radius, sides) {
                culled_triangles += range.triangles as u64;
                culled_objects += 1;
                continue;
            }
            visible.push(i);
        }
        let materials: Vec<MaterialGpu> = scene
            .materials
            .iter()
            .map(|m| (m, super::textures::map_bits(m)))
            .chain(untextured.iter().map(|&(m, _)| (&scene.materials[m], 0)))
            .map(|(m, map_bits)| MaterialGpu {
                // pbr: the base colour, metalness, roughness and emission where Phong's k_d, k_s
                // and n would be (SHADING_PBR).
                ka: v4(
                    m.ambient,
                    if m.shading == Shading::Pbr {
                        m.pbr.metallic
                    } else {
                        0.0
                    },
                ),
                kd: match m.shading {
                    Shading::Pbr => v4(m.pbr.base_color, m.pbr.roughness.max(PBR_MIN_ROUGHNESS)),
                    _ => v4(m.diffuse, 0.0),
                },
                ks: match m.shading {
                    Shading::Pbr => v4(m.pbr.emission, 0.0),
                    _ => v4(m.specular, m.shininess),
                },
                mode: [
                    match m.shading {
                        Shading::Flat => SHADING_FLAT,
                        Shading::Gouraud => SHADING_GOURAUD,
                        Shading::Phong => SHADING_PHONG,
                        Shading::Toon { .. } => SHADING_TOON,
                        Shading::Pbr => SHADING_PBR,
                    },
                    (if m.blinn { MATERIAL_BLINN } else { 0 })
                        | raster::material_alpha_threshold(m) << MATERIAL_ALPHA_SHIFT,
                    match m.shading {
                        Shading::Toon { bands } => bands,
                        _ => 0,
                    },
                    // Only per-pixel shading applies maps.
                    if m.shading.per_pixel() { map_bits } else { 0 },
                ],
            })
            .collect();
        let lights = scene_lights.iter().map(light_gpu).collect();
        let (tiles_x, tiles_y) = raster::tile_grid(width, height);
        let one = one_material(&objects);
        let only: MaterialGpu = one
            .and_then(|k| materials.get(k as usize).copied())
            .unwrap_or_default();
        let frame = FrameUniforms {
            width,
            height,
            tiles_x,
            tiles_y,
            light_count: scene_lights.len() as u32,
            vertex_count: geometry.vertex_count,
            triangle_count: geometry.triangle_count,
            ndc_scale: raster::ndc_scale(width, height),
            ambient: v4(scene.ambient, 0.0),
            background: scene.background.to_array(),
            eye: viewer.to_array(),
            wire_mode: match wireframe {
                None => WIRE_OFF,
                Some(w) if w.alone => WIRE_ALONE,
                Some(_) => WIRE_OVER,
            },
            wire: wireframe.map_or([0.0; 4], |w| v4(w.color, w.width)),
            samples: antialias.samples,
            sample_positions: raster::packed_sample_positions(antialias.samples),
            sample_box: raster::sample_box(antialias.samples),
            sample_mode: [
                mask([
                    (antialias.per_sample, SAMPLE_SHADE_EACH),
                    (antialias.merge_surfaces, SAMPLE_MERGE_SURFACES),
                ]),
                0,
                0,
                0,
            ],
            texture_filter: match scene.texture_filter {
                TextureFilter::Nearest => FILTER_NEAREST,
                TextureFilter::Bilinear => FILTER_BILINEAR,
                TextureFilter::Trilinear => FILTER_TRILINEAR,
                TextureFilter::Anisotropic => FILTER_ANISOTROPIC,
            },
            material_ka: only.ka,
            material_kd: only.kd,
            material_ks: only.ks,
            material_mode: only.mode,
            object_mvp: objects.first().map_or([[0.0; 4]; 4], |o| o.mvp),
            object_model: objects.first().map_or([[0.0; 4]; 4], |o| o.model),
            object_normal0: objects.first().map_or([0.0; 4], |o| o.normal0),
            object_normal1: objects.first().map_or([0.0; 4], |o| o.normal1),
            object_normal2: objects.first().map_or([0.0; 4], |o| o.normal2),
            object_info: objects
                .first()
                .map_or([0; 4], |o| [o.material, o.flags, 0, 0]),
            skips: mask([
                (skips.backface, SKIP_BACKFACE),
                (skips.triangle_frustum, SKIP_TRI_FRUSTUM),
                (skips.degenerate, SKIP_DEGENERATE),
                (skips.empty_tiles, SKIP_EMPTY_TILES),
                (skips.covered_tiles, SKIP_COVERED_TILES),
                (skips.small_triangles, SKIP_SMALL_TRIANGLES),
            ]),
            ..Default::default()
        };
        let b = scene.background.as_dvec4();
        let background_rgba8 = u32::from_le_bytes([b.x, b.y, b.z, b.w].map(raster::to_unorm8));
        SceneData {
            background_rgba8,
            frame,
            objects,
            materials,
            lights,
            visible,
            culled_triangles,
            culled_objects,
            spec: if skips.specialization {
                let dense = scene.triangle_count() as u64
                    * crate::gpu::skips::MICRO_PIXELS_PER_TRIANGLE
                    >= width as u64 * height as u64;
                spec_key(scene, depth_only)
                    | mask([
                        (one.is_none(), 1u64 << SPEC_MATERIALS_VARY),
                        (skips.micro_triangles && dense, 1u64 << SPEC_MICRO),
                    ])
            } else {
                GENERAL
            },
        }
    }
}

impl SceneData {
    /// This view's data with the chunks it streams through: one unless `limits` is set (then
    /// at least one block and the widest block window each, see [`Geometry::chunk_floor`]).
    /// The per-frame buffers hold the largest chunk.
    pub(super) fn chunked(
        mut self,
        geometry: &Geometry,
        limits: Option<ChunkLimits>,
    ) -> (SceneData, Vec<Chunk>) {
        let limits = limits.map_or(ChunkLimits::NONE, |l| {
            let floor = geometry.chunk_floor();
            ChunkLimits {
                triangles: l.triangles.max(floor.triangles),
                vertices: l.vertices.max(floor.vertices),
            }
        });
        let chunks = geometry.chunks(&self.visible, limits);
        self.frame.vertex_count = chunks.iter().map(|c| c.vertex_slots).max().unwrap_or(0);
        self.frame.triangle_count = chunks.iter().map(|c| c.span).max().unwrap_or(0);
        let chunks = if chunks.is_empty() {
            vec![Chunk::default()]
        } else {
            chunks
        };
        (self, chunks)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{procedural, Camera, Material};
    use glam::{Mat4, Vec3};

    #[test]
    fn one_material_and_one_object_are_read_from_the_uniforms() {
        let mut scene = Scene::new(Camera::default());
        let data = |scene: &Scene| {
            let (geometry, ..) = Geometry::build(scene);
            SceneData::new(scene, &geometry, Skips::DEFAULT, 64, 48)
        };
        assert_eq!(one_material(&[]), None, "no objects: the general variant");
        let red = scene.add_material(Material::plastic(Vec3::X));
        let blue = scene.add_material(Material::plastic(Vec3::Z));
        scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, blue);
        scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, blue);
        let d = data(&scene);
        assert_eq!(one_material(&d.objects), Some(blue as u32));
        assert_eq!(d.spec & (1 << SPEC_MATERIALS_VARY), 0);
        assert_eq!(d.frame.material_kd, d.materials[blue].kd);
        assert_eq!(d.frame.material_mode, d.materials[blue].mode);
        scene.objects[0].material = red;
        let d = data(&scene);
        assert_eq!(one_material(&d.objects), None);
        assert_ne!(d.spec & (1 << SPEC_MATERIALS_VARY), 0);
        // One object: its matrices are uniforms too.
        assert_ne!(spec_key(&scene, false) & (1 << SPEC_OBJECTS_VARY), 0);
        scene.objects.truncate(1);
        assert_eq!(spec_key(&scene, false) & (1 << SPEC_OBJECTS_VARY), 0);
        let (geometry, ..) = Geometry::build(&scene);
        let d = SceneData::new(&scene, &geometry, Skips::DEFAULT, 64, 48);
        assert_eq!(d.frame.object_mvp, d.objects[0].mvp);
        assert_eq!(d.frame.object_normal2, d.objects[0].normal2);
    }
}
