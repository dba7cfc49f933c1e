//! A shadow map's error against exact shadows: the reference's shadow factor at every pixel
//! ([`Reference::shadow_lookup`]) against a shadow ray cast through a bounding-volume
//! hierarchy over the scene's triangles ([`super::bvh`]).  It measures the method (map size,
//! filter, bias), not either implementation: the GPU's maps agree with the reference's within
//! the differential bound.

use super::bvh::Bvh;
use fiatlux::reference::Reference;
use fiatlux::{Frame, NO_TRIANGLE};
use glam::DVec3;

/// A shadow map's shadow factor against exact ray-cast shadows ([`shadow_error`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShadowError {
    /// Pixels compared: lit by the light but for shadows.
    pub pixels: u64,
    /// Pixels whose map factor is on the other side of 1/2 from the exact one (shadowed by one
    /// method, lit by the other).
    pub misclassified: u64,
    /// Root mean square difference of the shadow factor (exact: 0 or 1).
    pub rmse: f64,
    /// Pixels the exact shadow ray finds shadowed.
    pub shadowed_exact: u64,
    /// Misclassified pixels lit by the map but shadowed exactly (light leaking, as at a
    /// contact with too large a bias: peter-panning).
    pub leaked: u64,
    /// Misclassified pixels shadowed by the map but lit exactly (acne, where the bias is too
    /// small, or the map's blur along shadow edges).
    pub acne: u64,
}

/// The shadow factor of light `light` at every pixel of `frame` (rendered from the scene of
/// `reference`, at its size, one sample per pixel) by the reference's shadow maps, against
/// exact shadows: the shadow ray from the shaded point to the light tested against every
/// triangle of the scene (1 when it reaches the light, else 0).  Only pixels that the light
/// reaches with N.L > 0 (inside a spot's cone) count, and only Phong or toon surfaces (flat
/// and Gouraud shade elsewhere than at the pixel).  The exact ray starts a hair (1e-7 of the
/// scene's size) off the surface along the normal, so that it does not hit the surface it
/// starts on.
pub fn shadow_error(reference: &Reference, frame: &Frame, light: usize) -> ShadowError {
    let tris: Vec<[DVec3; 3]> = (0..reference.triangles())
        .filter_map(|t| reference.world_triangle(t))
        .collect();
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in tris.iter().flatten() {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let hair = 1e-7 * (hi - lo).length().max(1e-12);
    let bvh = Bvh::new(tris);
    let width = frame.color.width();
    let mut e = ShadowError::default();
    let mut sq = 0.0;
    for (i, &t) in frame.triangle.iter().enumerate() {
        if t == NO_TRIANGLE {
            continue;
        }
        let (x, y) = (i as u32 % width, i as u32 / width);
        let Some(lookup) = reference.shadow_lookup(t, x, y, light) else {
            continue;
        };
        let map = lookup.factor;
        let origin = lookup.position + lookup.normal * hair;
        let far = if lookup.distance.is_finite() {
            lookup.distance * (1.0 - 1e-9)
        } else {
            f64::INFINITY
        };
        let exact = if bvh.occluded(origin, lookup.to_light, 0.0, far) {
            0.0
        } else {
            1.0
        };
        e.pixels += 1;
        e.misclassified += u64::from((map >= 0.5) != (exact >= 0.5));
        e.leaked += u64::from(map >= 0.5 && exact < 0.5);
        e.acne += u64::from(map < 0.5 && exact >= 0.5);
        sq += (map - exact) * (map - exact);
        e.shadowed_exact += u64::from(exact < 0.5);
    }
    e.rmse = if e.pixels > 0 {
        (sq / e.pixels as f64).sqrt()
    } else {
        0.0
    };
    e
}
