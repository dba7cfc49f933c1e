//! The renderers' limits: what a scene and a resolution must satisfy, beyond being a valid
//! scene, for the compute path, its graphics-pipeline baseline and the CPU reference to
//! render them.
//!
//! A valid scene ([`Scene::validate`]'s model checks: indices in range, finite values,
//! materials that exist) describes something renderable in principle; the limits here are
//! the sizes of the renderers' buffers and encodings:
//!
//! * samples per pixel: one of [`crate::raster::SAMPLE_COUNTS`] (the standard sample patterns);
//! * lights: at most [`crate::abi::MAX_LIGHTS`] (the lights' storage buffer);
//! * triangles: fewer than half of [`crate::NO_TRIANGLE`] (the id buffer, whose top ids are
//!   reserved);
//! * shadows: at most [`MAX_CASTING_LIGHTS`] casting lights (six cube faces each in the
//!   uniform buffer of views), maps of at most [`MAX_MAP_SIZE`] texels a side (and no larger
//!   than the device's largest viewport) and kernels of at most [`MAX_PCF`] texels;
//! * resolution: at least 1 and at most the device's largest viewport, and
//!   [`crate::MAX_VIEWPORT`] in any case (sub-pixel coordinates fit in 24 bits).
//!
//! Every renderer calls [`check`] with its device's largest viewport (the reference with
//! [`crate::MAX_VIEWPORT`]) before it renders; [`check_scene`] alone answers for a scene
//! whatever the resolution, as the scene files do when they load.
//!
//! ```
//! use fiatlux::{limits, scene::Scene};
//! let mut scene = Scene::default_scene();
//! assert!(limits::check(&scene, 1920, 1080, fiatlux::MAX_VIEWPORT).is_ok());
//! scene.antialias.samples = 3;
//! assert!(limits::check_scene(&scene).is_err());
//! assert!(limits::check_resolution(0, 1080, fiatlux::MAX_VIEWPORT).is_err());
//! ```

use crate::abi::{MAX_LIGHTS, MAX_VIEWPORT, NO_TRIANGLE};
use crate::raster::{sample_positions, SAMPLE_COUNTS};
use crate::scene::Scene;
use crate::{Error, Result};

pub use crate::scene::shadow::{MAX_CASTING_LIGHTS, MAX_MAP_SIZE, MAX_PCF};

/// Checks `scene` and a `width` x `height` frame against the limits of a renderer whose
/// device renders at most `device_max` pixels a side: [`check_scene`], [`check_resolution`]
/// and the shadow maps' side against `device_max`.
pub fn check(scene: &Scene, width: u32, height: u32, device_max: u32) -> Result<()> {
    check_scene(scene)?;
    check_resolution(width, height, device_max)?;
    check_shadow_maps(scene, device_max)
}

/// Checks that `scene` is valid ([`Scene::validate`]'s model checks) and within the limits
/// that do not depend on the resolution or the device.
pub fn check_scene(scene: &Scene) -> Result<()> {
    check_scene_limits(scene)?;
    scene.check_model()
}

/// The limits of [`check_scene`] alone, for a scene known to be valid: the sample count, the
/// number of lights and of triangles, and the shadow settings' sizes.
pub fn check_scene_limits(scene: &Scene) -> Result<()> {
    let bad = |m: String| Err(Error::InvalidScene(m));
    check_samples(scene.antialias.samples)?;
    if scene.lights.len() > MAX_LIGHTS as usize {
        return bad(format!(
            "{} lights, at most {MAX_LIGHTS} are supported",
            scene.lights.len()
        ));
    }
    if scene.triangle_count() >= NO_TRIANGLE as usize / 2 {
        return bad(format!("{} triangles is too many", scene.triangle_count()));
    }
    let shadows = &scene.shadows;
    let casting = (0..scene.lights.len())
        .filter(|&l| shadows.casts(l))
        .count();
    if casting > MAX_CASTING_LIGHTS {
        return bad(format!(
            "shadows: {casting} lights cast shadows, at most {MAX_CASTING_LIGHTS} may"
        ));
    }
    if shadows.map_size > MAX_MAP_SIZE {
        return bad(format!(
            "shadows: shadow map_size {} must be in 1..={MAX_MAP_SIZE}",
            shadows.map_size
        ));
    }
    if shadows.pcf > MAX_PCF {
        return bad(format!(
            "shadows: shadow pcf {} must be odd, from 1 (off) to {MAX_PCF}",
            shadows.pcf
        ));
    }
    Ok(())
}

/// Refuses a sample count that is not offered, naming those that are.
pub fn check_samples(samples: u32) -> Result<()> {
    if sample_positions(samples).is_some() {
        return Ok(());
    }
    let offered: Vec<String> = SAMPLE_COUNTS.iter().map(|n| n.to_string()).collect();
    Err(Error::InvalidScene(format!(
        "{samples} samples per pixel is not offered: use one of {}",
        offered.join(", ")
    )))
}

/// Refuses sizes that cannot be rendered: zero, or larger than `device_max` (or
/// [`MAX_VIEWPORT`]).
pub fn check_resolution(width: u32, height: u32, device_max: u32) -> Result<()> {
    let max = device_max.min(MAX_VIEWPORT);
    let reason = if width == 0 || height == 0 {
        Some("width and height must be at least 1".to_string())
    } else if width > max || height > max {
        Some(format!("the largest supported side is {max} pixels"))
    } else {
        None
    };
    match reason {
        Some(reason) => Err(Error::Resolution {
            width,
            height,
            reason,
        }),
        None => Ok(()),
    }
}

/// Refuses shadow maps larger than the device renders, where some light casts shadows: a map
/// is rendered as a square frame of its side.
pub fn check_shadow_maps(scene: &Scene, device_max: u32) -> Result<()> {
    let casting = (0..scene.lights.len()).any(|l| scene.shadows.casts(l));
    if casting {
        let side = scene.shadows.map_size;
        check_resolution(side, side, device_max)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Light;
    use glam::Vec3;

    #[test]
    fn each_limit_is_refused_with_its_reason() {
        let ok = Scene::default_scene();
        assert!(check(&ok, 64, 64, MAX_VIEWPORT).is_ok());
        let refused = |edit: &dyn Fn(&mut Scene), what: &str| {
            let mut s = ok.clone();
            edit(&mut s);
            let e = check_scene(&s).expect_err(what).to_string();
            assert!(e.contains(what), "{what}: {e}");
            // The model alone has nothing against it.
            s.check_model().unwrap();
        };
        refused(&|s| s.antialias.samples = 32, "32 samples per pixel");
        refused(
            &|s| {
                let l = Light::point(Vec3::ONE, Vec3::ONE, Vec3::X);
                s.lights = vec![l; MAX_LIGHTS as usize + 1];
                s.shadows.set_all(s.lights.len(), false);
            },
            "lights, at most",
        );
        refused(
            &|s| {
                let l = Light::point(Vec3::ONE, Vec3::ONE, Vec3::X);
                s.lights = vec![l; MAX_CASTING_LIGHTS + 1];
                s.shadows.set_all(s.lights.len(), true);
            },
            "lights cast shadows",
        );
        refused(&|s| s.shadows.map_size = MAX_MAP_SIZE + 1, "map_size");
        refused(&|s| s.shadows.pcf = MAX_PCF + 2, "pcf");
    }

    #[test]
    fn the_device_bounds_the_frame_and_the_shadow_maps() {
        let mut s = Scene::default_scene();
        assert!(s.shadows.casts(0));
        s.shadows.map_size = 2048;
        assert!(check(&s, 1024, 1024, 2048).is_ok());
        assert!(check(&s, 2049, 16, 2048).is_err());
        assert!(check(&s, 1024, 1024, 1024).is_err());
        // Without a casting light the map is never rendered.
        s.shadows.set_all(s.lights.len(), false);
        assert!(check(&s, 1024, 1024, 1024).is_ok());
        assert!(check_resolution(1, 1, MAX_VIEWPORT).is_ok());
        assert!(check_resolution(MAX_VIEWPORT + 1, 1, u32::MAX).is_err());
    }
}
