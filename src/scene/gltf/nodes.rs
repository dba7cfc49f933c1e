//! What nodes place besides meshes: cameras and KHR_lights_punctual lights.

use super::super::{Camera, Light};
use glam::{Mat4, Vec3};

/// A camera as a node places it.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfCamera {
    /// The camera's name in the file, or `camera N`.
    pub name: String,
    /// World position of the eye.
    pub eye: Vec3,
    /// Unit viewing direction (the node's -Z).
    pub forward: Vec3,
    /// Up direction (the node's +Y).
    pub up: Vec3,
    /// The projection.
    pub projection: GltfProjection,
}

/// A glTF camera's projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GltfProjection {
    /// Perspective: vertical field of view in radians, near and (optional) far distance.
    Perspective {
        /// Vertical field of view in radians.
        yfov: f32,
        /// Near plane distance.
        znear: f32,
        /// Far plane distance; `None` for an infinite projection.
        zfar: Option<f32>,
    },
    /// Orthographic: half the width and height of the view volume, near and far.
    Orthographic {
        /// Half the view volume's width.
        xmag: f32,
        /// Half the view volume's height.
        ymag: f32,
        /// Near plane distance.
        znear: f32,
        /// Far plane distance.
        zfar: f32,
    },
}

impl GltfCamera {
    /// The project's camera for this one.  `bounds` (the scene's world box) sets the far
    /// plane of an infinite projection: just beyond the box corner farthest along the view.
    /// An orthographic camera keeps `ymag` as its half-height; its `xmag` gives way to the
    /// image's aspect ratio, as a perspective camera's `aspectRatio` does.
    pub fn camera(&self, bounds: Option<(Vec3, Vec3)>) -> Camera {
        let (fov_y, near, far, ortho_half_height) = match self.projection {
            GltfProjection::Perspective { yfov, znear, zfar } => {
                let far = zfar.unwrap_or_else(|| {
                    // The box corner farthest along the view: the centre's distance plus the
                    // half-extent's projection onto |forward|.
                    let reach = bounds.map_or(0.0, |(lo, hi)| {
                        ((lo + hi) * 0.5 - self.eye).dot(self.forward)
                            + ((hi - lo) * 0.5).dot(self.forward.abs())
                    });
                    (reach * 1.01).max(znear * 2.0)
                });
                (yfov, znear, far, None)
            }
            GltfProjection::Orthographic {
                ymag, znear, zfar, ..
            } => (Camera::default().fov_y, znear, zfar, Some(ymag)),
        };
        Camera {
            eye: self.eye,
            target: self.eye + self.forward,
            up: self.up,
            fov_y,
            near,
            far,
            ortho_half_height,
        }
    }
}

/// A camera placed by a node's world transform `world` (it looks down the node's -Z).
pub(super) fn convert_camera(camera: &::gltf::Camera, world: Mat4) -> GltfCamera {
    let name = camera
        .name()
        .map_or_else(|| format!("camera {}", camera.index()), str::to_string);
    let projection = match camera.projection() {
        ::gltf::camera::Projection::Perspective(p) => GltfProjection::Perspective {
            yfov: p.yfov(),
            znear: p.znear(),
            zfar: p.zfar(),
        },
        ::gltf::camera::Projection::Orthographic(o) => GltfProjection::Orthographic {
            xmag: o.xmag(),
            ymag: o.ymag(),
            znear: o.znear(),
            zfar: o.zfar(),
        },
    };
    GltfCamera {
        name,
        eye: world.transform_point3(Vec3::ZERO),
        forward: world.transform_vector3(-Vec3::Z).normalize_or_zero(),
        up: world.transform_vector3(Vec3::Y).normalize_or_zero(),
        projection,
    }
}

/// A KHR_lights_punctual light placed by its node (it shines down the node's -Z), on the
/// lecture's model:
/// - intensity I_p = colour x intensity / pi: glTF's intensities are photometric (candela
///   for point and spot lights, lux for directional ones) and its diffuse BRDF is
///   k_d / pi, while the lecture's diffuse term is k_d I_p (N.L), so the 1/pi moves into
///   the light;
/// - point and spot lights fall off with the inverse square of distance (attenuation
///   (0, 0, 1)), times the specification's recommended window clamp(1 - (d/range)^4, 0, 1)^2
///   when they have a `range` ([`Light::with_range`]);
/// - a spot's cone is `outerConeAngle`, and its smooth falloff between the inner and outer
///   angles becomes the lecture's (s . v_s)^e with e chosen so that the intensity is half at
///   the angle midway between them.
pub(super) fn convert_light(light: &::gltf::khr_lights_punctual::Light, world: Mat4) -> Light {
    use ::gltf::khr_lights_punctual::Kind;
    let intensity = Vec3::from(light.color()) * light.intensity() / std::f32::consts::PI;
    let position = world.transform_point3(Vec3::ZERO);
    let direction = world.transform_vector3(-Vec3::Z).normalize_or(-Vec3::Z);
    let inverse_square = Vec3::new(0.0, 0.0, 1.0);
    let placed = match light.kind() {
        Kind::Directional => Light::directional(direction, intensity),
        Kind::Point => Light::point(position, intensity, inverse_square),
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let cutoff = outer_cone_angle.clamp(1e-3, std::f32::consts::FRAC_PI_2);
            let mid = ((inner_cone_angle.clamp(0.0, cutoff) + cutoff) * 0.5).cos();
            let exponent = if mid < 1.0 {
                (0.5f32.ln() / mid.ln()).max(0.0)
            } else {
                0.0
            };
            Light::spot(
                position,
                direction,
                cutoff,
                exponent,
                intensity,
                inverse_square,
            )
        }
    };
    // A range that is not a finite positive number is taken as none.
    match light.range() {
        Some(r) if r.is_finite() && r > 0.0 => placed.with_range(r),
        _ => placed,
    }
}
