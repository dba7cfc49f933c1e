//! Flat-faced meshes: the cube and the plane.

use super::MAX_SEGMENTS;
use crate::scene::Mesh;
use glam::{Vec2, Vec3};

/// An axis-aligned cube of side `size` centred at the origin: 6 faces of 4 vertices each
/// (24 vertices, not shared between faces) with flat face normals, 12 triangles.  Each face
/// has texture coordinates over [0, 1]^2, upright seen from outside.
///
/// ```
/// use fiatlux::scene::procedural::cube;
/// let c = cube(2.0);
/// assert_eq!((c.positions.len(), c.triangles.len()), (24, 12));
/// assert!(c.validate().is_ok());
/// ```
pub fn cube(size: f32) -> Mesh {
    let h = size * 0.5;
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    let mut mesh = Mesh::default();
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let n = axes[axis] * sign;
            // u x v = n: the corners -u-v, +u-v, +u+v, -u+v run counter-clockwise around n.
            let (mut u, mut v) = (axes[(axis + 1) % 3], axes[(axis + 2) % 3]);
            if sign < 0.0 {
                std::mem::swap(&mut u, &mut v);
            }
            let base = mesh.positions.len() as u32;
            for (du, dv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                mesh.positions.push((n + u * du + v * dv) * h);
                mesh.normals.push(n);
                // Each face carries the whole texture, upright seen from outside.
                mesh.uvs.push(Vec2::new((du + 1.0) * 0.5, (dv + 1.0) * 0.5));
            }
            // Cut along the diagonal base-(base + 2): edge 2 of the first triangle, edge 0 of
            // the second.
            mesh.triangles.push([base, base + 1, base + 2]);
            mesh.triangles.push([base, base + 2, base + 3]);
            mesh.polygon_edges.extend([0b011, 0b110]);
        }
    }
    mesh
}

/// A flat rectangle in the XZ plane (y = 0) centred at the origin, facing +Y:
/// `width` along x, `depth` along z, split into `segments` x `segments` cells (clamped to
/// 1..=[`MAX_SEGMENTS`]) of two triangles each.  Vertices are shared between cells.  Texture
/// coordinates run over [0, 1]^2: u along +x, v along -z.
///
/// ```
/// use fiatlux::scene::procedural::plane;
/// use glam::Vec3;
/// let floor = plane(10.0, 4.0, 3);
/// assert_eq!(floor.triangles.len(), 2 * 3 * 3);
/// assert!(floor.normals.iter().all(|n| *n == Vec3::Y));
/// ```
pub fn plane(width: f32, depth: f32, segments: u32) -> Mesh {
    let s = segments.clamp(1, MAX_SEGMENTS);
    let mut mesh = Mesh::default();
    for j in 0..=s {
        let z = depth * (j as f32 / s as f32 - 0.5);
        for i in 0..=s {
            let x = width * (i as f32 / s as f32 - 0.5);
            mesh.positions.push(Vec3::new(x, 0.0, z));
            mesh.normals.push(Vec3::Y);
            // u along +x, v along -z: upright seen from above with -z away from the viewer.
            mesh.uvs
                .push(Vec2::new(i as f32 / s as f32, 1.0 - j as f32 / s as f32));
        }
    }
    let index = |i: u32, j: u32| j * (s + 1) + i;
    for j in 0..s {
        for i in 0..s {
            let (a, b) = (index(i, j), index(i + 1, j));
            let (c, d) = (index(i, j + 1), index(i + 1, j + 1));
            // Seen from +Y (x right, z toward the viewer's bottom) a -> c -> b is
            // counter-clockwise: (c - a) x (b - a) = +Y.
            // The diagonal c-b is edge 1 of the first triangle, edge 0 of the second.
            mesh.triangles.push([a, c, b]);
            mesh.triangles.push([b, c, d]);
            mesh.polygon_edges.extend([0b101, 0b110]);
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::procedural::tests::{assert_outward, assert_winding_agrees, signed_volume};
    use std::collections::HashMap;

    #[test]
    fn cube_has_flat_outward_faces() {
        let c = cube(3.0);
        assert_eq!(c.positions.len(), 24);
        assert_eq!(c.triangles.len(), 12);
        // Corners are sqrt(3) times as far from the centre as face centres.
        assert_outward(&c, |_| Vec3::ZERO, 1.0 / 3f32.sqrt() - 1e-6);
        for tri in &c.triangles {
            let n = c.normals[tri[0] as usize];
            // Flat: all three normals equal the face's axis, every corner lies on that face.
            for &i in tri {
                assert_eq!(c.normals[i as usize], n);
                assert_eq!(c.positions[i as usize].dot(n), 1.5);
            }
            assert_eq!(n.abs().max_element(), 1.0);
        }
        assert!((signed_volume(&c) - 27.0).abs() < 1e-9);
        // Closed up to the unwelded corners: welding by position leaves a watertight mesh.
        let mut welded = c.clone();
        let mut first: HashMap<[u32; 3], u32> = HashMap::new();
        let remap: Vec<u32> = c
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                *first
                    .entry(p.to_array().map(f32::to_bits))
                    .or_insert(i as u32)
            })
            .collect();
        welded
            .triangles
            .iter_mut()
            .flatten()
            .for_each(|i| *i = remap[*i as usize]);
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for &[a, b, c] in &welded.triangles {
            for e in [(a, b), (b, c), (c, a)] {
                *directed.entry(e).or_default() += 1;
            }
        }
        assert!(directed
            .iter()
            .all(|(&(a, b), &n)| n == 1 && directed.get(&(b, a)) == Some(&1)));
    }

    #[test]
    fn plane_faces_up() {
        for s in [1, 4] {
            let p = plane(4.0, 2.0, s);
            assert_eq!(p.positions.len() as u32, (s + 1) * (s + 1));
            assert_eq!(p.triangles.len() as u32, 2 * s * s);
            p.validate().unwrap();
            assert_winding_agrees(&p);
            assert!(p.normals.iter().all(|n| *n == Vec3::Y));
            assert_eq!(
                p.bounds(),
                Some((Vec3::new(-2.0, 0.0, -1.0), Vec3::new(2.0, 0.0, 1.0)))
            );
            let area: f32 = p
                .triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| p.positions[i as usize]);
                    (b - a).cross(c - a).y * 0.5
                })
                .sum();
            assert!((area - 8.0).abs() < 1e-5, "{area}");
        }
    }
}
