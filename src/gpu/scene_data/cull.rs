//! Object culling: whole objects whose bounding sphere lies outside the view frustum are not
//! dispatched ([`crate::gpu::Skips::mesh_frustum`]).

/// Whether the sphere (`center`, `radius`, object space) lies entirely outside one plane of the
/// view frustum of the clip matrix `mvp`: outside the near or far plane or beyond one side
/// (|x| <= sides.x w, |y| <= sides.y w), by a margin far above the f32 rounding of the clip
/// positions, so that every triangle of the object would have been culled by setup's own
/// per-triangle test.  The sides are the frustum's (1, 1) when setup tests them, else the
/// guard band's, against which setup then clips.
pub(crate) fn sphere_outside(
    mvp: &glam::Mat4,
    center: glam::Vec3,
    radius: f32,
    sides: [f32; 2],
) -> bool {
    let m = mvp.as_dmat4();
    let row = |k: usize| m.row(k);
    let (sx, sy) = (sides[0] as f64, sides[1] as f64);
    let planes = [
        row(2),               // near: z >= 0
        row(3) - row(2),      // far: w - z >= 0
        row(3) * sx + row(0), // left: sx w + x >= 0
        row(3) * sx - row(0), // right
        row(3) * sy + row(1), // top
        row(3) * sy - row(1), // bottom
    ];
    let c = center.as_dvec3().extend(1.0);
    let r = radius as f64;
    planes.iter().any(|p| {
        let n = p.truncate().length();
        let d = p.dot(c);
        // Relative margin: 1e-4 of the plane's own scale at the sphere.
        let margin = 1e-4 * (n * (c.truncate().length() + r) + p.w.abs());
        n > 0.0 && d.is_finite() && d < -(n * r) - margin
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Camera;
    use glam::{Mat4, Vec3};

    /// A camera at z = 5 looking down -z with a 90-degree square frustum, near 1, far 10.
    fn mvp() -> Mat4 {
        let camera = Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 90f32.to_radians(),
            near: 1.0,
            far: 10.0,
            ortho_half_height: None,
        };
        camera.projection(1.0) * camera.view()
    }

    const FRUSTUM: [f32; 2] = [1.0, 1.0];

    #[test]
    fn sphere_inside_or_straddling_is_kept() {
        let m = mvp();
        assert!(!sphere_outside(&m, Vec3::ZERO, 1.0, FRUSTUM));
        // Straddles the near plane (z = 4 in world space) and the right side.
        assert!(!sphere_outside(&m, Vec3::new(0.0, 0.0, 4.0), 0.5, FRUSTUM));
        assert!(!sphere_outside(&m, Vec3::new(5.0, 0.0, 0.0), 0.5, FRUSTUM));
        // Surrounds the whole frustum.
        assert!(!sphere_outside(&m, Vec3::ZERO, 100.0, FRUSTUM));
    }

    #[test]
    fn sphere_beyond_each_plane_is_culled() {
        let m = mvp();
        let r = 0.5;
        // Behind the eye, beyond the far plane (z = -5), and beyond each side at distance 5
        // (half-width 5 there).
        for c in [
            Vec3::new(0.0, 0.0, 6.0),
            Vec3::new(0.0, 0.0, -6.0),
            Vec3::new(-6.0, 0.0, 0.0),
            Vec3::new(6.0, 0.0, 0.0),
            Vec3::new(0.0, 6.0, 0.0),
            Vec3::new(0.0, -6.0, 0.0),
        ] {
            assert!(sphere_outside(&m, c, r, FRUSTUM), "{c}");
        }
    }

    #[test]
    fn sphere_just_outside_is_kept_within_the_margin() {
        // Centre 5.5 beyond the right side's plane x = 5 (at z = 0), radius chosen so the
        // sphere's surface is 1e-6 of the scene scale past the plane: within the f32 rounding
        // margin, so it must be kept (setup decides triangle by triangle).
        let m = mvp();
        let plane_distance = 0.5 / 2f32.sqrt(); // the side planes are at 45 degrees
        assert!(!sphere_outside(
            &m,
            Vec3::new(5.5, 0.0, 0.0),
            plane_distance - 1e-6,
            FRUSTUM
        ));
        assert!(sphere_outside(
            &m,
            Vec3::new(5.5, 0.0, 0.0),
            plane_distance * 0.5,
            FRUSTUM
        ));
    }

    #[test]
    fn guard_band_sides_widen_the_test() {
        let m = mvp();
        let c = Vec3::new(8.0, 0.0, 0.0);
        assert!(sphere_outside(&m, c, 0.5, FRUSTUM));
        assert!(!sphere_outside(&m, c, 0.5, [4.0, 4.0]));
    }

    #[test]
    fn degenerate_inputs_are_never_culled() {
        let m = mvp();
        assert!(!sphere_outside(&m, Vec3::splat(f32::NAN), 1.0, FRUSTUM));
        assert!(!sphere_outside(&Mat4::ZERO, Vec3::ZERO, 1.0, FRUSTUM));
    }
}
