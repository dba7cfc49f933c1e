//! Vertex normals of a [`Mesh`]: the [`NormalKind`]s (plain, area- and angle-weighted
//! averages of the face normals, creases that stay sharp), the repair of normals that came
//! from a file, and the welding of vertices at the same position into one corner.

use super::mesh::Mesh;
use glam::{DVec3, Vec3};
use std::collections::HashMap;

mod creases;

/// How [`Mesh::compute_normals`] derives vertex normals from the faces around a vertex.
///
/// All kinds treat vertices at exactly the same position as one corner, and all give a
/// finite unit normal for every vertex (see [`Mesh::compute_vertex_normals`] for the
/// fallbacks).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum NormalKind {
    /// The lecture's plain average of the unit face normals around the vertex.  It depends
    /// on how polygons were triangulated: a quad face cut into two triangles counts twice at
    /// the two corners on its diagonal.
    Average,
    /// Each face normal weighted by the triangle's area (the sum of the unnormalised cross
    /// products): large faces dominate, slivers hardly count.
    AreaWeighted,
    /// Each face normal weighted by its corner angle at the vertex, independent of the
    /// triangulation.  The default, and what [`Mesh::compute_vertex_normals`] does.
    #[default]
    AngleWeighted,
    /// Angle-weighted, but edges whose faces meet at more than `degrees` stay sharp: around
    /// each corner the faces are split into smooth groups, two faces belonging to the same
    /// group when a chain of faces across shared edges connects them in which neighbours'
    /// normals differ by at most `degrees`.  Every group gets its own normal, so vertices are
    /// split (positions duplicated) where a corner needs more than one; the triangles keep
    /// their order and count.  A cube stays a cube, a finely tessellated sphere stays smooth.
    /// `degrees` is clamped to 0..=180 (NaN counts as 0): 0 gives flat faces (only coplanar
    /// neighbours merge), 180 the same normals as [`NormalKind::AngleWeighted`].
    Crease {
        /// Largest angle between two neighbouring faces' normals that is still smoothed.
        degrees: f32,
    },
}

/// How much one face counts at one of its corners, for the kinds that average over all faces
/// around a corner.
#[derive(Clone, Copy, Debug)]
enum Weight {
    Unit,
    Area,
    Angle,
}

impl Weight {
    /// The weight of face `p` (with unnormalised normal `cross`) at corner `k`.
    fn of(self, p: &[DVec3; 3], k: usize, cross: DVec3) -> f64 {
        match self {
            Weight::Unit => 1.0,
            // |cross| is twice the area; the factor 2 cancels when normalizing.
            Weight::Area => cross.length(),
            Weight::Angle => corner_angle(p, k),
        }
    }
}

/// The interior angle of triangle `p` at corner `k`, in radians.  atan2 of |a x b| and a.b
/// stays accurate for angles near 0 and pi, where acos of the normalized dot product would not.
fn corner_angle(p: &[DVec3; 3], k: usize) -> f64 {
    let a = p[(k + 1) % 3] - p[k];
    let b = p[(k + 2) % 3] - p[k];
    a.cross(b).length().atan2(a.dot(b))
}

impl Mesh {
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
    ///     polygon_edges: Vec::new(),
    ///     uvs: Vec::new(),
    /// };
    /// mesh.compute_vertex_normals();
    /// // The isolated vertex 3 still gets a unit normal.
    /// assert!(mesh.validate().is_ok());
    /// ```
    pub fn compute_vertex_normals(&mut self) {
        self.normals = self.computed_normals(Weight::Angle);
    }

    /// Recomputes all vertex normals with the given kind, replacing any normals the mesh had.
    ///
    /// [`NormalKind::Average`], [`NormalKind::AreaWeighted`] and
    /// [`NormalKind::AngleWeighted`] keep the vertices as they are (the last one is
    /// [`Mesh::compute_vertex_normals`]).  [`NormalKind::Crease`] may add vertices: a corner
    /// whose faces fall into several smooth groups gets one vertex per group, the first
    /// keeping the original index and the others appended at the end, with the same
    /// position.  Triangles keep their order (so triangle ids do not change), only their
    /// indices are rewritten.  The fallbacks of [`Mesh::compute_vertex_normals`] apply to all
    /// kinds: every normal is a finite unit vector.
    ///
    /// ```
    /// use fiatlux::scene::mesh::{Mesh, NormalKind};
    /// use glam::Vec3;
    /// // Two triangles folded by 90 degrees along the edge from vertex 0 to vertex 1.
    /// let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
    /// let mut mesh = Mesh::from_triangles(positions, vec![[0, 1, 2], [1, 0, 3]])?;
    /// mesh.compute_normals(NormalKind::Crease { degrees: 30.0 });
    /// // The fold stays sharp: vertices 0 and 1 were split, one copy per face.
    /// assert_eq!(mesh.positions.len(), 6);
    /// assert_eq!(mesh.triangles[0].map(|i| mesh.normals[i as usize]), [Vec3::Z; 3]);
    /// assert_eq!(mesh.triangles[1].map(|i| mesh.normals[i as usize]), [Vec3::Y; 3]);
    /// # Ok::<(), String>(())
    /// ```
    pub fn compute_normals(&mut self, kind: NormalKind) {
        match kind {
            NormalKind::Average => self.normals = self.computed_normals(Weight::Unit),
            NormalKind::AreaWeighted => self.normals = self.computed_normals(Weight::Area),
            NormalKind::AngleWeighted => self.normals = self.computed_normals(Weight::Angle),
            NormalKind::Crease { degrees } => self.split_at_creases(degrees),
        }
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
    ///     polygon_edges: Vec::new(),
    ///     uvs: Vec::new(),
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
                    let c = computed.get_or_insert_with(|| self.computed_normals(Weight::Angle));
                    self.normals[i] = c[i];
                }
            }
        }
    }

    /// Every vertex's position group: vertices at exactly the same position share one.  Returns
    /// the group of each vertex and the number of groups.
    fn position_groups(&self) -> (Vec<u32>, usize) {
        // `+ 0.0` maps -0.0 to +0.0, which compare equal as floats but have different bit
        // patterns.
        let mut group_ids: HashMap<[u32; 3], u32> = HashMap::with_capacity(self.positions.len());
        let group_of = self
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
        (group_of, group_ids.len())
    }

    /// The corners of triangle `t` in f64 and its unnormalised and unit face normal, or `None`
    /// for a triangle with an index out of range or without area.
    ///
    /// f64 keeps cross products of tiny or huge (but finite) triangles from under- or
    /// overflowing, which f32 would turn into spurious degenerate faces.
    fn face(&self, t: usize) -> Option<([DVec3; 3], DVec3, DVec3)> {
        let tri = self.triangles[t];
        if tri.iter().any(|&i| i as usize >= self.positions.len()) {
            return None;
        }
        let p = tri.map(|i| self.positions[i as usize].as_dvec3());
        let cross = (p[1] - p[0]).cross(p[2] - p[0]);
        let unit = cross.try_normalize()?;
        Some((p, cross, unit))
    }

    fn computed_normals(&self, weighting: Weight) -> Vec<Vec3> {
        let (group_of, groups) = self.position_groups();
        let mut sum = vec![DVec3::ZERO; groups];
        let mut weight = vec![0.0f64; groups];
        let mut fallback: Vec<Option<DVec3>> = vec![None; groups];
        for (t, tri) in self.triangles.iter().enumerate() {
            let Some((p, cross, face)) = self.face(t) else {
                continue;
            };
            for k in 0..3 {
                let g = group_of[tri[k] as usize] as usize;
                let w = weighting.of(&p, k, cross);
                sum[g] += face * w;
                weight[g] += w;
                fallback[g].get_or_insert(face);
            }
        }

        group_of
            .iter()
            .map(|&g| {
                let g = g as usize;
                averaged(sum[g], weight[g])
                    .or(fallback[g])
                    .and_then(|n| n.as_vec3().try_normalize())
                    .unwrap_or(Vec3::Z)
            })
            .collect()
    }
}

/// The direction of a weighted sum of unit normals, or `None` when the faces (nearly) cancel
/// and what is left of the sum is rounding noise.
fn averaged(sum: DVec3, weight: f64) -> Option<DVec3> {
    if sum.length() > 1e-9 * weight {
        sum.try_normalize()
    } else {
        None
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
pub(super) mod tests {
    use super::*;
    use crate::scene::procedural;

    fn assert_unit(n: Vec3) {
        assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-5, "{n}");
    }

    /// A closed sphere of each tessellation: uv (quads and pole triangles) and icosphere.
    pub(super) fn spheres() -> [Mesh; 2] {
        [
            procedural::uv_sphere(1.5, 24, 12),
            procedural::icosphere(0.5, 2),
        ]
    }

    /// Positions for degenerate input: three on a line, one beside it, one far away.
    fn degenerate_positions() -> Vec<Vec3> {
        vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::X * 2.0, // collinear with 0 and 1
            Vec3::Y,
            Vec3::splat(7.0), // used by no triangle
        ]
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
                // The diagonal b-d is edge 1 of the first triangle, edge 2 of the second.
                cube.polygon_edges[2 * f..2 * f + 2].copy_from_slice(&[0b101, 0b011]);
            }
        }
        cube.validate().unwrap();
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
        for sphere in spheres() {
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
        let positions = degenerate_positions();
        let mut mesh = Mesh {
            positions,
            normals: Vec::new(),
            triangles: vec![[0, 1, 2], [0, 0, 0], [0, 1, 3]],
            polygon_edges: Vec::new(),
            uvs: Vec::new(),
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

    /// The cube with its 8 corners shared by all faces (the procedural one has 24 vertices,
    /// 4 per face).  Triangles keep the procedural cube's order and diagonals.
    pub(super) fn welded_cube() -> Mesh {
        let cube = procedural::cube(2.0);
        let mut positions: Vec<Vec3> = Vec::new();
        let mut index = |p: Vec3| match positions.iter().position(|q| *q == p) {
            Some(i) => i as u32,
            None => {
                positions.push(p);
                positions.len() as u32 - 1
            }
        };
        let triangles = cube
            .triangles
            .iter()
            .map(|t| t.map(|i| index(cube.positions[i as usize])))
            .collect();
        let mesh = Mesh::from_triangles(positions, triangles).unwrap();
        assert_eq!(mesh.positions.len(), 8);
        mesh
    }

    /// `mesh` with each quad (triangle pair) cut along the diagonal through the corners with
    /// an even number of negative coordinates.  Those four corners form a tetrahedron whose
    /// six edges are one diagonal per face, so every cube corner touches either both
    /// triangles of each of its three faces or one of each: per-triangle weightings are then
    /// as symmetric as the angle weighting.
    fn cut_along_even_diagonals(mut mesh: Mesh) -> Mesh {
        for quad in mesh.triangles.chunks_exact_mut(2) {
            let [a, b, c] = quad[0];
            let d = quad[1][2];
            let even = |v: u32| {
                mesh.positions[v as usize]
                    .cmplt(Vec3::ZERO)
                    .bitmask()
                    .count_ones()
                    .is_multiple_of(2)
            };
            if !even(a) {
                quad[0] = [a, b, d];
                quad[1] = [b, c, d];
            }
            assert!(quad
                .iter()
                .all(|t| t.iter().filter(|&&v| even(v)).count() == 2));
        }
        mesh
    }

    /// The normal at every triangle corner, in triangle order.
    pub(in crate::scene) fn corner_normals(mesh: &Mesh) -> Vec<Vec3> {
        mesh.triangles
            .iter()
            .flat_map(|t| t.map(|i| mesh.normals[i as usize]))
            .collect()
    }

    /// The unit face normal of every triangle, once per corner.
    pub(super) fn face_normals(mesh: &Mesh) -> Vec<Vec3> {
        mesh.triangles
            .iter()
            .flat_map(|t| {
                let p = t.map(|i| mesh.positions[i as usize]);
                [(p[1] - p[0]).cross(p[2] - p[0]).normalize(); 3]
            })
            .collect()
    }

    #[test]
    fn all_averages_give_a_symmetric_welded_cube_diagonal_corners() {
        let welded = cut_along_even_diagonals(welded_cube());
        for kind in [
            NormalKind::Average,
            NormalKind::AreaWeighted,
            NormalKind::AngleWeighted,
        ] {
            let mut mesh = welded.clone();
            mesh.compute_normals(kind);
            mesh.validate().unwrap();
            assert_eq!(mesh.positions.len(), 8);
            assert_eq!(mesh.triangles, welded.triangles);
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                let expected = p.signum().normalize();
                assert!((*n - expected).length() < 1e-6, "{kind:?} at {p}: {n}");
            }
        }
    }

    #[test]
    fn plain_average_depends_on_the_diagonals_angle_weighting_does_not() {
        // The procedural cube's diagonals run through (1, 1, 1) on the three positive faces
        // and through (-1, -1, -1) on the negative ones.  At (1, -1, -1) the +x face's two
        // triangles meet, but only one triangle each of the -y and -z faces.
        let mut average = welded_cube();
        average.compute_normals(NormalKind::Average);
        let mut angle = welded_cube();
        angle.compute_normals(NormalKind::AngleWeighted);
        let mut area = welded_cube();
        area.compute_normals(NormalKind::AreaWeighted);
        let corner = Vec3::new(1.0, -1.0, -1.0);
        let v = average.positions.iter().position(|p| *p == corner).unwrap();
        // Plain average: (2 x - y - z) / sqrt(6); the area weights are all equal here.
        let expected = Vec3::new(2.0, -1.0, -1.0) / 6f32.sqrt();
        assert!(
            (average.normals[v] - expected).length() < 1e-6,
            "{}",
            average.normals[v]
        );
        assert!(
            (area.normals[v] - expected).length() < 1e-6,
            "{}",
            area.normals[v]
        );
        // Angle weighting: 45 + 45 degrees on +x, 90 on -y and -z.
        assert!((angle.normals[v] - corner.normalize()).length() < 1e-6);
        for (p, n) in angle.positions.iter().zip(&angle.normals) {
            assert!((*n - p.signum().normalize()).length() < 1e-6, "{p}: {n}");
        }
    }

    #[test]
    fn area_weighting_favours_the_big_triangle() {
        // Vertex 0 is shared by a big triangle facing +z (|cross| = 4) and a small one facing
        // +y (|cross| = 1), both with a right angle at vertex 0.
        let positions = vec![Vec3::ZERO, Vec3::X * 2.0, Vec3::Y * 2.0, Vec3::Z, Vec3::X];
        let triangles = vec![[0, 1, 2], [0, 3, 4]];
        let mesh = Mesh::from_triangles(positions, triangles).unwrap();
        let normal = |kind| {
            let mut m = mesh.clone();
            m.compute_normals(kind);
            m.validate().unwrap();
            m.normals[0]
        };
        let even = Vec3::new(0.0, 1.0, 1.0) / 2f32.sqrt();
        let by_area = Vec3::new(0.0, 1.0, 4.0) / 17f32.sqrt();
        assert!((normal(NormalKind::Average) - even).length() < 1e-6);
        assert!((normal(NormalKind::AngleWeighted) - even).length() < 1e-6);
        assert!((normal(NormalKind::AreaWeighted) - by_area).length() < 1e-6);
    }
    #[test]
    fn every_kind_gives_unit_normals_on_degenerate_input() {
        let positions = degenerate_positions();
        let triangles = vec![[0, 1, 2], [0, 0, 0], [0, 1, 3], [1, 0, 3]];
        for kind in [
            NormalKind::Average,
            NormalKind::AreaWeighted,
            NormalKind::AngleWeighted,
            NormalKind::Crease { degrees: 30.0 },
            NormalKind::Crease { degrees: 180.0 },
        ] {
            let mut mesh = Mesh {
                positions: positions.clone(),
                normals: Vec::new(),
                triangles: triangles.clone(),
                polygon_edges: Vec::new(),
                uvs: Vec::new(),
            };
            mesh.compute_normals(kind);
            mesh.validate().unwrap();
            assert_eq!(mesh.triangles.len(), 4);
            mesh.normals.iter().for_each(|n| assert_unit(*n));
        }
    }

    #[test]
    fn default_kind_is_the_angle_weighting() {
        assert_eq!(NormalKind::default(), NormalKind::AngleWeighted);
        let mut a = welded_cube();
        let mut b = a.clone();
        a.compute_vertex_normals();
        b.compute_normals(NormalKind::default());
        assert_eq!(a, b);
    }

    #[test]
    fn normals_keep_the_polygon_edge_flags_with_their_triangles() {
        // The welded cube with the procedural cube's flags: the crease split rewrites
        // indices but keeps triangle order, so the flags still belong to their triangles.
        let mut welded = welded_cube();
        welded.polygon_edges = procedural::cube(2.0).polygon_edges;
        for kind in [
            NormalKind::Average,
            NormalKind::AreaWeighted,
            NormalKind::AngleWeighted,
            NormalKind::Crease { degrees: 30.0 },
        ] {
            let mut mesh = welded.clone();
            mesh.compute_normals(kind);
            mesh.validate().unwrap();
            assert_eq!(mesh.polygon_edges, welded.polygon_edges, "{kind:?}");
        }
        let mut mesh = welded.clone();
        mesh.normals.clear();
        mesh.repair_normals();
        assert_eq!(mesh.polygon_edges, welded.polygon_edges);
        assert!(Mesh::from_triangles(welded.positions, welded.triangles)
            .unwrap()
            .polygon_edges
            .is_empty());
    }
}
