//! Shade stage of the reference: the Phong illumination equation in f64 (see the module docs
//! of [`crate::reference`] for the equation and its conventions), evaluated where the
//! material's shading model says: at the centroid (flat), at the vertices (Gouraud) or at the
//! pixel (Phong, toon and the metallic-roughness BRDF of pbr).

use crate::scene::{Light, Material, Scene, Shading, PBR_MIN_ROUGHNESS};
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
    /// Where the equation is evaluated.
    pub shading: Shading,
    /// Blinn-Phong half-vector specular.
    pub blinn: bool,
    /// [`Shading::Pbr`]: metalness, and roughness raised to [`PBR_MIN_ROUGHNESS`]; `kd` is
    /// then the base colour.
    pub metallic: f64,
    /// See `metallic`.
    pub roughness: f64,
    /// [`Shading::Pbr`]: the emission added to the lit colour.
    pub emission: DVec3,
}

impl From<&Material> for Surface {
    fn from(m: &Material) -> Self {
        let pbr = m.shading == Shading::Pbr;
        Surface {
            ka: m.ambient.as_dvec3(),
            kd: if pbr { m.pbr.base_color } else { m.diffuse }.as_dvec3(),
            ks: m.specular.as_dvec3(),
            n: m.shininess as f64,
            shading: m.shading,
            blinn: m.blinn,
            metallic: m.pbr.metallic as f64,
            roughness: m.pbr.roughness.max(PBR_MIN_ROUGHNESS) as f64,
            emission: m.pbr.emission.as_dvec3(),
        }
    }
}

/// A light in f64.
#[derive(Clone, Copy, Debug)]
enum RefLight {
    Point {
        position: DVec3,
        intensity: DVec3,
        /// (a, b, c) of f_att = 1 / (a + b d + c d^2).
        attenuation: DVec3,
        /// The reach r (window clamp(1 - (d/r)^4, 0, 1)^2); infinite for none.
        range: f64,
    },
    Spot {
        position: DVec3,
        /// Unit cone axis v_s.
        axis: DVec3,
        cos_cutoff: f64,
        exponent: f64,
        intensity: DVec3,
        attenuation: DVec3,
        range: f64,
    },
    Directional {
        /// Unit direction of travel.
        direction: DVec3,
        intensity: DVec3,
    },
}

/// The scene-wide inputs of shading, copied out of the scene so that a prepared
/// [`super::Reference`] does not borrow it.
#[derive(Clone, Debug)]
pub(super) struct Lighting {
    /// [`crate::scene::Camera::viewer`]: the eye (w = 1) or the direction towards an
    /// orthographic camera (w = 0).
    viewer: glam::DVec4,
    ambient: DVec3,
    lights: Vec<RefLight>,
    /// The casting lights' shadow maps, if any light casts.
    shadows: Option<std::sync::Arc<super::shadows::Shadows>>,
}

impl Lighting {
    /// The lights, ambient intensity and eye of `scene`.
    pub(super) fn new(scene: &Scene) -> Self {
        let lights = scene
            .lights
            .iter()
            .map(|l| match *l {
                Light::Point {
                    position,
                    intensity,
                    attenuation,
                    range,
                } => RefLight::Point {
                    position: position.as_dvec3(),
                    intensity: intensity.as_dvec3(),
                    attenuation: attenuation.as_dvec3(),
                    range: range.map_or(f64::INFINITY, f64::from),
                },
                Light::Spot {
                    position,
                    direction,
                    cutoff,
                    exponent,
                    intensity,
                    attenuation,
                    range,
                } => RefLight::Spot {
                    position: position.as_dvec3(),
                    axis: direction.as_dvec3().normalize(),
                    cos_cutoff: (cutoff as f64).cos(),
                    exponent: exponent as f64,
                    intensity: intensity.as_dvec3(),
                    attenuation: attenuation.as_dvec3(),
                    range: range.map_or(f64::INFINITY, f64::from),
                },
                Light::Directional {
                    direction,
                    intensity,
                } => RefLight::Directional {
                    direction: direction.as_dvec3().normalize(),
                    intensity: intensity.as_dvec3(),
                },
            })
            .collect();
        Lighting {
            viewer: scene.camera.viewer().as_dvec4(),
            ambient: scene.ambient.as_dvec3(),
            lights,
            shadows: None,
        }
    }

    /// Light `index` seen from `pos`: `None` if the light is exactly there or `pos` lies
    /// outside its cone.
    pub(super) fn towards(&self, index: usize, pos: DVec3) -> Option<Towards> {
        match self.lights[index] {
            RefLight::Directional { direction, .. } => Some(Towards {
                l: -direction,
                source: super::shadows::Source::Directional,
                distance: f64::INFINITY,
            }),
            RefLight::Point { position, .. } | RefLight::Spot { position, .. } => {
                let v = position - pos;
                let d = v.length();
                if d == 0.0 || !d.is_finite() {
                    return None;
                }
                let l = v / d;
                if let RefLight::Spot {
                    axis, cos_cutoff, ..
                } = self.lights[index]
                {
                    if (-l).dot(axis) < cos_cutoff {
                        return None;
                    }
                }
                Some(Towards {
                    l,
                    source: self.source(index),
                    distance: d,
                })
            }
        }
    }

    /// The shadow factor of light `index` at `pos` with unit normal `normal`, `towards` the
    /// light as [`Lighting::towards`] gives it: 1 when it casts no shadows.
    pub(super) fn shadow_factor(
        &self,
        index: usize,
        pos: DVec3,
        normal: DVec3,
        towards: &Towards,
    ) -> f64 {
        self.shadows.as_ref().map_or(1.0, |s| {
            s.lookup(index, towards.source, pos, normal, towards.l)
                .factor
        })
    }

    /// Where light `index` is, for the shadow lookup.
    pub(super) fn source(&self, index: usize) -> super::shadows::Source {
        use super::shadows::Source;
        match self.lights[index] {
            RefLight::Point { position, .. } => Source::Point(position),
            RefLight::Spot { position, axis, .. } => Source::Spot(position, axis),
            RefLight::Directional { .. } => Source::Directional,
        }
    }

    /// Number of lights.
    pub(super) fn len(&self) -> usize {
        self.lights.len()
    }

    /// Whether some light casts shadows.
    pub(super) fn has_shadows(&self) -> bool {
        self.shadows.is_some()
    }

    /// The same lighting with the scene's shadow maps.
    pub(super) fn with_shadows(
        self,
        shadows: Option<std::sync::Arc<super::shadows::Shadows>>,
    ) -> Self {
        Lighting { shadows, ..self }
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

/// `x^n` with `0^0 = 1` spelled out (n = 0 means a constant term).
fn power(x: f64, n: f64) -> f64 {
    if n == 0.0 {
        1.0
    } else {
        x.powf(n)
    }
}

/// The illumination equation at world point `pos` with unit normal `normal`, each channel
/// clamped to [0, 1]:
/// I = I_a k_a + sum f_att I_p [k_d (N.L) + k_s (R.V)^n] (Blinn: (N.H)^n).
pub(super) fn illuminate(
    lighting: &Lighting,
    surface: &Surface,
    pos: DVec3,
    normal: DVec3,
) -> [f64; 3] {
    // The visible point is never at the eye (it lies beyond the near plane), but a zero V
    // would only zero the specular term rather than produce a NaN.
    let view = (lighting.viewer.truncate() - pos * lighting.viewer.w).normalize_or_zero();
    let pbr = surface.shading == Shading::Pbr;
    let mut color = lighting.ambient * surface.ka;
    if pbr {
        color += surface.emission;
    }
    for (index, light) in lighting.lights.iter().enumerate() {
        // Direction to the light, and the factor f_att (times the spot falloff).
        let (l, factor, intensity) = match *light {
            RefLight::Directional {
                direction,
                intensity,
            } => (-direction, 1.0, intensity),
            RefLight::Point {
                position,
                intensity,
                attenuation,
                range,
            }
            | RefLight::Spot {
                position,
                intensity,
                attenuation,
                range,
                ..
            } => {
                let lvec = position - pos;
                let d = lvec.length();
                if d == 0.0 || !d.is_finite() {
                    // A light exactly on the surface has no direction: it contributes nothing.
                    continue;
                }
                let l = lvec / d;
                let [a, b, c] = attenuation.to_array();
                // Scene::validate makes a, b, c >= 0 and not all zero, so the denominator is
                // > 0 for d > 0 (it may only underflow, giving an infinite f_att: see
                // finite_or_zero).
                let mut f = 1.0 / (a + b * d + c * d * d);
                if range.is_finite() {
                    let window = (1.0 - (d / range).powi(4)).clamp(0.0, 1.0);
                    f *= window * window;
                }
                if let RefLight::Spot {
                    axis,
                    cos_cutoff,
                    exponent,
                    ..
                } = *light
                {
                    let cos = (-l).dot(axis);
                    if cos < cos_cutoff {
                        continue; // outside the cone
                    }
                    f *= power(cos, exponent);
                }
                (l, f, intensity)
            }
        };
        let ndl = normal.dot(l);
        if ndl <= 0.0 {
            // The light is behind the surface (or grazing it).
            continue;
        }
        // The shadow factor multiplies this light's diffuse and specular terms.
        let shadow = match &lighting.shadows {
            Some(s) => {
                s.lookup(index, lighting.source(index), pos, normal, l)
                    .factor
            }
            None => 1.0,
        };
        if shadow <= 0.0 {
            continue;
        }
        let factor = factor * shadow;
        if pbr {
            let term = metallic_roughness(surface, normal, l, view, ndl);
            for k in 0..3 {
                color[k] += finite_or_zero(factor * intensity[k] * term[k]);
            }
            continue;
        }
        let specular_base = if surface.blinn {
            normal.dot((l + view).normalize_or_zero()).max(0.0)
        } else {
            (normal * (2.0 * ndl) - l).dot(view).max(0.0)
        };
        let mut spec = power(specular_base, surface.n);
        let mut ndl = ndl;
        if let Shading::Toon { bands } = surface.shading {
            // Cel bands: diffuse rounded up to the next level, specular down.
            let b = bands as f64;
            ndl = (ndl * b).ceil() / b;
            spec = (spec * b).floor() / b;
        }
        for k in 0..3 {
            let term = factor * intensity[k] * (surface.kd[k] * ndl + surface.ks[k] * spec);
            color[k] += finite_or_zero(term);
        }
    }
    color.to_array().map(|c| finite_or_zero(c).clamp(0.0, 1.0))
}

/// pi f_r (N.L) of [`Shading::Pbr`] for unit normal `n`, unit direction `l` to the light and
/// `v` to the viewer, with `ndl` = N.L > 0: glTF 2.0's Appendix B in its own form,
/// f_r = (1 - metallic) [(1 - F_d) base / pi + F_d S] + metallic F_m S with S = D V_GGX,
/// F_d = 0.04 + 0.96 (1 - |V.H|)^5, F_m = base + (1 - base) (1 - |V.H|)^5,
/// D = alpha^2 X(N.H) / (pi ((N.H)^2 (alpha^2 - 1) + 1)^2) with alpha = roughness^2, and
/// Smith's height-correlated V_GGX = X(H.L) X(H.V) / (2 (|N.L| sqrt((N.V)^2 (1 - alpha^2) +
/// alpha^2) + |N.V| sqrt((N.L)^2 (1 - alpha^2) + alpha^2))), X(x) = 1 for x > 0, else 0.
pub(super) fn metallic_roughness(
    surface: &Surface,
    n: DVec3,
    l: DVec3,
    v: DVec3,
    ndl: f64,
) -> DVec3 {
    let base = surface.kd;
    let metallic = surface.metallic;
    let h = (l + v).normalize_or_zero();
    let vdh = v.dot(h);
    let s5 = (1.0 - vdh.abs()).powi(5);
    let fd = 0.04 + 0.96 * s5;
    let fm = base + (DVec3::ONE - base) * s5;
    let ndh = n.dot(h);
    // pi D V_GGX: the pi of the distribution cancels the light's.
    let mut sv = 0.0;
    if ndh > 0.0 && vdh > 0.0 && l.dot(h) > 0.0 {
        let a2 = surface.roughness.powi(4);
        let ndv = n.dot(v).abs();
        let d = ndh * ndh * (a2 - 1.0) + 1.0;
        sv = a2 / (d * d) * 0.5
            / (ndl * (ndv * ndv * (1.0 - a2) + a2).sqrt()
                + ndv * (ndl * ndl * (1.0 - a2) + a2).sqrt());
    }
    let dielectric = base * (1.0 - fd) + DVec3::splat(fd * sv);
    (dielectric * (1.0 - metallic) + fm * (sv * metallic)) * ndl
}

/// Whether a shadow lookup of some casting light at world point `pos` with unit normal
/// `normal` is a near tie (see [`super::shadows::Lookup`]): a depth comparison within
/// [`super::shadows::SHADOW_TIE_DEPTH`] of the map's value or a texel coordinate within
/// [`super::shadows::SHADOW_TIE_TEXEL`] of a texel boundary.
pub(super) fn shadow_tie(lighting: &Lighting, pos: DVec3, normal: DVec3) -> bool {
    let Some(shadows) = &lighting.shadows else {
        return false;
    };
    (0..lighting.lights.len()).any(|index| {
        lighting.towards(index, pos).is_some_and(|t| {
            normal.dot(t.l) > 0.0 && shadows.lookup(index, t.source, pos, normal, t.l).tie
        })
    })
}

/// Where light `index` is seen from a point (see [`Lighting::towards`]).
pub(super) struct Towards {
    /// Unit direction from the point to the light.
    pub l: DVec3,
    /// Where the light is.
    pub source: super::shadows::Source,
    /// Distance to the light (infinity for a directional light).
    pub distance: f64,
}

/// The points and normals where [`shade`] evaluates the equation for a pixel at barycentrics
/// `bary` (one, or a Gouraud triangle's three vertices).
pub(super) fn shading_points(
    surface: &Surface,
    p: &[DVec3; 3],
    n: &[DVec3; 3],
    bary: [f64; 3],
    back: bool,
) -> Vec<(DVec3, DVec3)> {
    let side = if back { -1.0 } else { 1.0 };
    match surface.shading {
        Shading::Flat => vec![((p[0] + p[1] + p[2]) / 3.0, face_normal(p) * side)],
        Shading::Gouraud => (0..3)
            .map(|i| (p[i], n[i].normalize_or_zero() * side))
            .collect(),
        Shading::Phong | Shading::Toon { .. } | Shading::Pbr => vec![(
            p[0] * bary[0] + p[1] * bary[1] + p[2] * bary[2],
            interpolated_normal(p, n, bary) * side,
        )],
    }
}

/// The unit normal at barycentrics `bary`: the interpolated vertex normal, or the face normal
/// when opposite vertex normals cancel (zero for a degenerate triangle, leaving only ambient).
pub(super) fn interpolated_normal(p: &[DVec3; 3], n: &[DVec3; 3], bary: [f64; 3]) -> DVec3 {
    let interpolated = n[0] * bary[0] + n[1] * bary[1] + n[2] * bary[2];
    if interpolated.length() >= MIN_NORMAL {
        interpolated.normalize()
    } else {
        face_normal(p)
    }
}

/// The unit face normal of the triangle with world vertices `p` (counter-clockwise front),
/// zero for a degenerate triangle.
pub(super) fn face_normal(p: &[DVec3; 3]) -> DVec3 {
    (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero()
}

/// The shaded colour, each channel clamped to [0, 1], of the triangle with world vertices
/// `p` and world normals `n` at barycentric coordinates `bary`, by the surface's shading model.
/// `back`: the pixel shows a back face of a two-sided material, lit with the negated normal.
pub(super) fn shade(
    lighting: &Lighting,
    surface: &Surface,
    p: &[DVec3; 3],
    n: &[DVec3; 3],
    bary: [f64; 3],
    back: bool,
) -> [f64; 3] {
    let side = if back { -1.0 } else { 1.0 };
    match surface.shading {
        Shading::Flat => {
            // One colour per triangle: its centroid, its face normal (counter-clockwise front).
            let centroid = (p[0] + p[1] + p[2]) / 3.0;
            illuminate(lighting, surface, centroid, face_normal(p) * side)
        }
        Shading::Gouraud => {
            // The equation at each vertex with its own normal, then the colours interpolated.
            let corner = |i: usize| {
                let normal = n[i].normalize_or_zero() * side;
                illuminate(lighting, surface, p[i], normal)
            };
            let c = [corner(0), corner(1), corner(2)];
            [0, 1, 2].map(|k| {
                (c[0][k] * bary[0] + c[1][k] * bary[1] + c[2][k] * bary[2]).clamp(0.0, 1.0)
            })
        }
        Shading::Phong | Shading::Toon { .. } | Shading::Pbr => {
            let pos = p[0] * bary[0] + p[1] * bary[1] + p[2] * bary[2];
            illuminate(
                lighting,
                surface,
                pos,
                interpolated_normal(p, n, bary) * side,
            )
        }
    }
}
