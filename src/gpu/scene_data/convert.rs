//! Conversion of the scene's lights into their ABI form ([`LightGpu`]).

use crate::abi::*;
use crate::scene::Light;

pub(crate) fn v4(v: glam::Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

pub(crate) fn light_gpu(light: &Light) -> LightGpu {
    match *light {
        Light::Point {
            position,
            intensity,
            attenuation,
            range,
        } => LightGpu {
            position: v4(position, 1.0),
            intensity: v4(intensity, 0.0),
            attenuation: v4(attenuation, range.unwrap_or(0.0)),
            kind: LIGHT_POINT,
            shadow: NO_SHADOW,
            ..Default::default()
        },
        Light::Spot {
            position,
            direction,
            cutoff,
            exponent,
            intensity,
            attenuation,
            range,
        } => LightGpu {
            position: v4(position, 1.0),
            direction: v4(direction.normalize(), cutoff.cos()),
            intensity: v4(intensity, exponent),
            attenuation: v4(attenuation, range.unwrap_or(0.0)),
            kind: LIGHT_SPOT,
            shadow: NO_SHADOW,
            ..Default::default()
        },
        Light::Directional {
            direction,
            intensity,
        } => LightGpu {
            direction: v4(direction.normalize(), 0.0),
            intensity: v4(intensity, 0.0),
            kind: LIGHT_DIRECTIONAL,
            shadow: NO_SHADOW,
            ..Default::default()
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn lights_convert_to_the_abi() {
        let spot = light_gpu(&Light::Spot {
            position: Vec3::new(1.0, 2.0, 3.0),
            direction: Vec3::new(0.0, -2.0, 0.0),
            cutoff: 60f32.to_radians(),
            exponent: 4.0,
            intensity: Vec3::splat(0.5),
            attenuation: Vec3::new(1.0, 0.1, 0.01),
            range: None,
        });
        assert_eq!(spot.kind, LIGHT_SPOT);
        assert_eq!(spot.position, [1.0, 2.0, 3.0, 1.0]);
        // The direction is normalised and carries cos(cutoff); the exponent rides in w.
        assert_eq!(spot.direction[..3], [0.0, -1.0, 0.0]);
        assert!((spot.direction[3] - 0.5).abs() < 1e-6);
        assert_eq!(spot.intensity, [0.5, 0.5, 0.5, 4.0]);
        let sun = light_gpu(&Light::directional(Vec3::new(3.0, 0.0, 4.0), Vec3::ONE));
        assert_eq!(sun.kind, LIGHT_DIRECTIONAL);
        assert_eq!(sun.direction, [0.6, 0.0, 0.8, 0.0]);
    }
}
