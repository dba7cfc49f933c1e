//! Triangle meshes and their vertex normals.

use glam::{DVec3, Vec3};
use std::collections::HashMap;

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
        };
        mesh.check_not_empty()?;
        mesh.check_positions()?;
        mesh.check_indices()?;
        mesh.compute_vertex_normals();
        Ok(mesh)
    }

    /// Checks the mesh: finite positions, unit normals, indices in range.
    ///
    /// In detail: at least one triangle, every position finite, exactly one normal per
    /// position, every normal finite and of unit length within 1e-3, every index below the
    /// number of positions.  The message names the first offending vertex or triangle.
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
        self.check_indices()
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

    /// Sets every vertex normal to the average of the unit face normals around it.
    ///
    /// A face normal is `normalize((p1 - p0) x (p2 - p0))`, so it points to the side from
    /// which the triangle is counter-clockwise.  Each face is weighted by its corner angle at
    /// the vertex: that makes the result independent of how a polygon was split into
    /// triangles (a cube corner gets exactly `normalize(±1, ±1, ±1)` whichever diagonal its
    /// faces were cut along), where a plain per-triangle average would not be.
    ///
    /// Vertices at exactly the same position count as one corner (OBJ files and
    /// `single_index` loading duplicate vertices along seams): they all get the normal
    /// averaged over every face around that position, so seams do not show.  Zero-area
    /// faces contribute nothing.  Where the faces around a corner cancel, or there is no
    /// face at all, the normal of the first non-degenerate adjacent face is used, else +Z:
    /// the result is always a finite unit vector.  Triangles with an index out of range are
    /// skipped here (and rejected by [`Mesh::validate`]).
    ///
    /// ```
    /// use fiatlux::scene::Mesh;
    /// use glam::Vec3;
    /// let mut mesh = Mesh {
    ///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
    ///     normals: Vec::new(),
    ///     triangles: vec![[0, 1, 2]],
    /// };
    /// mesh.compute_vertex_normals();
    /// // The isolated vertex 3 still gets a unit normal.
    /// assert!(mesh.validate().is_ok());
    /// ```
    pub fn compute_vertex_normals(&mut self) {
        self.normals = self.computed_normals();
    }

    /// For normals that came with the mesh (from a file): replaces every zero-length or
    /// non-finite normal by the computed one (see [`Mesh::compute_vertex_normals`]) and
    /// rescales the others to unit length.  If the number of normals does not match the
    /// number of positions, all normals are computed.
    ///
    /// ```
    /// use fiatlux::scene::Mesh;
    /// use glam::Vec3;
    /// let mut mesh = Mesh {
    ///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
    ///     normals: vec![Vec3::new(0.0, 0.0, 2.0), Vec3::ZERO, Vec3::NAN],
    ///     triangles: vec![[0, 1, 2]],
    /// };
    /// mesh.repair_normals();
    /// assert_eq!(mesh.normals, vec![Vec3::Z; 3]);
    /// ```
    pub fn repair_normals(&mut self) {
        if self.normals.len() != self.positions.len() {
            self.compute_vertex_normals();
            return;
        }
        // Computing normals costs a pass over the whole mesh: only do it if one is needed.
        let mut computed: Option<Vec<Vec3>> = None;
        for i in 0..self.normals.len() {
            match unit(self.normals[i]) {
                Some(n) => self.normals[i] = n,
                None => {
                    let c = computed.get_or_insert_with(|| self.computed_normals());
                    self.normals[i] = c[i];
                }
            }
        }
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

    fn computed_normals(&self) -> Vec<Vec3> {
        let count = self.positions.len();
        // Group vertices by their exact position.  `+ 0.0` maps -0.0 to +0.0, which compare
        // equal as floats but have different bit patterns.
        let mut group_ids: HashMap<[u32; 3], u32> = HashMap::with_capacity(count);
        let group_of: Vec<u32> = self
            .positions
            .iter()
            .map(|p| {
                let key = [
                    (p.x + 0.0).to_bits(),
                    (p.y + 0.0).to_bits(),
                    (p.z + 0.0).to_bits(),
                ];
                let next = group_ids.len() as u32;
                *group_ids.entry(key).or_insert(next)
            })
            .collect();
        let groups = group_ids.len();

        // f64 keeps cross products of tiny or huge (but finite) triangles from under- or
        // overflowing, which f32 would turn into spurious degenerate faces.
        let mut sum = vec![DVec3::ZERO; groups];
        let mut weight = vec![0.0f64; groups];
        let mut fallback: Vec<Option<DVec3>> = vec![None; groups];
        for tri in &self.triangles {
            if tri.iter().any(|&i| i as usize >= count) {
                continue;
            }
            let p = tri.map(|i| self.positions[i as usize].as_dvec3());
            let Some(face) = (p[1] - p[0]).cross(p[2] - p[0]).try_normalize() else {
                continue;
            };
            for k in 0..3 {
                let g = group_of[tri[k] as usize] as usize;
                let a = p[(k + 1) % 3] - p[k];
                let b = p[(k + 2) % 3] - p[k];
                let angle = a.cross(b).length().atan2(a.dot(b));
                sum[g] += face * angle;
                weight[g] += angle;
                fallback[g].get_or_insert(face);
            }
        }

        group_of
            .iter()
            .map(|&g| {
                let g = g as usize;
                // Faces that (nearly) cancel leave a sum whose direction is rounding noise.
                let averaged = if sum[g].length() > 1e-9 * weight[g] {
                    sum[g].try_normalize()
                } else {
                    None
                };
                averaged
                    .or(fallback[g])
                    .and_then(|n| n.as_vec3().try_normalize())
                    .unwrap_or(Vec3::Z)
            })
            .collect()
    }
}

/// `n` scaled to unit length, or `None` when it has no direction (zero or not finite).
/// Normalizing in f64 keeps tiny but valid f32 normals from underflowing.
fn unit(n: Vec3) -> Option<Vec3> {
    n.as_dvec3()
        .try_normalize()
        .and_then(|d| d.as_vec3().try_normalize())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::procedural;

    fn assert_unit(n: Vec3) {
        assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-5, "{n}");
    }

    #[test]
    fn unwelded_cube_gets_diagonal_corner_normals() {
        let cube = procedural::cube(2.0);
        assert_eq!(cube.positions.len(), 24);
        assert_eq!(cube.triangles.len(), 12);
        let mesh = Mesh::from_triangles(cube.positions.clone(), cube.triangles.clone()).unwrap();
        mesh.validate().unwrap();
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            let expected = p.signum().normalize();
            assert!((*n - expected).length() < 1e-6, "corner {p}: {n}");
        }
    }

    #[test]
    fn corner_normals_do_not_depend_on_the_diagonal() {
        // The same unwelded cube, with every other face cut along its other diagonal.
        let mut cube = procedural::cube(1.0);
        for (f, tris) in cube.triangles.chunks_exact_mut(2).enumerate() {
            if f % 2 == 0 {
                let [a, b, c] = tris[0];
                let d = tris[1][2];
                tris[0] = [a, b, d];
                tris[1] = [b, c, d];
            }
        }
        cube.compute_vertex_normals();
        for (p, n) in cube.positions.iter().zip(&cube.normals) {
            assert!(
                (*n - p.signum().normalize()).length() < 1e-6,
                "corner {p}: {n}"
            );
        }
    }

    #[test]
    fn closed_sphere_normals_point_outward() {
        for sphere in [
            procedural::uv_sphere(1.5, 24, 12),
            procedural::icosphere(0.5, 2),
        ] {
            let mut mesh = sphere.clone();
            mesh.normals.clear();
            mesh.compute_vertex_normals();
            mesh.validate().unwrap();
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                assert!(n.dot(p.normalize()) > 0.98, "{p}: {n}");
            }
        }
    }

    #[test]
    fn degenerate_and_isolated_vertices_get_unit_normals() {
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::X * 2.0, // collinear with 0 and 1
            Vec3::Y,
            Vec3::splat(7.0), // used by no triangle
        ];
        let mut mesh = Mesh {
            positions,
            normals: Vec::new(),
            triangles: vec![[0, 1, 2], [0, 0, 0], [0, 1, 3]],
        };
        mesh.compute_vertex_normals();
        mesh.validate().unwrap();
        mesh.normals.iter().for_each(|n| assert_unit(*n));
        // Vertex 2 only touches the degenerate triangle; 4 touches nothing.
        assert_eq!(mesh.normals[2], Vec3::Z);
        assert_eq!(mesh.normals[4], Vec3::Z);
        assert_eq!(mesh.normals[3], Vec3::Z);

        // Only degenerate faces: +Z everywhere, never NaN.
        let mesh = Mesh::from_triangles(vec![Vec3::ONE; 3], vec![[0, 1, 2]]).unwrap();
        assert_eq!(mesh.normals, vec![Vec3::Z; 3]);
    }

    #[test]
    fn cancelling_faces_fall_back_to_an_adjacent_face() {
        // A two-sided sheet: the same triangle in both windings, from different start corners.
        let positions = vec![
            Vec3::ZERO,
            Vec3::new(0.0, 0.3, 0.0),
            Vec3::new(0.0, 0.1, 0.7),
        ];
        let mesh = Mesh::from_triangles(positions, vec![[0, 1, 2], [1, 0, 2]]).unwrap();
        for n in &mesh.normals {
            assert_unit(*n);
            assert!(n.abs().abs_diff_eq(Vec3::X, 1e-6), "{n}");
        }
    }

    #[test]
    fn tiny_and_huge_triangles_still_get_their_face_normal() {
        for s in [1e-20f32, 1e-3, 1e30] {
            let positions = vec![Vec3::ZERO, Vec3::Y * s, Vec3::Z * s];
            let mesh = Mesh::from_triangles(positions, vec![[0, 1, 2]]).unwrap();
            for n in &mesh.normals {
                assert!((*n - Vec3::X).length() < 1e-6, "scale {s}: {n}");
            }
        }
    }

    #[test]
    fn seams_at_signed_zero_are_welded() {
        // Two triangles folded along the z axis, meeting at 0.0 on one side and -0.0 on the other.
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-0.0, -0.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
            Vec3::new(-0.0, 0.0, 1.0),
        ];
        let mesh = Mesh::from_triangles(positions, vec![[0, 1, 2], [3, 4, 5]]).unwrap();
        assert_eq!(mesh.normals[0], mesh.normals[3]);
        assert_eq!(mesh.normals[1], mesh.normals[5]);
        assert!((mesh.normals[0] - Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn repair_keeps_good_normals_and_replaces_bad_ones() {
        let mut mesh = procedural::plane(2.0, 2.0, 1);
        let good = Vec3::new(0.0, 3.0, 4.0);
        mesh.normals[0] = good;
        mesh.normals[1] = Vec3::ZERO;
        mesh.normals[2] = Vec3::new(f32::NAN, 0.0, 1.0);
        mesh.normals[3] = Vec3::new(0.0, f32::INFINITY, 0.0);
        mesh.repair_normals();
        mesh.validate().unwrap();
        assert!((mesh.normals[0] - good / 5.0).length() < 1e-6);
        assert_eq!(&mesh.normals[1..], &[Vec3::Y; 3]);

        // Tiny but valid normals keep their direction.
        mesh.normals[0] = Vec3::new(1e-30, 0.0, 0.0);
        mesh.repair_normals();
        assert_eq!(mesh.normals[0], Vec3::X);

        // A mismatched count recomputes everything.
        mesh.normals.truncate(1);
        mesh.repair_normals();
        assert_eq!(mesh.normals, vec![Vec3::Y; 4]);
    }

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
