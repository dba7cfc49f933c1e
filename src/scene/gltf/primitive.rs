//! Mesh primitives into meshes: the node walk's cache, attributes, and strips and fans.

use super::super::mesh::NormalKind;
use super::super::Mesh;
use super::data::check_accessor;
use super::{GltfObject, GltfOptions, FLAT_CREASE_DEGREES};
use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::mesh::{Mode, Semantic};
use glam::{Mat4, Vec2, Vec3};
use std::collections::HashMap;
use std::sync::Arc;

/// What the node walk keeps: the buffers, the options, and the meshes built so far.
pub(super) struct Loader<'a> {
    buffers: &'a [Vec<u8>],
    options: &'a GltfOptions,
    /// By (mesh, primitive, mirrored): the built mesh, `None` for a primitive that is not
    /// triangles.
    meshes: HashMap<(usize, usize, bool), Option<Arc<Mesh>>>,
    /// Problems that did not stop loading, gathered over the walk.
    pub(super) warnings: Vec<String>,
}

impl<'a> Loader<'a> {
    /// A walk over `buffers` with `options`, starting with `warnings`.
    pub(super) fn new(
        buffers: &'a [Vec<u8>],
        options: &'a GltfOptions,
        warnings: Vec<String>,
    ) -> Self {
        Loader {
            buffers,
            options,
            meshes: HashMap::new(),
            warnings,
        }
    }

    /// Places every triangle primitive of `mesh` with `world`.
    pub(super) fn place_mesh(
        &mut self,
        mesh: &::gltf::Mesh,
        world: Mat4,
        objects: &mut Vec<GltfObject>,
    ) -> std::result::Result<(), String> {
        let mirrored = world.determinant() < 0.0;
        for primitive in mesh.primitives() {
            let key = (mesh.index(), primitive.index(), mirrored);
            let built = match self.meshes.get(&key) {
                Some(built) => built.clone(),
                None => {
                    let built = self
                        .primitive_mesh(&primitive, mirrored)
                        .map_err(|e| {
                            format!("mesh {} primitive {}: {e}", mesh.index(), primitive.index())
                        })?
                        .map(Arc::new);
                    self.meshes.insert(key, built.clone());
                    built
                }
            };
            if let Some(mesh) = built {
                objects.push(GltfObject {
                    mesh,
                    transform: world,
                    material: primitive.material().index(),
                });
            }
        }
        Ok(())
    }

    /// The mesh of one primitive, with its winding reversed when `mirrored`; `None` for
    /// points and lines.
    fn primitive_mesh(
        &mut self,
        primitive: &::gltf::Primitive,
        mirrored: bool,
    ) -> std::result::Result<Option<Mesh>, String> {
        let mode = primitive.mode();
        if matches!(
            mode,
            Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
        ) {
            self.warnings.push(format!(
                "primitives of mode {mode:?} are not drawn (only triangles are)"
            ));
            return Ok(None);
        }
        let positions = primitive
            .get(&Semantic::Positions)
            .ok_or("has no POSITION attribute")?;
        check_accessor(&positions, "POSITION", Dimensions::Vec3, &[DataType::F32])?;
        let count = positions.count();
        let same_count = |a: &::gltf::Accessor, what: &str| {
            if a.count() == count {
                Ok(())
            } else {
                Err(format!(
                    "{what} has {} elements for {count} positions",
                    a.count()
                ))
            }
        };
        let normals = primitive.get(&Semantic::Normals);
        if let Some(a) = &normals {
            check_accessor(a, "NORMAL", Dimensions::Vec3, &[DataType::F32])?;
            same_count(a, "NORMAL")?;
        }
        let uvs = primitive.get(&Semantic::TexCoords(0));
        if let Some(a) = &uvs {
            check_accessor(
                a,
                "TEXCOORD_0",
                Dimensions::Vec2,
                &[DataType::F32, DataType::U8, DataType::U16],
            )?;
            same_count(a, "TEXCOORD_0")?;
        }
        if let Some(a) = primitive.indices() {
            check_accessor(
                &a,
                "indices",
                Dimensions::Scalar,
                &[DataType::U8, DataType::U16, DataType::U32],
            )?;
        }
        for (semantic, _) in primitive.attributes() {
            let ignored = match semantic {
                Semantic::Colors(_) => Some("vertex colours (COLOR_n)"),
                Semantic::TexCoords(n) if n > 0 => {
                    Some("second texture coordinates (TEXCOORD_1 and up)")
                }
                Semantic::Joints(_) | Semantic::Weights(_) => Some("skinning attributes"),
                _ => None,
            };
            if let Some(what) = ignored {
                self.warnings.push(format!("{what} are ignored"));
            }
        }
        if primitive.morph_targets().len() > 0 {
            self.warnings.push("morph targets are ignored".into());
        }

        let reader = primitive.reader(|b| self.buffers.get(b.index()).map(Vec::as_slice));
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or("POSITION cannot be read")?
            .map(Vec3::from)
            .collect();
        if let Some(k) = positions.iter().position(|p| !p.is_finite()) {
            return Err(format!("vertex {k} has a non-finite position"));
        }
        let order: Vec<u32> = match reader.read_indices() {
            Some(indices) => indices.into_u32().collect(),
            None => (0..count as u32).collect(),
        };
        if let Some(&bad) = order.iter().find(|&&k| k as usize >= count) {
            return Err(format!("index {bad} is out of range for {count} vertices"));
        }
        let mut triangles = assemble(mode, &order);
        triangles.retain(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
        if mirrored {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        if triangles.is_empty() {
            return Err("has no triangles".into());
        }
        let file_normals: Option<Vec<Vec3>> =
            reader.read_normals().map(|n| n.map(Vec3::from).collect());
        let uvs: Vec<Vec2> = reader
            .read_tex_coords(0)
            .map(|t| t.into_f32().map(|[u, v]| Vec2::new(u, 1.0 - v)).collect())
            .unwrap_or_default();
        if let Some(k) = uvs.iter().position(|uv| !uv.is_finite()) {
            return Err(format!("vertex {k} has a non-finite texture coordinate"));
        }
        let mut mesh = Mesh {
            positions,
            normals: Vec::new(),
            triangles,
            polygon_edges: Vec::new(),
            uvs,
        };
        match (self.options.normals, file_normals) {
            (Some(kind), _) => mesh.compute_normals(kind),
            (None, Some(normals)) => {
                mesh.normals = normals;
                mesh.repair_normals();
            }
            (None, None) => mesh.compute_normals(NormalKind::Crease {
                degrees: FLAT_CREASE_DEGREES,
            }),
        }
        mesh.validate()?;
        Ok(Some(mesh))
    }
}

/// Triangles from a primitive's vertex order, per the specification's rules for each mode:
/// strips take (i, i+1, i+2) for even i and (i, i+2, i+1) for odd i; fans (i+1, i+2, 0).
fn assemble(mode: Mode, order: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::TriangleStrip => (0..order.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [order[i], order[i + 1], order[i + 2]]
                } else {
                    [order[i], order[i + 2], order[i + 1]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..order.len().saturating_sub(1))
            .map(|i| [order[i], order[i + 1], order[0]])
            .collect(),
        _ => order.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_follow_the_specification_order() {
        let order = [0, 1, 2, 3, 4];
        assert_eq!(
            assemble(Mode::TriangleStrip, &order),
            vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]
        );
        assert_eq!(
            assemble(Mode::TriangleFan, &order),
            vec![[1, 2, 0], [2, 3, 0], [3, 4, 0]]
        );
        assert_eq!(assemble(Mode::Triangles, &order), vec![[0, 1, 2]]);
        assert!(assemble(Mode::TriangleStrip, &order[..2]).is_empty());
    }
}
