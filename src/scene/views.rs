//! Several views of one scene: an orbit around the camera's target, or a list of cameras.
//!
//! A [`View`] is a camera and, optionally, the lights that go with it; [`View::apply`] puts it
//! into a scene.  Rendering the views one after the other with one
//! [`crate::gpu::GpuRenderer`] uploads the geometry once: only the camera and the lights
//! change between frames.
//!
//! ```
//! use fiatlux::scene::{views, Scene};
//! let scene = Scene::default_scene();
//! let orbit = views::orbit(&scene, 4, false);
//! assert_eq!(orbit.len(), 4);
//! assert_eq!(orbit[0].camera, scene.camera); // view 0 is the scene's own camera
//! let mut side = scene.clone();
//! orbit[1].apply(&mut side); // a quarter turn around the target
//! let d = side.camera.eye - side.camera.target;
//! let d0 = scene.camera.eye - scene.camera.target;
//! assert!((d.length() - d0.length()).abs() < 1e-5 && (d.y - d0.y).abs() < 1e-5);
//! ```

use super::{Camera, Light, Scene};
use glam::{Mat3, Vec3};

/// The direction [`Scene::from_obj`] frames a mesh from (eye to centre): from the front
/// (+z), slightly above.
pub const MESH_VIEW_DIRECTION: Vec3 = Vec3::new(0.0, -0.15, -1.0);

/// One view of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// The camera.
    pub camera: Camera,
    /// The lights of this view; `None` keeps the scene's own.
    pub lights: Option<Vec<Light>>,
}

impl View {
    /// A view through `camera` under the scene's own lights.
    pub fn of(camera: Camera) -> View {
        View {
            camera,
            lights: None,
        }
    }

    /// Puts this view's camera (and lights, if it has its own) into `scene`.
    pub fn apply(&self, scene: &mut Scene) {
        scene.camera = self.camera.clone();
        if let Some(lights) = &self.lights {
            scene.lights = lights.clone();
        }
    }
}

/// `n` views around the vertical (world y) axis through the scene camera's target: view k
/// turns the eye (and the up vector) by k * 360 / n degrees, counter-clockwise seen from
/// above, so every view keeps the camera's distance to the target and its elevation, and
/// view 0 is the scene's own camera exactly.  With `lights_follow` the lights turn with the
/// camera (a turntable: every view lit alike, as for the light rig of [`Scene::from_obj`]);
/// otherwise they stay where the scene puts them.  `n = 0` gives no views.
pub fn orbit(scene: &Scene, n: u32, lights_follow: bool) -> Vec<View> {
    (0..n)
        .map(|k| {
            if k == 0 {
                return View {
                    camera: scene.camera.clone(),
                    lights: lights_follow.then(|| scene.lights.clone()),
                };
            }
            let angle = (k as f64 * std::f64::consts::TAU / n as f64) as f32;
            let turn = Turn {
                rotation: Mat3::from_rotation_y(angle),
                center: scene.camera.target,
            };
            let c = &scene.camera;
            View {
                camera: Camera {
                    eye: turn.point(c.eye),
                    up: turn.rotation * c.up,
                    ..c.clone()
                },
                lights: lights_follow.then(|| scene.lights.iter().map(|l| turn.light(l)).collect()),
            }
        })
        .collect()
}

/// A rotation about an axis through `center`.
struct Turn {
    rotation: Mat3,
    center: Vec3,
}

impl Turn {
    fn point(&self, p: Vec3) -> Vec3 {
        self.center + self.rotation * (p - self.center)
    }

    fn light(&self, l: &Light) -> Light {
        let mut l = l.clone();
        match &mut l {
            Light::Point { position, .. } => *position = self.point(*position),
            Light::Spot {
                position,
                direction,
                ..
            } => {
                *position = self.point(*position);
                *direction = self.rotation * *direction;
            }
            Light::Directional { direction, .. } => *direction = self.rotation * *direction,
        }
        l
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_turns_camera_and_lights_about_the_target() {
        let scene = Scene::default_scene();
        let views = orbit(&scene, 4, true);
        assert_eq!(views[0].camera, scene.camera);
        assert_eq!(views[0].lights.as_ref(), Some(&scene.lights));
        let c = &scene.camera;
        // A half turn puts the eye opposite the target, at the same height.
        let half = &views[2].camera;
        let mirrored = c.target - (c.eye - c.target) * Vec3::new(1.0, -1.0, 1.0);
        assert!((half.eye - mirrored).length() < 1e-4, "{half:?}");
        assert_eq!(half.target, c.target);
        for (v, k) in views.iter().zip(0..) {
            let angle = k as f32 * std::f32::consts::FRAC_PI_2;
            let rot = Mat3::from_rotation_y(angle);
            for (a, b) in v.lights.as_ref().unwrap().iter().zip(&scene.lights) {
                if let (Light::Point { position: p, .. }, Light::Point { position: q, .. }) = (a, b)
                {
                    let expect = c.target + rot * (*q - c.target);
                    assert!((*p - expect).length() < 1e-4);
                }
            }
        }
        assert!(orbit(&scene, 3, false).iter().all(|v| v.lights.is_none()));
        assert!(orbit(&scene, 0, false).is_empty());
    }
}
