//! Spheres: the UV sphere (bands of quads between rings, with texture coordinates) and the
//! icosphere (a subdivided icosahedron).

use super::{MAX_SEGMENTS, MAX_SUBDIVISIONS};
use crate::scene::Mesh;
use glam::{Vec2, Vec3};
use std::collections::HashMap;
use std::f32::consts::{PI, TAU};

/// A UV sphere of the given radius around the origin, poles on the y axis.
///
/// `segments` (clamped to 3..=[`MAX_SEGMENTS`]) vertices per ring of latitude, `rings`
/// (clamped to 2..=[`MAX_SEGMENTS`]) bands from pole to pole, with texture coordinates
/// (u around the y axis, v from the south pole at 0 to the north pole at 1).  The seam
/// column and the poles are repeated for their texture coordinates, at exactly the same
/// positions, so the mesh is watertight once welded by position:
/// `(segments + 1) * (rings - 1) + 2 * segments` vertices and `2 * segments * (rings - 1)`
/// triangles.
///
/// ```
/// use fiatlux::scene::procedural::uv_sphere;
/// let sphere = uv_sphere(1.0, 32, 16);
/// assert_eq!(sphere.positions.len(), 33 * 15 + 2 * 32);
/// assert_eq!(sphere.triangles.len(), 2 * 32 * 15);
/// assert!(sphere.validate().is_ok());
/// ```
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> Mesh {
    let segments = segments.clamp(3, MAX_SEGMENTS);
    let rings = rings.clamp(2, MAX_SEGMENTS);
    let mut mesh = Mesh::default();
    let mut push = |n: Vec3, uv: Vec2| {
        let n = n.normalize();
        mesh.positions.push(n * radius);
        mesh.normals.push(n);
        mesh.uvs.push(uv);
    };
    // u = s / segments around the y axis (the seam column s = segments repeats s = 0 with
    // u = 1), v = 1 at the north pole down to 0 at the south pole.  Each pole has one vertex
    // per segment, at the middle of its u range, so that the cap triangles are not sheared.
    let column = |s: u32| s as f32 / segments as f32;
    for s in 0..segments {
        push(Vec3::Y, Vec2::new(column(s) + 0.5 / segments as f32, 1.0));
    }
    for r in 1..rings {
        let (st, ct) = (PI * r as f32 / rings as f32).sin_cos();
        for s in 0..=segments {
            // The seam's angle is that of column 0 exactly, so the two columns coincide.
            let (sp, cp) = (TAU * (s % segments) as f32 / segments as f32).sin_cos();
            let v = 1.0 - r as f32 / rings as f32;
            push(Vec3::new(st * cp, ct, -st * sp), Vec2::new(column(s), v));
        }
    }
    for s in 0..segments {
        push(-Vec3::Y, Vec2::new(column(s) + 0.5 / segments as f32, 0.0));
    }

    let ring = |r: u32, s: u32| segments + r * (segments + 1) + s;
    let south = |s: u32| segments + (rings - 1) * (segments + 1) + s;
    // The pole caps are true triangles; each quad between two rings is cut along its
    // diagonal a-d, edge 2 of the first triangle and edge 0 of the second.
    for s in 0..segments {
        mesh.triangles.push([s, ring(0, s), ring(0, s + 1)]);
        mesh.polygon_edges.push(0b111);
    }
    for r in 0..rings - 2 {
        for s in 0..segments {
            let (a, b) = (ring(r, s), ring(r, s + 1));
            let (c, d) = (ring(r + 1, s), ring(r + 1, s + 1));
            mesh.triangles.push([a, c, d]);
            mesh.triangles.push([a, d, b]);
            mesh.polygon_edges.extend([0b011, 0b110]);
        }
    }
    for s in 0..segments {
        mesh.triangles
            .push([ring(rings - 2, s), south(s), ring(rings - 2, s + 1)]);
        mesh.polygon_edges.push(0b111);
    }
    mesh
}

/// A sphere made by subdividing an icosahedron `subdivisions` times (clamped to
/// 0..=[`MAX_SUBDIVISIONS`]), each time splitting every triangle into four and pushing the
/// new vertices onto the sphere.  Triangles are nearly uniform in size, unlike a UV
/// sphere's; vertices are shared, so it is watertight: `20 * 4^subdivisions` triangles.
///
/// ```
/// use fiatlux::scene::procedural::icosphere;
/// let sphere = icosphere(2.0, 3);
/// assert_eq!(sphere.triangles.len(), 20 * 64);
/// assert!(sphere.validate().is_ok());
/// ```
pub fn icosphere(radius: f32, subdivisions: u32) -> Mesh {
    let subdivisions = subdivisions.min(MAX_SUBDIVISIONS);
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    // The 12 vertices (0, ±1, ±t) and their cyclic permutations.
    let mut dirs: Vec<Vec3> = Vec::new();
    for a in [-1.0, 1.0] {
        for b in [-t, t] {
            dirs.push(Vec3::new(0.0, a, b));
            dirs.push(Vec3::new(a, b, 0.0));
            dirs.push(Vec3::new(b, 0.0, a));
        }
    }
    // The faces are the triples of mutually adjacent vertices (edge length 2), oriented so
    // that the winding's normal points away from the centre.
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let adjacent = |i: usize, j: usize| (dirs[i].distance(dirs[j]) - 2.0).abs() < 1e-3;
    for i in 0..12 {
        for j in i + 1..12 {
            for k in j + 1..12 {
                if adjacent(i, j) && adjacent(j, k) && adjacent(i, k) {
                    let normal = (dirs[j] - dirs[i]).cross(dirs[k] - dirs[i]);
                    let (a, b, c) = (i as u32, j as u32, k as u32);
                    if normal.dot(dirs[i]) > 0.0 {
                        triangles.push([a, b, c]);
                    } else {
                        triangles.push([a, c, b]);
                    }
                }
            }
        }
    }
    debug_assert_eq!(triangles.len(), 20);
    let mut dirs: Vec<Vec3> = dirs.into_iter().map(Vec3::normalize).collect();

    for _ in 0..subdivisions {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, dirs: &mut Vec<Vec3>| -> u32 {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                dirs.push((dirs[a as usize] + dirs[b as usize]).normalize());
                dirs.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for &[a, b, c] in &triangles {
            let ab = midpoint(a, b, &mut dirs);
            let bc = midpoint(b, c, &mut dirs);
            let ca = midpoint(c, a, &mut dirs);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }

    Mesh {
        positions: dirs.iter().map(|n| *n * radius).collect(),
        normals: dirs,
        triangles,
        polygon_edges: Vec::new(),
        uvs: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::procedural::tests::{assert_outward, assert_watertight, signed_volume};

    #[test]
    fn uv_sphere_is_watertight_and_outward() {
        for (segments, rings) in [(3, 2), (4, 3), (32, 16), (7, 5)] {
            let s = uv_sphere(2.0, segments, rings);
            assert_eq!(
                s.positions.len() as u32,
                (segments + 1) * (rings - 1) + 2 * segments
            );
            assert_eq!(s.triangles.len() as u32, 2 * segments * (rings - 1));
            assert_watertight(&s);
            assert_outward(&s, |_| Vec3::ZERO, 0.9999);
            for p in &s.positions {
                assert!((p.length() - 2.0).abs() < 1e-5);
            }
            assert!(signed_volume(&s) > 0.0);
        }
        let fine = uv_sphere(1.0, 128, 64);
        let v = signed_volume(&fine);
        assert!((v - 4.0 / 3.0 * std::f64::consts::PI).abs() < 0.01, "{v}");
        // Counts are clamped, not trusted.
        assert_eq!(uv_sphere(1.0, 0, 0).triangles.len(), 6);
    }

    #[test]
    fn icosphere_is_watertight_and_outward() {
        for sub in 0..4 {
            let s = icosphere(0.75, sub);
            assert_eq!(s.triangles.len(), 20 * 4usize.pow(sub));
            assert_eq!(s.positions.len(), 10 * 4usize.pow(sub) + 2);
            assert_watertight(&s);
            assert_outward(&s, |_| Vec3::ZERO, 0.9999);
            assert!(signed_volume(&s) > 0.0);
        }
        let v = signed_volume(&icosphere(1.0, 5));
        assert!((v - 4.0 / 3.0 * std::f64::consts::PI).abs() < 0.01, "{v}");
    }
}
