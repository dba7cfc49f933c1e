//! The scene as the shaders read it: geometry flattened into ABI vertices and indices, and the
//! per-frame objects, materials, lights and uniforms.  Pure data conversion, no device: both
//! renderers (the compute path and the native baseline) build their uploads from here.

use super::pipeline::{SpecKey, GENERAL};
use super::skips::Skips;
use crate::abi::*;
use crate::raster;
use crate::scene::{Light, Mesh, Scene, Shading, TextureFilter};
use std::sync::Arc;

/// The scene's geometry as uploaded, kept while its meshes do not change
/// ([`Skips::geometry_cache`]).  A mesh shared by several objects (instances) is stored once.
pub(super) struct Geometry {
    /// The meshes of the objects, in object order: the cache key.  Holding a clone of every
    /// `Arc` makes the pointer comparison sound: a mesh changed through `Arc::make_mut` is
    /// copied first, so it has a new address.
    pub(super) meshes: Vec<Arc<Mesh>>,
    /// Per object: where its mesh is stored, its triangle ids and its bounding sphere.
    pub(super) objects: Vec<ObjectRange>,
    /// Vertices and triangles of the scene, instances counted each time.
    pub(super) vertex_count: u32,
    pub(super) triangle_count: u32,
    /// Per distinct mesh, in order of first use: the vertex window of each block of
    /// CHUNK_BLOCK triangles, for splitting a mesh into chunks.
    windows: Vec<Vec<Window>>,
}

/// Triangles per block: the unit in which an object too large for one chunk is split.  Each
/// block records the range of vertices its triangles use, so that a chunk transforms only the
/// vertices it needs (meshes list their triangles with good locality, so the windows are small).
pub(super) const CHUNK_BLOCK: u32 = 1 << 15;

/// The vertices (mesh-local indices, inclusive ranges) that a block of triangles uses: one
/// range, or two where the block closes a seam (a torus's last ring of triangles uses its first
/// and its last vertices, and nothing between).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Window {
    low: [u32; 2],
    high: Option<[u32; 2]>,
}

impl Window {
    /// The window of `block`'s vertex indices.  A wide range is split at its largest gap, found
    /// on a grid of 4096 cells, so the two ranges cover every index used.
    fn of(block: &[[u32; 3]]) -> Window {
        let flat = || block.iter().flatten().copied();
        let lo = flat().min().unwrap_or(0);
        let hi = flat().max().unwrap_or(0);
        let range = hi - lo + 1;
        // Dense enough already: a closed mesh has about half a vertex per triangle.
        if range as usize <= 2 * block.len() {
            return Window {
                low: [lo, hi],
                high: None,
            };
        }
        const CELLS: u32 = 4096;
        let size = range.div_ceil(CELLS);
        let mut used = vec![false; CELLS as usize];
        for k in flat() {
            used[((k - lo) / size) as usize] = true;
        }
        // The longest run of unused cells.
        let (mut best, mut run_start, mut best_start) = (0u32, 0u32, 0u32);
        for (c, &u) in used.iter().enumerate() {
            let c = c as u32;
            if u {
                run_start = c + 1;
            } else if c + 1 - run_start > best {
                best = c + 1 - run_start;
                best_start = run_start;
            }
        }
        if best as u64 * size as u64 * 2 < range as u64 {
            return Window {
                low: [lo, hi],
                high: None,
            };
        }
        Window {
            low: [lo, lo + best_start * size - 1],
            high: Some([lo + (best_start + best) * size, hi]),
        }
    }

    fn vertices(&self) -> u32 {
        let n = |[a, b]: [u32; 2]| b - a + 1;
        n(self.low) + self.high.map_or(0, n)
    }
}

/// One object's mesh in the stored geometry, its triangle ids, and its object-space bounding
/// sphere.
#[derive(Clone, Copy)]
pub(super) struct ObjectRange {
    /// The first stored vertex and triangle of its mesh.
    pub(super) stored_vertex: u32,
    pub(super) stored_triangle: u32,
    /// The id of its first triangle: triangle ids number the scene's triangles object by
    /// object, instances counted each time.
    pub(super) first_triangle: u32,
    pub(super) vertices: u32,
    pub(super) triangles: u32,
    /// Whether the stored vertices name this object (VertexIn.object): it is the first user
    /// of its mesh.
    pub(super) owner: bool,
    /// Index into `Geometry::windows`.
    mesh: usize,
    pub(super) center: glam::Vec3,
    pub(super) radius: f32,
}

/// A piece of the scene that vertex and setup process in one dispatch each (see StagePush):
/// a run of objects, an instance, or the part of an object that lies in one chunk.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Segment {
    /// OBJECT_OF_VERTEX for a run of objects that own their stored vertices, else the object.
    pub(super) object: u32,
    /// The chunk slot of its first vertex, the first stored vertex, and how many.
    pub(super) vertex_slot: u32,
    pub(super) vertex_source: u32,
    pub(super) vertices: u32,
    /// A second range of vertices (the far side of a seam; `high_vertices` 0 if none): stored
    /// vertices from `high_source` on go to the slots from `high_slot` on.
    pub(super) high_slot: u32,
    pub(super) high_source: u32,
    pub(super) high_vertices: u32,
    /// The id of its first triangle, its first stored triangle, and how many.
    pub(super) first_triangle: u32,
    pub(super) triangle_source: u32,
    pub(super) triangles: u32,
}

impl Segment {
    /// Added to a stored vertex index to give its chunk slot.
    pub(super) fn vertex_delta(&self) -> i32 {
        self.vertex_slot.wrapping_sub(self.vertex_source) as i32
    }

    /// Added to a stored vertex index from `vertex_split()` on.
    pub(super) fn high_delta(&self) -> i32 {
        self.high_slot.wrapping_sub(self.high_source) as i32
    }

    /// The first stored vertex index of the second range (u32::MAX: none).
    pub(super) fn vertex_split(&self) -> u32 {
        if self.high_vertices > 0 {
            self.high_source
        } else {
            u32::MAX
        }
    }

    /// Whether `next` continues this segment: the same mapping, stored and numbered next to it.
    fn continued_by(&self, next: &Segment) -> bool {
        self.high_vertices == 0
            && next.high_vertices == 0
            && self.object == OBJECT_OF_VERTEX
            && next.object == OBJECT_OF_VERTEX
            && self.vertex_delta() == next.vertex_delta()
            && self.vertex_source + self.vertices == next.vertex_source
            && self.first_triangle + self.triangles == next.first_triangle
            && self.triangle_source + self.triangles == next.triangle_source
    }
}

/// A set of triangle ids whose per-frame data (transformed vertices, raster triangles,
/// interpolation planes, bins) is on the device at one time.  A frame of several chunks
/// streams them through twice: visibility first (the depth test is an order-independent
/// atomic minimum, so chunks compose exactly), then each chunk shades the pixels it won.
#[derive(Clone, Debug, Default)]
pub(super) struct Chunk {
    /// The id of its first triangle; its ids span [first_triangle, first_triangle + span).
    pub(super) first_triangle: u32,
    pub(super) span: u32,
    /// Vertex slots used.
    pub(super) vertex_slots: u32,
    pub(super) segments: Vec<Segment>,
}

/// Most triangle ids and vertex slots one chunk may hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct ChunkLimits {
    pub(super) triangles: u32,
    pub(super) vertices: u32,
}

impl ChunkLimits {
    /// No limit: the whole frame in one chunk.
    pub(super) const NONE: ChunkLimits = ChunkLimits {
        triangles: u32::MAX,
        vertices: u32::MAX,
    };
}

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
            shadow: NO_SHADOW,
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
            shadow: NO_SHADOW,
            ..Default::default()
        },
        Light::Directional {
            direction,
            intensity,
        } => LightGpu {
            direction: v4(direction.normalize(), 0.0),
            intensity: v4(intensity, 0.0),
            kind: LIGHT_DIRECTIONAL,
            shadow: NO_SHADOW,
            ..Default::default()
        },
    }
}

impl Geometry {
    /// Flattens the distinct meshes of `scene` into vertices, indices and polygon-edge bits.
    pub(super) fn build(scene: &Scene) -> (Geometry, Vec<VertexIn>, Vec<u32>, Vec<u32>) {
        let mut vertices = Vec::new();
        let mut indices = Vec::new();
        let mut edges = Vec::new();
        let mut objects = Vec::with_capacity(scene.objects.len());
        let mut windows = Vec::new();
        // Distinct meshes by address, with their index and ObjectRange.
        let mut stored: std::collections::HashMap<*const Mesh, ObjectRange> = Default::default();
        let mut first_triangle = 0u32;
        for (i, o) in scene.objects.iter().enumerate() {
            let key = Arc::as_ptr(&o.mesh);
            let mut range = match stored.get(&key) {
                Some(r) => ObjectRange { owner: false, ..*r },
                None => {
                    let m = &o.mesh;
                    let base = vertices.len() as u32;
                    for (p, n) in m.positions.iter().zip(&m.normals) {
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
                    let stored_triangle = (indices.len() / 3) as u32;
                    indices.extend(m.triangles.iter().flatten().map(|&k| base + k));
                    edges.extend((0..m.triangles.len()).map(|t| m.polygon_edge_flags(t) as u32));
                    windows.push(
                        m.triangles
                            .chunks(CHUNK_BLOCK as usize)
                            .map(Window::of)
                            .collect(),
                    );
                    let (lo, hi) = m.bounds().unwrap_or_default();
                    let center = (lo + hi) * 0.5;
                    let radius = m
                        .positions
                        .iter()
                        .map(|p| p.distance(center))
                        .fold(0.0f32, f32::max);
                    let r = ObjectRange {
                        stored_vertex: base,
                        stored_triangle,
                        first_triangle: 0,
                        vertices: m.positions.len() as u32,
                        triangles: m.triangles.len() as u32,
                        owner: true,
                        mesh: windows.len() - 1,
                        center,
                        radius,
                    };
                    stored.insert(key, r);
                    r
                }
            };
            range.first_triangle = first_triangle;
            first_triangle += range.triangles;
            objects.push(range);
        }
        let geometry = Geometry {
            meshes: scene.objects.iter().map(|o| o.mesh.clone()).collect(),
            vertex_count: scene.vertex_count() as u32,
            triangle_count: first_triangle,
            objects,
            windows,
        };
        (geometry, vertices, indices, edges)
    }

    /// Whether these are the meshes of `scene`, in order: O(objects), by address.
    pub(super) fn matches(&self, scene: &Scene) -> bool {
        self.meshes.len() == scene.objects.len()
            && self
                .meshes
                .iter()
                .zip(&scene.objects)
                .all(|(m, o)| Arc::ptr_eq(m, &o.mesh))
    }

    /// Splits the objects in `visible` (object indices, in order) into chunks within
    /// `limits`.  An object that does not fit a chunk is split into runs of whole blocks of
    /// CHUNK_BLOCK triangles; a single block always makes a chunk, so `limits` may be
    /// exceeded by one block's triangles or vertex window (see [`Geometry::chunk_floor`]).
    pub(super) fn chunks(&self, visible: &[usize], limits: ChunkLimits) -> Vec<Chunk> {
        let mut chunks: Vec<Chunk> = Vec::new();
        let mut open: Option<Chunk> = None;
        let push = |open: &mut Option<Chunk>, chunks: &mut Vec<Chunk>, seg: Segment| {
            let fits = |c: &Chunk| {
                seg.first_triangle + seg.triangles - c.first_triangle <= limits.triangles
                    && c.vertex_slots + seg.vertices + seg.high_vertices <= limits.vertices
            };
            if open.as_ref().is_some_and(|c| !fits(c)) {
                chunks.extend(open.take());
            }
            let c = open.get_or_insert_with(|| Chunk {
                first_triangle: seg.first_triangle,
                ..Default::default()
            });
            let seg = Segment {
                vertex_slot: c.vertex_slots,
                high_slot: c.vertex_slots + seg.vertices,
                ..seg
            };
            c.vertex_slots += seg.vertices + seg.high_vertices;
            c.span = seg.first_triangle + seg.triangles - c.first_triangle;
            match c.segments.last_mut() {
                Some(last) if last.continued_by(&seg) => {
                    last.vertices += seg.vertices;
                    last.triangles += seg.triangles;
                }
                _ => c.segments.push(seg),
            }
        };
        for &i in visible {
            let r = &self.objects[i];
            let object = if r.owner { OBJECT_OF_VERTEX } else { i as u32 };
            let whole = Segment {
                object,
                vertex_source: r.stored_vertex,
                vertices: r.vertices,
                first_triangle: r.first_triangle,
                triangle_source: r.stored_triangle,
                triangles: r.triangles,
                ..Default::default()
            };
            if r.triangles <= limits.triangles && r.vertices <= limits.vertices {
                push(&mut open, &mut chunks, whole);
                continue;
            }
            // Too large for any chunk: runs of blocks, each run within the limits.  A block
            // whose window is split (a seam) is a segment of its own.
            let windows = &self.windows[r.mesh];
            let mut b = 0;
            while b < windows.len() {
                let mut w = windows[b];
                let mut end = b + 1;
                while w.high.is_none() && end < windows.len() && windows[end].high.is_none() {
                    let [l, h] = windows[end].low;
                    let low = [w.low[0].min(l), w.low[1].max(h)];
                    let tris = (end + 1 - b) as u32 * CHUNK_BLOCK;
                    if tris > limits.triangles || low[1] - low[0] + 1 > limits.vertices {
                        break;
                    }
                    w.low = low;
                    end += 1;
                }
                let t0 = b as u32 * CHUNK_BLOCK;
                let t1 = (end as u32 * CHUNK_BLOCK).min(r.triangles);
                let [hs, he] = w.high.unwrap_or([1, 0]);
                push(
                    &mut open,
                    &mut chunks,
                    Segment {
                        object,
                        vertex_source: r.stored_vertex + w.low[0],
                        vertices: w.low[1] - w.low[0] + 1,
                        high_source: r.stored_vertex + hs,
                        high_vertices: he.wrapping_sub(hs).wrapping_add(1),
                        first_triangle: r.first_triangle + t0,
                        triangle_source: r.stored_triangle + t0,
                        triangles: t1 - t0,
                        ..Default::default()
                    },
                );
                b = end;
            }
        }
        chunks.extend(open);
        chunks
    }

    /// The smallest limits every chunk can keep: one block's triangles and the widest block
    /// window of any mesh.
    pub(super) fn chunk_floor(&self) -> ChunkLimits {
        let widest = self
            .windows
            .iter()
            .flatten()
            .map(Window::vertices)
            .max()
            .unwrap_or(0);
        ChunkLimits {
            triangles: CHUNK_BLOCK,
            vertices: widest,
        }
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
    let textured = super::textures::scene_textured(scene);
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
        (SPEC_TEXTURES, super::textures::scene_textured(scene)),
        (
            SPEC_FILTER_NEAREST,
            textured && scene.texture_filter == TextureFilter::Nearest,
        ),
        (
            SPEC_FILTER_BILINEAR,
            textured && scene.texture_filter == TextureFilter::Bilinear,
        ),
        (
            SPEC_FILTER_TRILINEAR,
            textured && scene.texture_filter == TextureFilter::Trilinear,
        ),
        (
            SPEC_FILTER_ANISOTROPIC,
            textured && scene.texture_filter == TextureFilter::Anisotropic,
        ),
        (
            SPEC_LIGHTS_SSBO,
            scene.lights.len() > MAX_UBO_LIGHTS as usize,
        ),
        (SPEC_OBJECTS_VARY, scene.objects.len() != 1),
        (SPEC_MULTISAMPLE, scene.antialias.samples > 1),
        (SPEC_SHADOWS, scene.shadows.any(scene)),
        (SPEC_SHADOW_PCF_R1, scene.shadows.radius() & 1 != 0),
        (SPEC_SHADOW_PCF_R2, scene.shadows.radius() & 2 != 0),
    ];
    let kinds = super::textures::map_kinds_applied(scene);
    mask(bits.map(|(id, on)| (on, 1 << id))) | kinds << SPEC_MAP_FIRST
}

/// The material every object draws with (ObjectGpu.material, which names an untextured copy
/// where a material's maps do not apply), if there are objects and they all draw with one:
/// then shade reads it from the uniforms (SPEC_MATERIALS_VARY off).
pub(super) fn one_material(objects: &[ObjectGpu]) -> Option<u32> {
    let first = objects.first()?.material;
    objects.iter().all(|o| o.material == first).then_some(first)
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
            let mvp = raster::object_clip_matrix(scene, i, width, height);
            objects.push(ObjectGpu {
                mvp: mvp.to_cols_array_2d(),
                model: o.transform.to_cols_array_2d(),
                normal0: v4(nm.x_axis, 0.0),
                normal1: v4(nm.y_axis, 0.0),
                normal2: v4(nm.z_axis, 0.0),
                material: material_index,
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
                    // Only per-pixel shading applies maps.
                    if matches!(m.shading, Shading::Phong | Shading::Toon { .. }) {
                        map_bits
                    } else {
                        0
                    },
                ],
            })
            .collect();
        let lights = scene.lights.iter().map(light_gpu).collect();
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
            samples: scene.antialias.samples,
            sample_positions: raster::packed_sample_positions(scene.antialias.samples),
            sample_box: raster::sample_box(scene.antialias.samples),
            sample_mode: [
                mask([
                    (scene.antialias.per_sample, SAMPLE_SHADE_EACH),
                    (scene.antialias.merge_surfaces, SAMPLE_MERGE_SURFACES),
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
                spec_key(scene) | mask([(one.is_none(), 1 << SPEC_MATERIALS_VARY)])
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
        assert_ne!(spec_key(&scene) & (1 << SPEC_OBJECTS_VARY), 0);
        scene.objects.truncate(1);
        assert_eq!(spec_key(&scene) & (1 << SPEC_OBJECTS_VARY), 0);
        let (geometry, ..) = Geometry::build(&scene);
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
        let (g, vertices, indices, edges) = Geometry::build(&scene);
        let cube = scene.objects[0].mesh.clone();
        assert_eq!(g.objects.len(), 2);
        assert_eq!(g.objects[1].stored_vertex as usize, cube.positions.len());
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
        // The cache holds the mesh, so changing it copies it first: a new address.
        Arc::make_mut(&mut scene.objects[1].mesh).positions[0].x += 1.0;
        assert!(!g.matches(&scene));
    }

    /// A scene of `n` instances of one torus and a cube after them.
    fn instanced(n: usize) -> Scene {
        let mut scene = Scene::new(Camera::default());
        let m = scene.add_material(Material::matte(Vec3::ONE));
        let torus = scene.add_object(procedural::torus(1.0, 0.3, 64, 32), Mat4::IDENTITY, m);
        for k in 1..n {
            scene.add_instance(&torus, Mat4::from_translation(Vec3::X * k as f32), m);
        }
        scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, m);
        scene
    }

    #[test]
    fn instances_store_their_mesh_once() {
        let scene = instanced(5);
        let (g, vertices, indices, _) = Geometry::build(&scene);
        let torus = &scene.objects[0].mesh;
        let cube = &scene.objects[5].mesh;
        assert_eq!(vertices.len(), torus.positions.len() + cube.positions.len());
        assert_eq!(
            indices.len(),
            3 * (torus.triangles.len() + cube.triangles.len())
        );
        assert_eq!(g.triangle_count as usize, scene.triangle_count());
        // Ids count every instance; storage does not.
        let r = &g.objects[3];
        assert_eq!(r.first_triangle as usize, 3 * torus.triangles.len());
        assert_eq!((r.stored_vertex, r.stored_triangle, r.owner), (0, 0, false));
        assert!(g.objects[0].owner && g.objects[5].owner);
        assert_eq!(g.objects[5].stored_triangle as usize, torus.triangles.len());
    }

    /// Checks that `chunks` cover the ids of `visible` exactly once, in order, within
    /// `limits`, and that every segment maps its triangles' stored vertices into its slots.
    fn check_chunks(
        g: &Geometry,
        indices: &[u32],
        visible: &[usize],
        chunks: &[Chunk],
        limits: ChunkLimits,
    ) {
        let mut ids = Vec::new();
        for c in chunks {
            assert!(
                c.span <= limits.triangles.max(CHUNK_BLOCK),
                "span {}",
                c.span
            );
            assert!(c.vertex_slots <= limits.vertices.max(g.chunk_floor().vertices));
            for seg in &c.segments {
                assert!(seg.first_triangle >= c.first_triangle);
                assert!(seg.first_triangle + seg.triangles <= c.first_triangle + c.span);
                assert!(seg.high_slot + seg.high_vertices <= c.vertex_slots);
                for k in 0..seg.triangles {
                    ids.push(seg.first_triangle + k);
                    for &v in &indices[3 * (seg.triangle_source + k) as usize..][..3] {
                        // As setup maps it.
                        let (delta, slot0, n, source) = if v >= seg.vertex_split() {
                            (
                                seg.high_delta(),
                                seg.high_slot,
                                seg.high_vertices,
                                seg.high_source,
                            )
                        } else {
                            (
                                seg.vertex_delta(),
                                seg.vertex_slot,
                                seg.vertices,
                                seg.vertex_source,
                            )
                        };
                        let slot = v.wrapping_add(delta as u32);
                        assert!(
                            slot >= slot0
                                && slot < slot0 + n
                                && v >= source
                                && v - source == slot - slot0,
                            "vertex {v} maps outside its segment's slots"
                        );
                    }
                }
            }
        }
        let expected: Vec<u32> = visible
            .iter()
            .flat_map(|&i| {
                let r = &g.objects[i];
                r.first_triangle..r.first_triangle + r.triangles
            })
            .collect();
        assert_eq!(ids, expected);
    }

    #[test]
    fn one_chunk_merges_owners_and_names_instances() {
        let scene = instanced(3);
        let (g, _, indices, _) = Geometry::build(&scene);
        let all: Vec<usize> = (0..scene.objects.len()).collect();
        let limits = ChunkLimits {
            triangles: u32::MAX,
            vertices: u32::MAX,
        };
        let chunks = g.chunks(&all, limits);
        assert_eq!(chunks.len(), 1);
        check_chunks(&g, &indices, &all, &chunks, limits);
        let objects: Vec<u32> = chunks[0].segments.iter().map(|s| s.object).collect();
        // The first torus owns its vertices; the instances name themselves; the cube owns its
        // vertices but its slots follow the instances', so it is a segment of its own.
        assert_eq!(objects, [OBJECT_OF_VERTEX, 1, 2, OBJECT_OF_VERTEX]);
        assert_eq!(chunks[0].vertex_slots as usize, scene.vertex_count());
        // Objects with their own meshes, in order, merge into one dispatch.
        let mut plain = Scene::new(Camera::default());
        let m = plain.add_material(Material::matte(Vec3::ONE));
        for k in 0..4 {
            plain.add_object(procedural::cube(1.0 + k as f32), Mat4::IDENTITY, m);
        }
        let (g, _, _, _) = Geometry::build(&plain);
        assert_eq!(g.chunks(&[0, 1, 2, 3], limits)[0].segments.len(), 1);
        // A culled object in the middle breaks the run (the slots are packed).
        assert_eq!(g.chunks(&[0, 1, 3], limits)[0].segments.len(), 2);
    }

    #[test]
    fn large_objects_split_into_blocks_within_the_limits() {
        // 2 x 64 x 2048 = 262144 triangles: 8 blocks.
        let mut scene = Scene::new(Camera::default());
        let m = scene.add_material(Material::matte(Vec3::ONE));
        let big = scene.add_object(procedural::torus(1.0, 0.3, 2048, 64), Mat4::IDENTITY, m);
        scene.add_instance(&big, Mat4::from_translation(Vec3::X), m);
        scene.add_object(procedural::cube(1.0), Mat4::IDENTITY, m);
        let (g, _, indices, _) = Geometry::build(&scene);
        for visible in [vec![0, 1, 2], vec![1, 2], vec![0, 2]] {
            for triangles in [CHUNK_BLOCK, 3 * CHUNK_BLOCK, 100_000, 1 << 20] {
                let limits = ChunkLimits {
                    triangles,
                    vertices: 200_000,
                };
                let chunks = g.chunks(&visible, limits);
                check_chunks(&g, &indices, &visible, &chunks, limits);
                if triangles == CHUNK_BLOCK {
                    assert!(chunks.len() >= 8 * (visible.len() - 1));
                }
            }
        }
        // Each block of the torus uses a narrow window of its vertices.
        assert!(g.chunk_floor().vertices < 20_000, "{:?}", g.chunk_floor());
    }

    #[test]
    fn a_seam_block_gets_two_windows() {
        // A strip closing a loop of 100000 vertices: the last triangles use both ends.
        let n = 100_000u32;
        let block: Vec<[u32; 3]> = (0..1000u32).map(|k| [n - 1 - k, k, (k + 1) % n]).collect();
        let w = Window::of(&block);
        let [a, b] = w.high.expect("split");
        assert!(
            w.low[0] == 0 && w.low[1] >= 1000 && w.low[1] < 2000,
            "{w:?}"
        );
        assert!(a > n - 2000 && a <= n - 1000 && b == n - 1, "{w:?}");
        // Every index lies in one of the two.
        for &k in block.iter().flatten() {
            assert!((w.low[0]..=w.low[1]).contains(&k) || (a..=b).contains(&k));
        }
        assert!(w.vertices() < 4000);
        // A dense block keeps one window.
        let dense: Vec<[u32; 3]> = (0..1000u32).map(|k| [k, k + 1, k + 2]).collect();
        assert_eq!(
            Window::of(&dense),
            Window {
                low: [0, 1001],
                high: None
            }
        );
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
