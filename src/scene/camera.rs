//! The camera and its matrices (Vulkan conventions): a pinhole (perspective) camera, or an
//! orthographic one.

use crate::{Error, Result};
use glam::{Mat4, Vec3, Vec4};

/// A camera looking from `eye` at `target`: perspective with the field of view `fov_y`, or
/// orthographic when `ortho_half_height` is set.
///
/// Clip space follows Vulkan: x right, y down, depth z/w in [0, 1] from `near` to `far`.
/// Pixel (0, 0) is the top-left corner of the image.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Position of the eye in world space.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up direction (need not be orthogonal to the view direction).
    pub up: Vec3,
    /// Vertical field of view in radians.
    pub fov_y: f32,
    /// Distance of the near plane (> 0).
    pub near: f32,
    /// Distance of the far plane (> near).
    pub far: f32,
    /// `Some(h)`: an orthographic camera whose view volume is `2 h` high (and `2 h aspect`
    /// wide) in world units, with parallel rays along the view direction; `fov_y` is then
    /// unused.  `None`: perspective.
    pub ortho_half_height: Option<f32>,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 45f32.to_radians(),
            near: 0.1,
            far: 100.0,
            ortho_half_height: None,
        }
    }
}

impl Camera {
    /// World -> view matrix (right-handed, the camera looks down -z).
    pub fn view(&self) -> Mat4 {
        let f = (self.target - self.eye).normalize();
        let s = f.cross(self.up).normalize();
        let u = s.cross(f);
        Mat4::from_cols(
            Vec4::new(s.x, u.x, -f.x, 0.0),
            Vec4::new(s.y, u.y, -f.y, 0.0),
            Vec4::new(s.z, u.z, -f.z, 0.0),
            Vec4::new(-s.dot(self.eye), -u.dot(self.eye), f.dot(self.eye), 1.0),
        )
    }

    /// View -> clip matrix for an image of the given aspect ratio (width / height).
    ///
    /// A view-space point at distance d in front of the camera gets w = d and depth
    /// z/w = far (d - near) / (d (far - near)): 0 at the near plane, 1 at the far plane.
    ///
    /// Orthographic: x and y scale by 1 / (h aspect) and -1 / h, w = 1, and depth is linear,
    /// (d - near) / (far - near).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        let (n, fa) = (self.near, self.far);
        if let Some(h) = self.ortho_half_height {
            return Mat4::from_cols(
                Vec4::new(1.0 / (h * aspect), 0.0, 0.0, 0.0),
                Vec4::new(0.0, -1.0 / h, 0.0, 0.0),
                Vec4::new(0.0, 0.0, -1.0 / (fa - n), 0.0),
                Vec4::new(0.0, 0.0, -n / (fa - n), 1.0),
            );
        }
        let f = 1.0 / (self.fov_y * 0.5).tan();
        Mat4::from_cols(
            Vec4::new(f / aspect, 0.0, 0.0, 0.0),
            Vec4::new(0.0, -f, 0.0, 0.0),
            Vec4::new(0.0, 0.0, fa / (n - fa), -1.0),
            Vec4::new(0.0, 0.0, n * fa / (n - fa), 0.0),
        )
    }

    /// Where shading's view vector V points, as a homogeneous point: the eye (w = 1) for a
    /// perspective camera, for an orthographic one the unit direction towards the camera
    /// (w = 0), the same at every point.  V at world point P is `normalize(xyz - P w)`.
    pub fn viewer(&self) -> Vec4 {
        match self.ortho_half_height {
            None => self.eye.extend(1.0),
            Some(_) => (self.eye - self.target).normalize_or_zero().extend(0.0),
        }
    }

    /// A camera that frames a bounding sphere, looking along `direction` (from eye to centre).
    pub fn framing(center: Vec3, radius: f32, direction: Vec3, aspect: f32) -> Self {
        let fov_y = 40f32.to_radians();
        // The sphere must fit the narrower of the two fields of view.
        let half = (fov_y * 0.5).tan().min((fov_y * 0.5).tan() * aspect).atan();
        let distance = radius / half.sin() * 1.05;
        let dir = direction.normalize();
        let up = if dir.cross(Vec3::Y).length() < 1e-3 {
            Vec3::Z
        } else {
            Vec3::Y
        };
        Camera {
            eye: center - dir * distance,
            target: center,
            up,
            fov_y,
            near: (distance - radius * 1.5).max(distance * 1e-3),
            far: distance + radius * 1.5,
            ortho_half_height: None,
        }
    }

    /// Checks that the camera defines a proper projection.
    pub fn validate(&self) -> Result<()> {
        let finite = self.eye.is_finite()
            && self.target.is_finite()
            && self.up.is_finite()
            && self.fov_y.is_finite()
            && self.near.is_finite()
            && self.far.is_finite();
        let dir = self.target - self.eye;
        let lens = match self.ortho_half_height {
            None => self.fov_y > 0.0 && self.fov_y < std::f32::consts::PI,
            Some(h) => h.is_finite() && h > 0.0,
        };
        let ok = finite
            && lens
            && self.near > 0.0
            && self.far > self.near
            && dir.length() > 0.0
            && dir.cross(self.up).length() > 0.0;
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidScene(format!(
                "camera is degenerate (needs 0 < near < far, 0 < fov < 180 degrees or an orthographic half-height > 0, eye != target, up not parallel to the view): {self:?}"
            )))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_is_zero_at_near_and_one_at_far() {
        let c = Camera::default();
        let m = c.projection(1.5) * c.view();
        let near = m * Vec4::new(0.0, 0.0, 5.0 - c.near, 1.0);
        let far = m * Vec4::new(0.0, 0.0, 5.0 - c.far, 1.0);
        assert!((near.z / near.w).abs() < 1e-5);
        assert!((far.z / far.w - 1.0).abs() < 1e-5);
        // y up in the world is y down in clip space (Vulkan).
        let up = m * Vec4::new(0.0, 1.0, 0.0, 1.0);
        assert!(up.y < 0.0);
    }

    #[test]
    fn orthographic_depth_is_linear_and_rays_are_parallel() {
        let c = Camera {
            ortho_half_height: Some(2.0),
            ..Camera::default()
        };
        let m = c.projection(1.5) * c.view();
        let at = |p: Vec3| {
            let h = m * p.extend(1.0);
            h.truncate() / h.w
        };
        // The top edge of the volume is y = 2 at any distance, the right edge x = 3.
        assert!((at(Vec3::new(0.0, 2.0, 1.0)).y + 1.0).abs() < 1e-6);
        assert!((at(Vec3::new(3.0, 0.0, -40.0)).x - 1.0).abs() < 1e-6);
        assert!(at(Vec3::new(0.0, 0.0, 5.0 - c.near)).z.abs() < 1e-6);
        let mid = at(Vec3::new(0.0, 0.0, 5.0 - (c.near + c.far) * 0.5)).z;
        assert!((mid - 0.5).abs() < 1e-5);
        assert_eq!(c.viewer(), Vec4::new(0.0, 0.0, 1.0, 0.0));
        assert_eq!(Camera::default().viewer(), Vec4::new(0.0, 0.0, 5.0, 1.0));
        assert!(Camera {
            ortho_half_height: Some(0.0),
            ..c
        }
        .validate()
        .is_err());
    }
}
