//! Triangle meshes: the [`Mesh`] type, its validation, polygon edge flags and bounds.
//!
//! Vertex normals ([`NormalKind`], [`Mesh::compute_normals`]) are computed in `normals.rs`.

pub use super::normals::NormalKind;

use glam::{Vec2, Vec3};

/// An indexed triangle mesh in object space, with one unit normal per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// Triangles as three indices into `positions`, counter-clockwise seen from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Which edges of each triangle are edges of the polygon it was cut from (what a
    /// wireframe draws): bit k of entry i is set when edge (`triangles[i][k]`,
    /// `triangles[i][(k + 1) % 3]`) is a polygon edge, not a diagonal added by triangulation.
    /// Empty means every edge of every triangle is a polygon edge (a pure triangle mesh).
    pub polygon_edges: Vec<u8>,
    /// Texture coordinates (u, v), one per position, with v = 0 at the bottom of an image
    /// (the OBJ convention); empty when the mesh has none, and then no texture map applies
    /// to it.
    pub uvs: Vec<Vec2>,
}

/// Largest deviation of a normal's length from 1 that [`Mesh::validate`] accepts.
const UNIT_TOLERANCE: f32 = 1e-3;

impl Mesh {
    /// Builds a mesh from positions and counter-clockwise triangles, with vertex normals from
    /// [`Mesh::compute_vertex_normals`].
    ///
    /// Fails when there is no triangle, a position is not finite or an index is out of range,
    /// so that the result always passes [`Mesh::validate`].
    ///
    /// ```
    /// use fiatlux::scene::Mesh;
    /// use glam::Vec3;
    /// let mesh = Mesh::from_triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]])?;
    /// assert_eq!(mesh.normals, vec![Vec3::Z; 3]);
    /// assert!(Mesh::from_triangles(vec![Vec3::ZERO], vec![[0, 1, 2]]).is_err());
    /// # Ok::<(), String>(())
    /// ```
    pub fn from_triangles(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Mesh, String> {
        let mut mesh = Mesh {
            positions,
            normals: Vec::new(),
            triangles,
            polygon_edges: Vec::new(),
            uvs: Vec::new(),
        };
        mesh.check_not_empty()?;
        mesh.check_positions()?;
        mesh.check_indices()?;
        mesh.compute_vertex_normals();
        Ok(mesh)
    }

    /// Checks the mesh: finite positions, unit normals, indices in range, polygon edge flags
    /// in step with the triangles.
    ///
    /// In detail: at least one triangle, every position finite, exactly one normal per
    /// position, every normal finite and of unit length within 1e-3, every index below the
    /// number of positions, and [`Mesh::polygon_edges`] either empty or one entry per
    /// triangle with no bit above 0b111.  The message names the first offending vertex or
    /// triangle.
    ///
    /// ```
    /// use fiatlux::scene::procedural;
    /// let mut mesh = procedural::cube(1.0);
    /// assert!(mesh.validate().is_ok());
    /// mesh.triangles[3][1] = 99;
    /// assert!(mesh.validate().unwrap_err().contains("triangle 3"));
    /// ```
    pub fn validate(&self) -> Result<(), String> {
        self.check_not_empty()?;
        self.check_positions()?;
        if self.normals.len() != self.positions.len() {
            return Err(format!(
                "mesh has {} normals for {} positions",
                self.normals.len(),
                self.positions.len()
            ));
        }
        for (i, n) in self.normals.iter().enumerate() {
            if !n.is_finite() || (n.length() - 1.0).abs() > UNIT_TOLERANCE {
                return Err(format!(
                    "vertex {i} has normal {n}, which is not a finite unit vector"
                ));
            }
        }
        self.check_indices()?;
        self.check_uvs()?;
        self.check_polygon_edges()
    }

    /// Texture coordinates: none, or one finite pair per position.
    fn check_uvs(&self) -> Result<(), String> {
        if !self.uvs.is_empty() && self.uvs.len() != self.positions.len() {
            return Err(format!(
                "mesh has {} texture coordinates for {} positions",
                self.uvs.len(),
                self.positions.len()
            ));
        }
        match self.uvs.iter().position(|uv| !uv.is_finite()) {
            Some(i) => Err(format!(
                "vertex {i} has a texture coordinate that is not finite"
            )),
            None => Ok(()),
        }
    }

    /// The polygon-edge bits of triangle `i` (see [`Mesh::polygon_edges`]); 0b111 when the list is empty.
    ///
    /// Panics when the list is not empty and `i` is not a triangle index (a mesh that passes
    /// [`Mesh::validate`] has one entry per triangle).
    ///
    /// ```
    /// use fiatlux::scene::procedural;
    /// // A plane of one cell: the quad a, b, d, c cut into the triangles (a, c, b) and
    /// // (b, c, d) along its diagonal from b to c.
    /// let quad = procedural::plane(1.0, 1.0, 1);
    /// assert_eq!(quad.triangles, vec![[0, 2, 1], [1, 2, 3]]);
    /// // Triangle 0: edges 0 (a-c) and 2 (b-a) are quad edges, edge 1 (c-b) is the diagonal.
    /// assert_eq!(quad.polygon_edge_flags(0), 0b101);
    /// // Triangle 1: edge 0 (b-c) is the diagonal, edges 1 (c-d) and 2 (d-b) are quad edges.
    /// assert_eq!(quad.polygon_edge_flags(1), 0b110);
    ///
    /// // A pure triangle mesh keeps the list empty: every edge counts.
    /// let ico = procedural::icosphere(1.0, 0);
    /// assert!(ico.polygon_edges.is_empty());
    /// assert_eq!(ico.polygon_edge_flags(7), 0b111);
    /// ```
    pub fn polygon_edge_flags(&self, i: usize) -> u8 {
        if self.polygon_edges.is_empty() {
            0b111
        } else {
            self.polygon_edges[i]
        }
    }

    fn check_polygon_edges(&self) -> Result<(), String> {
        let (flags, triangles) = (self.polygon_edges.len(), self.triangles.len());
        if flags != 0 && flags != triangles {
            return Err(format!(
                "mesh has polygon edge flags for {flags} triangles, but {triangles} triangles"
            ));
        }
        match self.polygon_edges.iter().position(|&f| f > 0b111) {
            Some(t) => Err(format!(
                "triangle {t} has polygon edge flags {:#b}, which have bits above 0b111",
                self.polygon_edges[t]
            )),
            None => Ok(()),
        }
    }

    fn check_not_empty(&self) -> Result<(), String> {
        if self.triangles.is_empty() {
            Err("mesh has no triangles".to_string())
        } else {
            Ok(())
        }
    }

    fn check_positions(&self) -> Result<(), String> {
        match self.positions.iter().position(|p| !p.is_finite()) {
            Some(i) => Err(format!(
                "vertex {i} has a non-finite position {}",
                self.positions[i]
            )),
            None => Ok(()),
        }
    }

    fn check_indices(&self) -> Result<(), String> {
        let len = self.positions.len();
        for (t, tri) in self.triangles.iter().enumerate() {
            if let Some(&bad) = tri.iter().find(|&&i| i as usize >= len) {
                return Err(format!(
                    "triangle {t} {tri:?} uses vertex {bad}, but the mesh has {len} vertices"
                ));
            }
        }
        Ok(())
    }

    /// The axis-aligned bounding box `(min, max)` of all positions, or `None` without any.
    ///
    /// ```
    /// use fiatlux::scene::procedural;
    /// use glam::Vec3;
    /// let (lo, hi) = procedural::cube(2.0).bounds().unwrap();
    /// assert_eq!((lo, hi), (Vec3::splat(-1.0), Vec3::splat(1.0)));
    /// ```
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::procedural;

    #[test]
    fn validate_reports_the_first_problem() {
        let mut mesh = procedural::cube(1.0);
        mesh.validate().unwrap();

        assert!(Mesh::default()
            .validate()
            .unwrap_err()
            .contains("no triangles"));

        let mut bad = mesh.clone();
        bad.triangles[5] = [0, 1, 24];
        let e = bad.validate().unwrap_err();
        assert!(e.contains("triangle 5") && e.contains("24"), "{e}");

        let mut bad = mesh.clone();
        bad.positions[7].y = f32::NAN;
        let e = bad.validate().unwrap_err();
        assert!(e.contains("vertex 7") && e.contains("NaN"), "{e}");

        let mut bad = mesh.clone();
        bad.normals[2] = Vec3::new(0.0, 0.0, 1.01);
        assert!(bad.validate().unwrap_err().contains("vertex 2"));

        let mut bad = mesh.clone();
        bad.normals[9] = Vec3::NAN;
        assert!(bad.validate().unwrap_err().contains("vertex 9"));

        mesh.normals.pop();
        assert!(mesh
            .validate()
            .unwrap_err()
            .contains("23 normals for 24 positions"));
    }

    #[test]
    fn validate_checks_the_polygon_edge_flags() {
        let mut mesh = procedural::cube(1.0);
        assert_eq!(mesh.polygon_edges.len(), 12);
        mesh.validate().unwrap();

        let mut bad = mesh.clone();
        bad.polygon_edges.pop();
        let e = bad.validate().unwrap_err();
        assert!(e.contains("11") && e.contains("12 triangles"), "{e}");
        bad.polygon_edges.extend([0b011, 0b110]);
        assert!(bad.validate().is_err());

        let mut bad = mesh.clone();
        bad.polygon_edges[4] = 8;
        let e = bad.validate().unwrap_err();
        assert!(e.contains("triangle 4") && e.contains("0b1000"), "{e}");

        // Any combination of the three edge bits is fine, and so is no list at all.
        mesh.polygon_edges[4] = 0b111;
        mesh.polygon_edges[5] = 0;
        mesh.validate().unwrap();
        mesh.polygon_edges.clear();
        mesh.validate().unwrap();
        assert!((0..12).all(|i| mesh.polygon_edge_flags(i) == 0b111));
    }

    #[test]
    fn from_triangles_rejects_bad_input() {
        let e = Mesh::from_triangles(vec![Vec3::ZERO; 3], vec![[0, 1, 3]]).unwrap_err();
        assert!(e.contains("triangle 0") && e.contains('3'), "{e}");
        let e = Mesh::from_triangles(vec![Vec3::ZERO, Vec3::X, Vec3::INFINITY], vec![[0, 1, 2]])
            .unwrap_err();
        assert!(e.contains("vertex 2") && e.contains("inf"), "{e}");
        assert!(Mesh::from_triangles(vec![Vec3::ZERO; 3], vec![]).is_err());
    }

    #[test]
    fn bounds_cover_all_positions() {
        assert_eq!(Mesh::default().bounds(), None);
        let mesh = procedural::torus(2.0, 0.5, 16, 8);
        let (lo, hi) = mesh.bounds().unwrap();
        assert!(
            (lo - Vec3::new(-2.5, -0.5, -2.5)).abs().max_element() < 1e-5,
            "{lo}"
        );
        assert!(
            (hi - Vec3::new(2.5, 0.5, 2.5)).abs().max_element() < 1e-5,
            "{hi}"
        );
    }
}
