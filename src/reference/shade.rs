//! Shade stage of the reference: the Phong illumination equation in f64 (see the module docs
//! of [`crate::reference`] for the equation and its conventions).

use crate::scene::{Light, Material, Scene};
use glam::DVec3;

/// Length under which an interpolated normal is treated as zero.
const MIN_NORMAL: f64 = 1e-12;

/// A material's coefficients in f64.
#[derive(Clone, Copy, Debug)]
pub(super) struct Surface {
    /// k_a per channel.
    pub ka: DVec3,
    /// k_d per channel.
    pub kd: DVec3,
    /// k_s per channel.
    pub ks: DVec3,
    /// Shininess n.
    pub n: f64,
}

impl From<&Material> for Surface {
    fn from(m: &Material) -> Self {
        Surface {
            ka: m.ambient.as_dvec3(),
            kd: m.diffuse.as_dvec3(),
            ks: m.specular.as_dvec3(),
            n: m.shininess as f64,
        }
    }
}

/// A point light in f64.
#[derive(Clone, Copy, Debug)]
struct PointLight {
    position: DVec3,
    intensity: DVec3,
    /// (a, b, c) of f_att = 1 / (a + b d + c d^2).
    attenuation: DVec3,
}

/// The scene-wide inputs of shading, copied out of the scene so that a prepared
/// [`super::Reference`] does not borrow it.
#[derive(Clone, Debug)]
pub(super) struct Lighting {
    eye: DVec3,
    ambient: DVec3,
    lights: Vec<PointLight>,
}

impl Lighting {
    /// The lights, ambient intensity and eye of `scene`.
    pub(super) fn new(scene: &Scene) -> Self {
        let lights = scene
            .lights
            .iter()
            .map(|l| match l {
                Light::Point {
                    position,
                    intensity,
                    attenuation,
                } => PointLight {
                    position: position.as_dvec3(),
                    intensity: intensity.as_dvec3(),
                    attenuation: attenuation.as_dvec3(),
                },
            })
            .collect();
        Lighting {
            eye: scene.camera.eye.as_dvec3(),
            ambient: scene.ambient.as_dvec3(),
            lights,
        }
    }
}

/// Replaces a NaN by 0: a NaN only arises from `0 * inf` (an infinite attenuation on a zero
/// term, or opposite infinities), where the limit of the physical quantity is 0 or undefined;
/// either way the image must not carry it.
fn finite_or_zero(c: f64) -> f64 {
    if c.is_nan() {
        0.0
    } else {
        c
    }
}

/// The shaded colour, each channel clamped to [0, 1], of the triangle with world vertices
/// `p` and world normals `n` at barycentric coordinates `bary`.  `back`: the pixel shows a
/// back face of a two-sided material, which is lit with the negated normal.
pub(super) fn shade(
    lighting: &Lighting,
    surface: &Surface,
    p: &[DVec3; 3],
    n: &[DVec3; 3],
    bary: [f64; 3],
    back: bool,
) -> [f64; 3] {
    let pos = p[0] * bary[0] + p[1] * bary[1] + p[2] * bary[2];
    let interpolated = n[0] * bary[0] + n[1] * bary[1] + n[2] * bary[2];
    let mut normal = if interpolated.length() >= MIN_NORMAL {
        interpolated.normalize()
    } else {
        // Opposite vertex normals can cancel; the face normal is the best substitute.  A
        // degenerate triangle has none either: zero then, which leaves only ambient light.
        (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero()
    };
    if back {
        normal = -normal;
    }
    // The visible point is never at the eye (it lies beyond the near plane), but a zero V
    // would only zero the specular term rather than produce a NaN.
    let view = (lighting.eye - pos).normalize_or_zero();

    let mut color = lighting.ambient * surface.ka;
    for light in &lighting.lights {
        let lvec = light.position - pos;
        let d = lvec.length();
        if d == 0.0 || !d.is_finite() {
            // A light exactly on the surface has no direction: it contributes nothing.
            continue;
        }
        let l = lvec / d;
        let ndl = normal.dot(l);
        if ndl <= 0.0 {
            // The light is behind the surface (or grazing it).
            continue;
        }
        let [a, b, c] = light.attenuation.to_array();
        // Scene::validate makes a, b, c >= 0 and not all zero, so the denominator is > 0
        // for d > 0 (it may only underflow, giving an infinite f_att: see finite_or_zero).
        let f_att = 1.0 / (a + b * d + c * d * d);
        let r = normal * (2.0 * ndl) - l;
        let rv = r.dot(view).max(0.0);
        // n = 0 means a constant specular term; spelled out so that 0^0 is never evaluated.
        let spec = if surface.n == 0.0 {
            1.0
        } else {
            rv.powf(surface.n)
        };
        for k in 0..3 {
            let term = f_att * light.intensity[k] * (surface.kd[k] * ndl + surface.ks[k] * spec);
            color[k] += finite_or_zero(term);
        }
    }
    color.to_array().map(|c| finite_or_zero(c).clamp(0.0, 1.0))
}
