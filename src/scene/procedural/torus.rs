//! The torus.

use super::MAX_SEGMENTS;
use crate::scene::Mesh;
use glam::{Vec2, Vec3};
use std::f32::consts::TAU;

/// A torus around the y axis, centred at the origin: the tube's centre line is a circle of
/// radius `major` in the XZ plane, the tube has radius `minor` (use `major > minor > 0`).
///
/// `segments` steps around the y axis, `sides` around the tube (both clamped to
/// 3..=[`MAX_SEGMENTS`]), with texture coordinates u = i / segments along the ring and
/// v = j / sides around the tube.  Both seams are repeated for their texture coordinates, at
/// exactly the same positions, so it is watertight once welded by position:
/// `(segments + 1) * (sides + 1)` vertices and `2 * segments * sides` triangles.
///
/// ```
/// use fiatlux::scene::procedural::torus;
/// let ring = torus(1.0, 0.25, 48, 16);
/// assert_eq!(ring.triangles.len(), 2 * 48 * 16);
/// assert!(ring.validate().is_ok());
/// ```
pub fn torus(major: f32, minor: f32, segments: u32, sides: u32) -> Mesh {
    let segments = segments.clamp(3, MAX_SEGMENTS);
    let sides = sides.clamp(3, MAX_SEGMENTS);
    let mut mesh = Mesh::default();
    for i in 0..=segments {
        // The seams (i = segments, j = sides) take the angles of i = 0 and j = 0 exactly, so
        // their vertices coincide with those of the first row and column.
        let (su, cu) = (TAU * (i % segments) as f32 / segments as f32).sin_cos();
        let radial = Vec3::new(cu, 0.0, su);
        for j in 0..=sides {
            let (sv, cv) = (TAU * (j % sides) as f32 / sides as f32).sin_cos();
            let n = (radial * cv + Vec3::Y * sv).normalize();
            mesh.positions.push(radial * major + n * minor);
            mesh.normals.push(n);
            mesh.uvs.push(Vec2::new(
                i as f32 / segments as f32,
                j as f32 / sides as f32,
            ));
        }
    }
    let index = |i: u32, j: u32| i * (sides + 1) + j;
    for i in 0..segments {
        for j in 0..sides {
            let a = index(i, j);
            let b = index(i + 1, j);
            let c = index(i + 1, j + 1);
            let d = index(i, j + 1);
            // Around the tube (j) then along the ring (i) is counter-clockwise from outside.
            // The diagonal c-a is edge 2 of the first triangle, edge 0 of the second.
            mesh.triangles.push([a, d, c]);
            mesh.triangles.push([a, c, b]);
            mesh.polygon_edges.extend([0b011, 0b110]);
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::procedural::tests::{assert_outward, assert_watertight, signed_volume};

    #[test]
    fn torus_is_watertight_and_outward() {
        let (major, minor) = (1.5f32, 0.4f32);
        for (segments, sides) in [(3, 3), (24, 12), (64, 5)] {
            let t = torus(major, minor, segments, sides);
            assert_eq!(t.positions.len() as u32, (segments + 1) * (sides + 1));
            assert_watertight(&t);
            // Outward from the point of the tube's centre circle nearest to the vertex.
            assert_outward(&t, |p| Vec3::new(p.x, 0.0, p.z).normalize() * major, 0.9999);
            assert!(signed_volume(&t) > 0.0);
        }
        let v = signed_volume(&torus(major, minor, 256, 128));
        let exact = 2.0 * std::f64::consts::PI.powi(2) * major as f64 * (minor as f64).powi(2);
        assert!((v - exact).abs() / exact < 1e-3, "{v} vs {exact}");
    }
}
