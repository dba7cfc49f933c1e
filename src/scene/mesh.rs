//! Triangle meshes and their vertex normals.

use glam::Vec3;

/// An indexed triangle mesh in object space, with one unit normal per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// Triangles as three indices into `positions`, counter-clockwise seen from the front.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Checks the mesh: finite positions, unit normals, indices in range.
    pub fn validate(&self) -> Result<(), String> {
        todo!()
    }
}
