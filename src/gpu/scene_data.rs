//! The scene as the shaders read it: geometry flattened into ABI vertices and indices, and the
//! per-frame objects, materials, lights and uniforms.  Pure data conversion, no device: both
//! renderers (the compute path and the native baseline) build their uploads from here.

use super::pipeline::{SpecKey, GENERAL};
use super::skips::Skips;
use crate::abi::*;
use crate::raster;
use crate::scene::{Light, Mesh, Scene, Shading};

/// The scene's geometry as uploaded, kept while its meshes do not change
/// ([`Skips::geometry_cache`]).
pub(super) struct Geometry {
    /// The meshes uploaded, in object order: the cache key, compared in full every frame.
    pub(super) meshes: Vec<Mesh>,
    /// Per object: where its vertices and triangles lie and its bounding sphere.
    pub(super) objects: Vec<ObjectRange>,
    pub(super) vertex_count: u32,
    pub(super) triangle_count: u32,
}

/// One object's slice of the geometry buffers, and its object-space bounding sphere.
#[derive(Clone, Copy)]
pub(super) struct ObjectRange {
    pub(super) first_vertex: u32,
    pub(super) vertices: u32,
    pub(super) first_triangle: u32,
    pub(super) triangles: u32,
    pub(super) center: glam::Vec3,
    pub(super) radius: f32,
}

/// A run of consecutive objects that are dispatched: [first, first + count) of the vertices
/// and of the triangles.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Run {
    pub(super) first_vertex: u32,
    pub(super) vertices: u32,
    pub(super) first_triangle: u32,
    pub(super) triangles: u32,
}

/// The per-frame part of the scene: what the shaders read besides the geometry.
pub(super) struct SceneData {
    pub(super) frame: FrameUniforms,
    pub(super) objects: Vec<ObjectGpu>,
    pub(super) materials: Vec<MaterialGpu>,
    pub(super) lights: Vec<LightGpu>,
    /// The background as the shader's packUnorm4x8 would write it.
    pub(super) background_rgba8: u32,
    /// The runs of objects to dispatch (all objects with the mesh-frustum skip off).
    pub(super) runs: Vec<Run>,
    /// Triangles of objects culled whole by their bounding sphere.
    pub(super) culled_triangles: u64,
    /// Objects culled whole.
    pub(super) culled_objects: u64,
    /// Specialization of the lighting stages.
    pub(super) spec: SpecKey,
}

fn v4(v: glam::Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

pub(super) fn light_gpu(light: &Light) -> LightGpu {
    match *light {
        Light::Point {
            position,
            intensity,
            attenuation,
        } => LightGpu {
            position: v4(position, 1.0),
            intensity: v4(intensity, 0.0),
            attenuation: v4(attenuation, 0.0),
            kind: LIGHT_POINT,
            ..Default::default()
        },
        Light::Spot {
            position,
            direction,
            cutoff,
            exponent,
            intensity,
            attenuation,
        } => LightGpu {
            position: v4(position, 1.0),
            direction: v4(direction.normalize(), cutoff.cos()),
            intensity: v4(intensity, exponent),
            attenuation: v4(attenuation, 0.0),
            kind: LIGHT_SPOT,
            ..Default::default()
        },
        Light::Directional {
            direction,
            intensity,
        } => LightGpu {
            direction: v4(direction.normalize(), 0.0),
            intensity: v4(intensity, 0.0),
            kind: LIGHT_DIRECTIONAL,
            ..Default::default()
        },
    }
}

impl Geometry {
    /// Flattens the meshes of `scene` into vertices, indices and polygon-edge bits; with
    /// `keep`, a copy of the meshes is kept to recognise them in later frames.
    pub(super) fn build(
        scene: &Scene,
        keep: bool,
    ) -> (Geometry, Vec<VertexIn>, Vec<u32>, Vec<u32>) {
        let mut vertices = Vec::with_capacity(scene.vertex_count());
        let mut indices = Vec::with_capacity(scene.triangle_count() * 3);
        let mut edges = Vec::with_capacity(scene.triangle_count());
        let mut objects = Vec::with_capacity(scene.objects.len());
        for (i, o) in scene.objects.iter().enumerate() {
            let base = vertices.len() as u32;
            for (p, n) in o.mesh.positions.iter().zip(&o.mesh.normals) {
                vertices.push(VertexIn {
                    px: p.x,
                    py: p.y,
                    pz: p.z,
                    object: i as u32,
                    nx: n.x,
                    ny: n.y,
                    nz: n.z,
                    pad: 0,
                });
            }
            let first_triangle = (indices.len() / 3) as u32;
            indices.extend(o.mesh.triangles.iter().flatten().map(|&k| base + k));
            edges.extend((0..o.mesh.triangles.len()).map(|t| o.mesh.polygon_edge_flags(t) as u32));
            let (lo, hi) = o.mesh.bounds().unwrap_or_default();
            let center = (lo + hi) * 0.5;
            let radius = o
                .mesh
                .positions
                .iter()
                .map(|p| p.distance(center))
                .fold(0.0f32, f32::max);
            objects.push(ObjectRange {
                first_vertex: base,
                vertices: o.mesh.positions.len() as u32,
                first_triangle,
                triangles: o.mesh.triangles.len() as u32,
                center,
                radius,
            });
        }
        let geometry = Geometry {
            meshes: if keep {
                scene.objects.iter().map(|o| o.mesh.clone()).collect()
            } else {
                Vec::new()
            },
            objects,
            vertex_count: vertices.len() as u32,
            triangle_count: (indices.len() / 3) as u32,
        };
        (geometry, vertices, indices, edges)
    }

    /// Whether these are the meshes of `scene`, in order.
    pub(super) fn matches(&self, scene: &Scene) -> bool {
        self.meshes.len() == scene.objects.len()
            && self
                .meshes
                .iter()
                .zip(&scene.objects)
                .all(|(m, o)| *m == o.mesh)
    }
}

/// Whether the sphere (`center`, `radius`, object space) lies entirely outside one plane of the
/// view frustum of the clip matrix `mvp`: outside the near or far plane or beyond one side
/// (|x| <= sides.x w, |y| <= sides.y w), by a margin far above the f32 rounding of the clip
/// positions, so that every triangle of the object would have been culled by setup's own
/// per-triangle test.  The sides are the frustum's (1, 1) when setup tests them, else the
/// guard band's, against which setup then clips.
pub(super) fn sphere_outside(
    mvp: &glam::Mat4,
    center: glam::Vec3,
    radius: f32,
    sides: [f32; 2],
) -> bool {
    let m = mvp.as_dmat4();
    let row = |k: usize| m.row(k);
    let (sx, sy) = (sides[0] as f64, sides[1] as f64);
    let planes = [
        row(2),               // near: z >= 0
        row(3) - row(2),      // far: w - z >= 0
        row(3) * sx + row(0), // left: sx w + x >= 0
        row(3) * sx - row(0), // right
        row(3) * sy + row(1), // top
        row(3) * sy - row(1), // bottom
    ];
    let c = center.as_dvec3().extend(1.0);
    let r = radius as f64;
    planes.iter().any(|p| {
        let n = p.truncate().length();
        let d = p.dot(c);
        // Relative margin: 1e-4 of the plane's own scale at the sphere.
        let margin = 1e-4 * (n * (c.truncate().length() + r) + p.w.abs());
        n > 0.0 && d.is_finite() && d < -(n * r) - margin
    })
}

/// The specialization key of `scene`: which light kinds, terms and models it uses.
pub(super) fn spec_key(scene: &Scene) -> SpecKey {
    let lights = |f: fn(&Light) -> bool| scene.lights.iter().any(f);
    let materials = |f: &dyn Fn(&crate::scene::Material) -> bool| scene.materials.iter().any(f);
    let bits = [
        (SPEC_POINT, lights(|l| matches!(l, Light::Point { .. }))),
        (SPEC_SPOT, lights(|l| matches!(l, Light::Spot { .. }))),
        (
            SPEC_DIRECTIONAL,
            lights(|l| matches!(l, Light::Directional { .. })),
        ),
        (
            SPEC_SPECULAR,
            materials(&|m| m.specular != glam::Vec3::ZERO),
        ),
        (
            SPEC_ATTENUATION,
            lights(|l| match l {
                Light::Point { attenuation, .. } | Light::Spot { attenuation, .. } => {
                    *attenuation != glam::Vec3::X
                }
                Light::Directional { .. } => false,
            }),
        ),
        (SPEC_FLAT, materials(&|m| m.shading == Shading::Flat)),
        (SPEC_GOURAUD, materials(&|m| m.shading == Shading::Gouraud)),
        (
            SPEC_PHONG,
            materials(&|m| matches!(m.shading, Shading::Phong | Shading::Toon { .. })),
        ),
        (
            SPEC_TOON,
            materials(&|m| matches!(m.shading, Shading::Toon { .. })),
        ),
        (SPEC_WIRE, scene.wireframe.is_some()),
        (SPEC_BLINN, materials(&|m| m.blinn)),
        (
            SPEC_LIGHTS_SSBO,
            scene.lights.len() > MAX_UBO_LIGHTS as usize,
        ),
        (SPEC_MATERIALS_VARY, one_material(scene).is_none()),
        (SPEC_OBJECTS_VARY, scene.objects.len() != 1),
    ];
    mask(bits.map(|(id, on)| (on, 1 << id)))
}

/// The material index every object uses, if there are objects and they all use one.
pub(super) fn one_material(scene: &Scene) -> Option<usize> {
    let first = scene.objects.first()?.material;
    scene
        .objects
        .iter()
        .all(|o| o.material == first)
        .then_some(first)
}

/// The union of the masks whose flag is set.
pub(super) fn mask<const N: usize>(flags: [(bool, u32); N]) -> u32 {
    flags
        .iter()
        .filter(|(on, _)| *on)
        .fold(0, |bits, (_, bit)| bits | bit)
}

impl SceneData {
    pub(super) fn new(
        scene: &Scene,
        geometry: &Geometry,
        skips: Skips,
        width: u32,
        height: u32,
    ) -> Self {
        let mut objects = Vec::with_capacity(scene.objects.len());
        let mut runs: Vec<Run> = Vec::new();
        let mut culled_triangles = 0;
        let mut culled_objects = 0;
        let ndc = raster::ndc_scale(width, height);
        let sides = if skips.triangle_frustum {
            [1.0, 1.0]
        } else {
            [ndc[2], ndc[3]]
        };
        let mut extend_run = true;
        for (i, (o, range)) in scene.objects.iter().zip(&geometry.objects).enumerate() {
            let nm = o.normal_matrix();
            let material = &scene.materials[o.material];
            let mvp = raster::object_clip_matrix(scene, i, width, height);
            objects.push(ObjectGpu {
                mvp: mvp.to_cols_array_2d(),
                model: o.transform.to_cols_array_2d(),
                normal0: v4(nm.x_axis, 0.0),
                normal1: v4(nm.y_axis, 0.0),
                normal2: v4(nm.z_axis, 0.0),
                material: o.material as u32,
                flags: if material.two_sided {
                    0
                } else {
                    OBJECT_CULL_BACK
                },
                pad0: 0,
                pad1: 0,
            });
            if skips.mesh_frustum && sphere_outside(&mvp, range.center, range.radius, sides) {
                culled_triangles += range.triangles as u64;
                culled_objects += 1;
                extend_run = false;
                continue;
            }
            match runs.last_mut() {
                Some(run) if extend_run => {
                    run.vertices += range.vertices;
                    run.triangles += range.triangles;
                }
                _ => runs.push(Run {
                    first_vertex: range.first_vertex,
                    vertices: range.vertices,
                    first_triangle: range.first_triangle,
                    triangles: range.triangles,
                }),
            }
            extend_run = true;
        }
        let materials: Vec<MaterialGpu> = scene
            .materials
            .iter()
            .map(|m| MaterialGpu {
                ka: v4(m.ambient, 0.0),
                kd: v4(m.diffuse, 0.0),
                ks: v4(m.specular, m.shininess),
                mode: [
                    match m.shading {
                        Shading::Flat => SHADING_FLAT,
                        Shading::Gouraud => SHADING_GOURAUD,
                        Shading::Phong => SHADING_PHONG,
                        Shading::Toon { .. } => SHADING_TOON,
                    },
                    if m.blinn { MATERIAL_BLINN } else { 0 },
                    match m.shading {
                        Shading::Toon { bands } => bands,
                        _ => 0,
                    },
                    0,
                ],
            })
            .collect();
        let lights = scene.lights.iter().map(light_gpu).collect();
        let (tiles_x, tiles_y) = raster::tile_grid(width, height);
        let only: MaterialGpu = one_material(scene)
            .and_then(|k| materials.get(k).copied())
            .unwrap_or_default();
        let frame = FrameUniforms {
            width,
            height,
            tiles_x,
            tiles_y,
            light_count: scene.lights.len() as u32,
            vertex_count: geometry.vertex_count,
            triangle_count: geometry.triangle_count,
            ndc_scale: raster::ndc_scale(width, height),
            ambient: v4(scene.ambient, 0.0),
            background: scene.background.to_array(),
            eye: v4(scene.camera.eye, 1.0),
            wire_mode: match scene.wireframe {
                None => WIRE_OFF,
                Some(w) if w.alone => WIRE_ALONE,
                Some(_) => WIRE_OVER,
            },
            wire: scene.wireframe.map_or([0.0; 4], |w| v4(w.color, w.width)),
            material_ka: only.ka,
            material_kd: only.kd,
            material_ks: only.ks,
            material_mode: only.mode,
            object_mvp: objects.first().map_or([[0.0; 4]; 4], |o| o.mvp),
            object_model: objects.first().map_or([[0.0; 4]; 4], |o| o.model),
            object_normal0: objects.first().map_or([0.0; 4], |o| o.normal0),
            object_normal1: objects.first().map_or([0.0; 4], |o| o.normal1),
            object_normal2: objects.first().map_or([0.0; 4], |o| o.normal2),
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
            runs,
            culled_triangles,
            culled_objects,
            spec: if skips.specialization {
                spec_key(scene)
            } else {
                GENERAL
            },
        }
    }
}

/// Sizes of the buffers whose contents the GPU counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Capacities {
    pub(super) raster: u32,
    pub(super) large: u32,
    pub(super) bins: u32,
}

impl Capacities {
    pub(super) fn estimate(triangles: u32, tiles: u32) -> Self {
        // Clipping rarely adds more than a few fan triangles; bins start at two tiles per
        // triangle plus one screen's worth.  Overflow costs one re-run, never a lost triangle.
        Capacities {
            raster: triangles + triangles / 8 + 64,
            large: triangles / 16 + 64,
            bins: triangles.saturating_mul(2).saturating_add(tiles).max(1024),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{procedural, Camera, Material};
    use glam::{Mat4, Vec3};

    /// A camera at z = 5 looking down -z with a 90-degree square frustum, near 1, far 10.
    fn mvp() -> Mat4 {
        let camera = Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 90f32.to_radians(),
            near: 1.0,
            far: 10.0,
        };
        camera.projection(1.0) * camera.view()
    }

    const FRUSTUM: [f32; 2] = [1.0, 1.0];

    #[test]
    fn sphere_inside_or_straddling_is_kept() {
        let m = mvp();
        assert!(!sphere_outside(&m, Vec3::ZERO, 1.0, FRUSTUM));
        // Straddles the near plane (z = 4 in world space) and the right side.
        assert!(!sphere_outside(&m, Vec3::new(0.0, 0.0, 4.0), 0.5, FRUSTUM));
        assert!(!sphere_outside(&m, Vec3::new(5.0, 0.0, 0.0), 0.5, FRUSTUM));
        // Surrounds the whole frustum.
        assert!(!sphere_outside(&m, Vec3::ZERO, 100.0, FRUSTUM));
    }

    #[test]
    fn sphere_beyond_each_plane_is_culled() {
        let m = mvp();
        let r = 0.5;
        // Behind the eye, beyond the far plane (z = -5), and beyond each side at distance 5
        // (half-width 5 there).
        for c in [
            Vec3::new(0.0, 0.0, 6.0),
            Vec3::new(0.0, 0.0, -6.0),
            Vec3::new(-6.0, 0.0, 0.0),
            Vec3::new(6.0, 0.0, 0.0),
            Vec3::new(0.0, 6.0, 0.0),
            Vec3::new(0.0, -6.0, 0.0),
        ] {
            assert!(sphere_outside(&m, c, r, FRUSTUM), "{c}");
        }
    }

    #[test]
    fn sphere_just_outside_is_kept_within_the_margin() {
        // Centre 5.5 beyond the right side's plane x = 5 (at z = 0), radius chosen so the
        // sphere's surface is 1e-6 of the scene scale past the plane: within the f32 rounding
        // margin, so it must be kept (setup decides triangle by triangle).
        let m = mvp();
        let plane_distance = 0.5 / 2f32.sqrt(); // the side planes are at 45 degrees
        assert!(!sphere_outside(
            &m,
            Vec3::new(5.5, 0.0, 0.0),
            plane_distance - 1e-6,
            FRUSTUM
        ));
        assert!(sphere_outside(
            &m,
            Vec3::new(5.5, 0.0, 0.0),
            plane_distance * 0.5,
            FRUSTUM
        ));
    }

    #[test]
    fn guard_band_sides_widen_the_test() {
        let m = mvp();
        let c = Vec3::new(8.0, 0.0, 0.0);
        assert!(sphere_outside(&m, c, 0.5, FRUSTUM));
        assert!(!sphere_outside(&m, c, 0.5, [4.0, 4.0]));
    }

    #[test]
    fn degenerate_inputs_are_never_culled() {
        let m = mvp();
        assert!(!sphere_outside(&m, Vec3::splat(f32::NAN), 1.0, FRUSTUM));
        assert!(!sphere_outside(&Mat4::ZERO, Vec3::ZERO, 1.0, FRUSTUM));
    }

    #[test]
    fn spec_key_names_what_the_scene_uses() {
        let mut scene = Scene::new(Camera::default());
        let m = scene.add_material(Material::matte(Vec3::ONE));
        scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, m);
        scene.materials[m].specular = Vec3::ZERO;
        scene
            .lights
            .push(Light::directional(Vec3::NEG_Y, Vec3::ONE));
        let key = spec_key(&scene);
        assert_ne!(key & (1 << SPEC_DIRECTIONAL), 0);
        assert_eq!(key & (1 << SPEC_POINT), 0);
        assert_eq!(key & (1 << SPEC_SPECULAR), 0);
        assert_eq!(key & (1 << SPEC_ATTENUATION), 0);
        assert_eq!(key & (1 << SPEC_LIGHTS_SSBO), 0);
        scene
            .lights
            .push(Light::point(Vec3::Y, Vec3::ONE, Vec3::new(1.0, 0.0, 0.1)));
        let key = spec_key(&scene);
        assert_ne!(key & (1 << SPEC_POINT), 0);
        assert_ne!(key & (1 << SPEC_ATTENUATION), 0);
        for _ in 0..MAX_UBO_LIGHTS {
            scene
                .lights
                .push(Light::directional(Vec3::NEG_Y, Vec3::ONE));
        }
        assert_ne!(spec_key(&scene) & (1 << SPEC_LIGHTS_SSBO), 0);
    }

    #[test]
    fn one_material_and_one_object_are_read_from_the_uniforms() {
        let mut scene = Scene::new(Camera::default());
        assert_eq!(
            one_material(&scene),
            None,
            "no objects: the general variant"
        );
        let red = scene.add_material(Material::plastic(Vec3::X));
        let blue = scene.add_material(Material::plastic(Vec3::Z));
        scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, blue);
        scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, blue);
        assert_eq!(one_material(&scene), Some(blue));
        assert_eq!(spec_key(&scene) & (1 << SPEC_MATERIALS_VARY), 0);
        let (geometry, ..) = Geometry::build(&scene, false);
        let d = SceneData::new(&scene, &geometry, Skips::DEFAULT, 64, 48);
        assert_eq!(d.frame.material_kd, d.materials[blue].kd);
        assert_eq!(d.frame.material_mode, d.materials[blue].mode);
        scene.objects[0].material = red;
        assert_eq!(one_material(&scene), None);
        assert_ne!(spec_key(&scene) & (1 << SPEC_MATERIALS_VARY), 0);
        // One object: its matrices are uniforms too.
        assert_ne!(spec_key(&scene) & (1 << SPEC_OBJECTS_VARY), 0);
        scene.objects.truncate(1);
        assert_eq!(spec_key(&scene) & (1 << SPEC_OBJECTS_VARY), 0);
        let (geometry, ..) = Geometry::build(&scene, false);
        let d = SceneData::new(&scene, &geometry, Skips::DEFAULT, 64, 48);
        assert_eq!(d.frame.object_mvp, d.objects[0].mvp);
        assert_eq!(d.frame.object_normal2, d.objects[0].normal2);
    }

    #[test]
    fn lights_convert_to_the_abi() {
        let spot = light_gpu(&Light::Spot {
            position: Vec3::new(1.0, 2.0, 3.0),
            direction: Vec3::new(0.0, -2.0, 0.0),
            cutoff: 60f32.to_radians(),
            exponent: 4.0,
            intensity: Vec3::splat(0.5),
            attenuation: Vec3::new(1.0, 0.1, 0.01),
        });
        assert_eq!(spot.kind, LIGHT_SPOT);
        assert_eq!(spot.position, [1.0, 2.0, 3.0, 1.0]);
        // The direction is normalised and carries cos(cutoff); the exponent rides in w.
        assert_eq!(spot.direction[..3], [0.0, -1.0, 0.0]);
        assert!((spot.direction[3] - 0.5).abs() < 1e-6);
        assert_eq!(spot.intensity, [0.5, 0.5, 0.5, 4.0]);
        let sun = light_gpu(&Light::directional(Vec3::new(3.0, 0.0, 4.0), Vec3::ONE));
        assert_eq!(sun.kind, LIGHT_DIRECTIONAL);
        assert_eq!(sun.direction, [0.6, 0.0, 0.8, 0.0]);
    }

    #[test]
    fn geometry_offsets_follow_object_order() {
        let mut scene = Scene::new(Camera::default());
        let m = scene.add_material(Material::matte(Vec3::ONE));
        scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, m);
        scene.add_object(procedural::cube(2.0), Mat4::IDENTITY, m);
        let (g, vertices, indices, edges) = Geometry::build(&scene, true);
        let cube = &scene.objects[0].mesh;
        assert_eq!(g.objects.len(), 2);
        assert_eq!(g.objects[1].first_vertex as usize, cube.positions.len());
        assert_eq!(g.objects[1].first_triangle as usize, cube.triangles.len());
        assert_eq!(vertices.len(), 2 * cube.positions.len());
        assert_eq!(indices.len(), 6 * cube.triangles.len());
        assert_eq!(edges.len(), 2 * cube.triangles.len());
        // Indices of the second object point into its own vertices.
        assert!(indices[3 * cube.triangles.len()..]
            .iter()
            .all(|&i| i as usize >= cube.positions.len()));
        assert_eq!(vertices[cube.positions.len()].object, 1);
        // The bounding sphere of a cube of side 2 centred at the origin has radius sqrt(3).
        assert!((g.objects[1].radius - 3f32.sqrt()).abs() < 1e-5);
        assert!(g.matches(&scene));
        scene.objects[1].mesh.positions[0].x += 1.0;
        assert!(!g.matches(&scene));
    }

    #[test]
    fn capacities_never_start_at_zero() {
        let c = Capacities::estimate(0, 0);
        assert!(c.raster > 0 && c.large > 0 && c.bins >= 1024);
        // The bin estimate saturates instead of overflowing for absurd tile counts.
        let c = Capacities::estimate(1000, u32::MAX);
        assert_eq!(c.bins, u32::MAX);
    }
}
