//! The scene's meshes flattened into the vertices, indices and polygon-edge bits the shaders
//! read: each distinct mesh stored once, whatever number of objects (instances) use it.

use super::chunks::{Window, CHUNK_BLOCK};
use crate::abi::*;
use crate::scene::{Mesh, Scene};
use std::sync::Arc;

/// The scene's geometry as uploaded, kept while its meshes do not change
/// ([`Skips::geometry_cache`]).  A mesh shared by several objects (instances) is stored once.
pub(crate) struct Geometry {
    /// The meshes of the objects, in object order: the cache key.  Holding a clone of every
    /// `Arc` makes the pointer comparison sound: a mesh changed through `Arc::make_mut` is
    /// copied first, so it has a new address.
    pub(crate) meshes: Vec<Arc<Mesh>>,
    /// Per object: where its mesh is stored, its triangle ids and its bounding sphere.
    pub(crate) objects: Vec<ObjectRange>,
    /// Vertices and triangles of the scene, instances counted each time.
    pub(crate) vertex_count: u32,
    pub(crate) triangle_count: u32,
    /// Per distinct mesh, in order of first use: the vertex window of each block of
    /// CHUNK_BLOCK triangles, for splitting a mesh into chunks.
    pub(crate) windows: Vec<Vec<Window>>,
}

/// One object's mesh in the stored geometry, its triangle ids, and its object-space bounding
/// sphere.
#[derive(Clone, Copy)]
pub(crate) struct ObjectRange {
    /// The first stored vertex and triangle of its mesh.
    pub(crate) stored_vertex: u32,
    pub(crate) stored_triangle: u32,
    /// The id of its first triangle: triangle ids number the scene's triangles object by
    /// object, instances counted each time.
    pub(crate) first_triangle: u32,
    pub(crate) vertices: u32,
    pub(crate) triangles: u32,
    /// Whether the stored vertices name this object (VertexIn.object): it is the first user
    /// of its mesh.
    pub(crate) owner: bool,
    /// Index into `Geometry::windows`.
    pub(crate) mesh: usize,
    pub(crate) center: glam::Vec3,
    pub(crate) radius: f32,
}

impl Geometry {
    /// Flattens the distinct meshes of `scene` into vertices, indices and polygon-edge bits.
    pub(crate) fn build(scene: &Scene) -> (Geometry, Vec<VertexIn>, Vec<u32>, Vec<u32>) {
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
    pub(crate) fn matches(&self, scene: &Scene) -> bool {
        self.meshes.len() == scene.objects.len()
            && self
                .meshes
                .iter()
                .zip(&scene.objects)
                .all(|(m, o)| Arc::ptr_eq(m, &o.mesh))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::scene::{procedural, Camera, Material};
    use glam::{Mat4, Vec3};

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
    pub(in crate::gpu) fn instanced(n: usize) -> Scene {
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
}
