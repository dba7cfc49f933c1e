//! Procedural meshes.
//!
//! Every mesh here is counter-clockwise seen from outside (the front), with unit normals
//! that point outward, computed analytically where the surface has a closed form.  The
//! closed ones ([`uv_sphere`], [`icosphere`], [`torus()`]) are watertight once welded by
//! position (the UV sphere and the torus repeat their seams for the texture coordinates):
//! every edge belongs to exactly two triangles, traversed in opposite directions.
//!
//! [`uv_sphere`], [`cube`], [`plane`] and [`torus()`] carry texture coordinates
//! ([`Mesh::uvs`]); [`icosphere`] and [`triangle_soup`] have none.
//!
//! The meshes made of quads ([`plane`], [`cube`], [`torus()`] and the bands of [`uv_sphere`])
//! cut each quad into two triangles and mark the diagonal as no polygon edge in
//! [`Mesh::polygon_edges`], so a wireframe shows the quads; [`icosphere`] and
//! [`triangle_soup`] are made of triangles and leave the list empty.
//!
//! Counts are clamped to a sensible range (documented per function) so that no argument can
//! produce a degenerate topology or vertex indices that overflow `u32`.  Sizes are used as
//! given: they should be finite and positive.
//!
//! [`Mesh::uvs`]: super::Mesh::uvs
//! [`Mesh::polygon_edges`]: super::Mesh::polygon_edges

mod flat;
mod soup;
mod sphere;
mod torus;

pub use flat::{cube, plane};
pub use soup::{triangle_soup, SplitMix64};
pub use sphere::{icosphere, uv_sphere};
pub use torus::torus;

/// Upper bound on every segment / ring / side count, so that vertex indices fit in `u32`.
pub const MAX_SEGMENTS: u32 = 1 << 15;

/// Upper bound on the subdivision level of [`icosphere`] (10 gives ~21 million triangles).
pub const MAX_SUBDIVISIONS: u32 = 10;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Mesh;
    use glam::Vec3;
    use std::collections::HashMap;
    use std::collections::HashSet;

    /// Every directed edge appears once and its reverse once: each undirected edge is shared
    /// by exactly two triangles that traverse it in opposite directions.
    pub(super) fn assert_watertight(mesh: &Mesh) {
        let mesh = &welded(mesh);
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for &[a, b, c] in &mesh.triangles {
            assert!(
                a != b && b != c && a != c,
                "degenerate triangle {a} {b} {c}"
            );
            for e in [(a, b), (b, c), (c, a)] {
                *directed.entry(e).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &directed {
            assert_eq!(n, 1, "edge {a}->{b} used {n} times in the same direction");
            assert_eq!(
                directed.get(&(b, a)),
                Some(&1),
                "edge {a}-{b} has no opposite twin"
            );
        }
        // Every vertex is used.
        let mut used = vec![false; mesh.positions.len()];
        mesh.triangles
            .iter()
            .flatten()
            .for_each(|&i| used[i as usize] = true);
        assert!(used.iter().all(|&u| u), "unused vertex");
    }

    /// Unit normals pointing away from `centre(p)` (the cosine of the angle between them at
    /// least `min_cos`), and windings that agree with them.
    pub(super) fn assert_outward(mesh: &Mesh, centre: impl Fn(Vec3) -> Vec3, min_cos: f32) {
        mesh.validate().unwrap();
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!((n.length() - 1.0).abs() < 1e-5, "{n}");
            let out = (*p - centre(*p)).normalize();
            assert!(
                n.dot(out) >= min_cos,
                "normal {n} at {p} does not point outward"
            );
        }
        assert_winding_agrees(mesh);
    }

    pub(super) fn assert_winding_agrees(mesh: &Mesh) {
        for tri in &mesh.triangles {
            let [p0, p1, p2] = tri.map(|i| mesh.positions[i as usize]);
            let face = (p1 - p0).cross(p2 - p0).normalize();
            for &i in tri {
                let n = mesh.normals[i as usize];
                assert!(
                    face.dot(n) > 0.0,
                    "triangle {tri:?}: face {face} vs normal {n}"
                );
            }
        }
    }

    /// Signed volume by the divergence theorem: positive iff the surface is outward-facing.
    pub(super) fn signed_volume(mesh: &Mesh) -> f64 {
        mesh.triangles
            .iter()
            .map(|tri| {
                let [a, b, c] = tri.map(|i| mesh.positions[i as usize].as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    /// `mesh` with the vertices at equal positions merged into one (the first), the others
    /// removed: what is left of seams repeated for their texture coordinates.
    fn welded(mesh: &Mesh) -> Mesh {
        let mut first: HashMap<[u32; 3], u32> = HashMap::new();
        let mut kept = Mesh::default();
        let remap: Vec<u32> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(p, n)| {
                *first
                    .entry(p.to_array().map(f32::to_bits))
                    .or_insert_with(|| {
                        kept.positions.push(*p);
                        kept.normals.push(*n);
                        kept.positions.len() as u32 - 1
                    })
            })
            .collect();
        kept.triangles = mesh
            .triangles
            .iter()
            .map(|t| t.map(|i| remap[i as usize]))
            .collect();
        kept.polygon_edges = mesh.polygon_edges.clone();
        kept
    }

    #[test]
    fn seams_repeat_positions_with_their_texture_coordinates() {
        for mesh in [
            uv_sphere(1.0, 12, 6),
            torus(1.0, 0.3, 10, 7),
            plane(2.0, 2.0, 3),
            cube(1.0),
        ] {
            assert_eq!(mesh.uvs.len(), mesh.positions.len());
            assert!(mesh.validate().is_ok());
            assert!(mesh
                .uvs
                .iter()
                .all(|uv| (0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)));
        }
        for mesh in [uv_sphere(1.0, 12, 6), torus(1.0, 0.3, 10, 7)] {
            // No triangle spans the seam: its u range stays below half the texture.
            for t in &mesh.triangles {
                let u = t.map(|i| mesh.uvs[i as usize].x);
                let span = u.iter().cloned().fold(f32::MIN, f32::max)
                    - u.iter().cloned().fold(f32::MAX, f32::min);
                assert!(span < 0.5, "triangle {t:?} has u {u:?}");
            }
        }
        assert!(icosphere(1.0, 1).uvs.is_empty());
    }

    /// The set bits of all polygon edge flags.
    fn polygon_edge_bits(mesh: &Mesh) -> u32 {
        (0..mesh.triangles.len())
            .map(|i| mesh.polygon_edge_flags(i).count_ones())
            .sum()
    }

    /// The undirected edges a wireframe of `mesh` draws.
    fn wire_edges(mesh: &Mesh) -> HashSet<(u32, u32)> {
        let mut edges = HashSet::new();
        for (i, t) in mesh.triangles.iter().enumerate() {
            for k in 0..3 {
                if mesh.polygon_edge_flags(i) & (1 << k) != 0 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    edges.insert((a.min(b), a.max(b)));
                }
            }
        }
        edges
    }

    /// Triangles `first..` come in pairs, each a quad cut along a diagonal: the one edge the
    /// two triangles share is the diagonal, unflagged in both, and every other edge is a
    /// polygon edge.
    fn assert_quad_pairs(mesh: &Mesh, first: usize, pairs: usize) {
        for q in 0..pairs {
            let (i, j) = (first + 2 * q, first + 2 * q + 1);
            let edge = |t: usize, k: usize| {
                let tri = mesh.triangles[t];
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                (a.min(b), a.max(b))
            };
            for (t, other) in [(i, j), (j, i)] {
                let flags = mesh.polygon_edge_flags(t);
                for k in 0..3 {
                    let shared = (0..3).any(|m| edge(other, m) == edge(t, k));
                    assert_eq!(
                        flags & (1 << k) == 0,
                        shared,
                        "triangle {t} edge {k}: flags {flags:#05b}"
                    );
                }
            }
        }
    }

    #[test]
    fn quad_meshes_flag_their_diagonals() {
        let c = cube(2.0);
        assert_eq!(c.polygon_edges.len(), c.triangles.len());
        assert_eq!(polygon_edge_bits(&c), 6 * 4);
        assert_quad_pairs(&c, 0, 6);
        // Every wireframe edge is a cube edge, of length 2, never a face diagonal.
        for (a, b) in wire_edges(&c) {
            let d = c.positions[a as usize].distance(c.positions[b as usize]);
            assert!((d - 2.0).abs() < 1e-6, "{a}-{b}: {d}");
        }
        assert_eq!(wire_edges(&c).len(), 24);

        for s in [1, 3] {
            let p = plane(4.0, 2.0, s);
            assert_eq!(p.polygon_edges.len(), p.triangles.len());
            assert_eq!(polygon_edge_bits(&p), 4 * s * s);
            assert_quad_pairs(&p, 0, (s * s) as usize);
            // The grid lines: s + 1 rows and columns of s edges each.
            assert_eq!(wire_edges(&p).len() as u32, 2 * s * (s + 1));
            for (a, b) in wire_edges(&p) {
                let d = p.positions[b as usize] - p.positions[a as usize];
                assert!(d.x == 0.0 || d.z == 0.0, "{a}-{b} is not a grid line");
            }
        }

        for (segments, sides) in [(3, 3), (24, 12)] {
            let t = torus(1.5, 0.4, segments, sides);
            assert_eq!(t.polygon_edges.len(), t.triangles.len());
            assert_eq!(polygon_edge_bits(&t), 4 * segments * sides);
            assert_quad_pairs(&t, 0, (segments * sides) as usize);
            // Around the ring and around the tube, one edge each per vertex.
            assert_eq!(wire_edges(&welded(&t)).len() as u32, 2 * segments * sides);
        }

        for (segments, rings) in [(3, 2), (4, 3), (32, 16)] {
            let s = uv_sphere(1.0, segments, rings);
            assert_eq!(s.polygon_edges.len(), s.triangles.len());
            // Caps of true triangles, quads between the rings.
            let (caps, quads) = (2 * segments, segments * (rings - 2));
            assert_eq!(polygon_edge_bits(&s), 3 * caps + 4 * quads);
            assert!(s.polygon_edges[..segments as usize]
                .iter()
                .chain(&s.polygon_edges[(segments + 2 * quads) as usize..])
                .all(|&f| f == 0b111));
            assert_quad_pairs(&s, segments as usize, quads as usize);
            // `rings` edges along each meridian, `segments` around each of the inner rings.
            assert_eq!(
                wire_edges(&welded(&s)).len() as u32,
                segments * rings + segments * (rings - 1)
            );
        }
    }

    #[test]
    fn triangle_meshes_have_no_polygon_edge_flags() {
        assert!(icosphere(1.0, 2).polygon_edges.is_empty());
        let soup = triangle_soup(10, 3, 1.0, 0.1);
        assert!(soup.polygon_edges.is_empty());
        assert_eq!(polygon_edge_bits(&soup), 3 * 10);
    }
}
