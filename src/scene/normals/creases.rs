//! [`NormalKind::Crease`](super::NormalKind::Crease): vertices split where the faces around a
//! corner fall into several smooth groups, each group getting its own angle-weighted normal.

use super::{averaged, corner_angle, Weight};
use crate::scene::mesh::Mesh;
use glam::{DVec3, Vec3};
use std::collections::HashMap;

impl Mesh {
    /// [`NormalKind::Crease`](super::NormalKind::Crease): one angle-weighted normal per smooth
    /// group of faces around each corner, splitting vertices where a corner has several groups.
    pub(super) fn split_at_creases(&mut self, degrees: f32) {
        // Vertices no face uses, and corners of faces without area (which cover no pixel),
        // keep the plain smooth normal; it also provides the fallbacks.
        let mut normals = self.computed_normals(Weight::Angle);
        let (group_of, groups) = self.position_groups();
        let faces: Vec<Option<([DVec3; 3], DVec3, DVec3)>> =
            (0..self.triangles.len()).map(|t| self.face(t)).collect();

        // The corners (triangle, k) of usable faces, listed group by group.
        let mut start = vec![0usize; groups + 1];
        for (t, tri) in self.triangles.iter().enumerate() {
            if faces[t].is_some() {
                for &v in tri {
                    start[group_of[v as usize] as usize + 1] += 1;
                }
            }
        }
        for g in 0..groups {
            start[g + 1] += start[g];
        }
        let mut fill = start.clone();
        let mut corners = vec![(0usize, 0usize); start[groups]];
        for (t, tri) in self.triangles.iter().enumerate() {
            if faces[t].is_some() {
                for (k, &v) in tri.iter().enumerate() {
                    let g = group_of[v as usize] as usize;
                    corners[fill[g]] = (t, k);
                    fill[g] += 1;
                }
            }
        }

        // Two neighbours are smoothed when the angle between their normals is at most
        // `degrees`.  The small slack keeps coplanar faces, whose f64 normals may differ in
        // the last bits, together even at 0 degrees.
        let degrees = if degrees.is_nan() {
            0.0
        } else {
            degrees.clamp(0.0, 180.0)
        };
        let min_cos = f64::from(degrees).to_radians().cos() - 1e-9;

        let mut corner_normal: Vec<[Option<Vec3>; 3]> = vec![[None; 3]; self.triangles.len()];
        // Scratch space, reused from group to group.
        let mut parent: Vec<usize> = Vec::new();
        let mut edges: Vec<(u32, usize)> = Vec::new();
        let mut sum: Vec<DVec3> = Vec::new();
        let mut weight: Vec<f64> = Vec::new();
        for g in 0..groups {
            let around = &corners[start[g]..start[g + 1]];
            let unit = |i: usize| faces[around[i].0].as_ref().map_or(DVec3::Z, |f| f.2);
            parent.clear();
            parent.extend(0..around.len());
            // Faces around this corner that share an edge share the group at its other end
            // (by position, so that seams with duplicated vertices still count as shared).
            // Sorting (other end, face) pairs puts the faces of each edge next to each other,
            // without hashing and in O(d log d) even around a fan of d faces.  Comparing every
            // pair of faces on an edge, not just the first two, keeps non-manifold edges
            // correct.
            edges.clear();
            for (i, &(t, k)) in around.iter().enumerate() {
                let tri = self.triangles[t];
                for other in [tri[(k + 1) % 3], tri[(k + 2) % 3]] {
                    edges.push((group_of[other as usize], i));
                }
            }
            edges.sort_unstable();
            for run in edges.chunk_by(|a, b| a.0 == b.0) {
                for (x, &(_, i)) in run.iter().enumerate() {
                    for &(_, j) in &run[..x] {
                        if unit(i).dot(unit(j)) >= min_cos {
                            union(&mut parent, i, j);
                        }
                    }
                }
            }
            sum.clear();
            sum.resize(around.len(), DVec3::ZERO);
            weight.clear();
            weight.resize(around.len(), 0.0);
            for (i, &(t, k)) in around.iter().enumerate() {
                let r = find(&mut parent, i);
                let w = faces[t].as_ref().map_or(0.0, |f| corner_angle(&f.0, k));
                sum[r] += unit(i) * w;
                weight[r] += w;
            }
            for (i, &(t, k)) in around.iter().enumerate() {
                let r = find(&mut parent, i);
                // Faces of one group cancel only at creases near 180 degrees; the face's own
                // normal is then the best guess for its corner.
                let n = averaged(sum[r], weight[r])
                    .unwrap_or(unit(i))
                    .as_vec3()
                    .try_normalize()
                    .unwrap_or(Vec3::Z);
                corner_normal[t][k] = Some(n);
            }
        }

        // Split vertices: a vertex keeps its index for the first normal its corners need;
        // each further normal gets a copy of the vertex appended at the end.  Corners of one
        // smooth group got bit-identical normals above, so they share a vertex.
        let bits = |n: Vec3| n.to_array().map(f32::to_bits);
        let mut first: Vec<Option<[u32; 3]>> = vec![None; self.positions.len()];
        let mut copies: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
        for (t, tri) in self.triangles.iter_mut().enumerate() {
            for k in 0..3 {
                let Some(n) = corner_normal[t][k] else {
                    continue;
                };
                let v = tri[k];
                match first[v as usize] {
                    None => {
                        first[v as usize] = Some(bits(n));
                        normals[v as usize] = n;
                    }
                    Some(b) if b == bits(n) => {}
                    Some(_) => {
                        let positions = &mut self.positions;
                        let uvs = &mut self.uvs;
                        tri[k] = *copies.entry((v, bits(n))).or_insert_with(|| {
                            positions.push(positions[v as usize]);
                            if !uvs.is_empty() {
                                uvs.push(uvs[v as usize]);
                            }
                            normals.push(n);
                            // At most one vertex per triangle corner: a mesh whose corners
                            // overflow u32 could not have been indexed in the first place.
                            (positions.len() - 1) as u32
                        });
                    }
                }
            }
        }
        self.normals = normals;
    }
}

/// The representative of `i`'s set in the union-find forest `parent`, halving paths on the way.
fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Merges the sets of `a` and `b`.
fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    parent[ra.max(rb)] = ra.min(rb);
}

#[cfg(test)]
mod tests {
    use super::super::tests::{corner_normals, face_normals, spheres, welded_cube};
    use crate::scene::mesh::{Mesh, NormalKind};
    use crate::scene::procedural;
    use glam::Vec3;

    #[test]
    fn crease_keeps_a_welded_cube_flat() {
        let welded = welded_cube();
        let expected = face_normals(&welded);
        for degrees in [0.0, 30.0, 89.0] {
            let mut mesh = welded.clone();
            mesh.compute_normals(NormalKind::Crease { degrees });
            mesh.validate().unwrap();
            // Every corner of the 8 touches 3 faces: 8 * 3 vertices, one per face corner.
            assert_eq!(mesh.positions.len(), 24);
            assert_eq!(mesh.triangles.len(), 12);
            assert_eq!(corner_normals(&mesh), expected, "{degrees} degrees");
            // Only the indices changed: the triangles cover the same positions.
            for (old, new) in welded.triangles.iter().zip(&mesh.triangles) {
                assert_eq!(
                    old.map(|i| welded.positions[i as usize]),
                    new.map(|i| mesh.positions[i as usize])
                );
            }
            // The first 8 vertices keep their index and position.
            assert_eq!(mesh.positions[..8], welded.positions[..]);
        }

        // The unwelded cube has one vertex per face corner already: nothing to split.
        let mut cube = procedural::cube(2.0);
        let analytic = cube.clone();
        cube.compute_normals(NormalKind::Crease { degrees: 30.0 });
        assert_eq!(cube, analytic);
    }

    #[test]
    fn wide_creases_smooth_like_angle_weighting() {
        let mut smooth = welded_cube();
        smooth.compute_normals(NormalKind::AngleWeighted);
        for degrees in [90.0, 180.0, 1000.0] {
            let mut mesh = welded_cube();
            mesh.compute_normals(NormalKind::Crease { degrees });
            assert_eq!(mesh.positions.len(), 8, "{degrees} degrees");
            for (a, b) in mesh.normals.iter().zip(&smooth.normals) {
                assert!((*a - *b).length() < 1e-6, "{degrees} degrees: {a} vs {b}");
            }
        }
        // NaN counts as 0 degrees: flat.
        let mut mesh = welded_cube();
        mesh.compute_normals(NormalKind::Crease { degrees: f32::NAN });
        assert_eq!(corner_normals(&mesh), face_normals(&mesh));
    }

    #[test]
    fn crease_leaves_a_sphere_smooth() {
        for sphere in spheres() {
            let mut smooth = sphere.clone();
            smooth.compute_normals(NormalKind::AngleWeighted);
            let mut creased = sphere.clone();
            creased.compute_normals(NormalKind::Crease { degrees: 30.0 });
            creased.validate().unwrap();
            assert_eq!(creased.positions.len(), sphere.positions.len());
            assert_eq!(creased.triangles, sphere.triangles);
            for (a, b) in corner_normals(&creased).iter().zip(corner_normals(&smooth)) {
                assert!((*a - b).length() < 1e-3, "{a} vs {b}");
            }
            // And close to the analytic normals.
            for (a, b) in corner_normals(&creased).iter().zip(corner_normals(&sphere)) {
                assert!(a.dot(b) > 0.99, "{a} vs {b}");
            }
        }
    }

    #[test]
    fn crease_follows_chains_of_faces_around_a_corner() {
        // A cone tip: neighbouring faces differ by about 22 degrees, opposite ones by far more.
        // Connected through their neighbours, all faces are one smooth group: one tip normal
        // along the axis, no split.
        let n = 12;
        let mut positions = vec![Vec3::Y];
        for i in 0..n {
            let a = std::f32::consts::TAU * i as f32 / n as f32;
            positions.push(Vec3::new(a.cos(), 0.0, -a.sin()));
        }
        let triangles: Vec<[u32; 3]> = (0..n).map(|i| [0, 1 + i, 1 + (i + 1) % n]).collect();
        let mut cone = Mesh::from_triangles(positions, triangles).unwrap();
        let faces = face_normals(&cone);
        assert!(faces[0].dot(faces[3 * (n as usize / 2)]) < 0.5f32.sqrt());
        cone.compute_normals(NormalKind::Crease { degrees: 30.0 });
        cone.validate().unwrap();
        assert_eq!(cone.positions.len(), 1 + n as usize);
        assert!(
            (cone.normals[0] - Vec3::Y).length() < 1e-6,
            "{}",
            cone.normals[0]
        );

        // With a sharper crease every face keeps its own normal at the tip.
        cone.compute_normals(NormalKind::Crease { degrees: 10.0 });
        cone.validate().unwrap();
        assert_eq!(cone.triangles.len(), n as usize);
        let tips: Vec<Vec3> = cone
            .triangles
            .iter()
            .map(|t| cone.normals[t[0] as usize])
            .collect();
        let flat: Vec<Vec3> = face_normals(&cone).into_iter().step_by(3).collect();
        for (a, b) in tips.iter().zip(&flat) {
            assert!((*a - *b).length() < 1e-6, "{a} vs {b}");
        }
    }

    #[test]
    fn crease_treats_seams_as_shared_edges() {
        // Two coplanar triangles that do not share vertex indices, only positions: the seam
        // between them is smooth, and no vertex is split.
        let positions = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::X,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::Y,
        ];
        let mut mesh = Mesh::from_triangles(positions, vec![[0, 1, 2], [3, 4, 5]]).unwrap();
        mesh.compute_normals(NormalKind::Crease { degrees: 0.0 });
        assert_eq!(mesh.positions.len(), 6);
        assert_eq!(mesh.normals, vec![Vec3::Z; 6]);
    }
}
