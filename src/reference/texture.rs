//! Texture maps in the reference: an f64 sampler of its own, on the shared mip pyramid
//! ([`crate::scene::texture::Texture`], built once by the loader: it is data), with the same
//! filters, wrap modes and map semantics as `shaders/texture.glsl` (see docs/textures.md):
//!
//! * transformed coordinates `uv * s + o`; v = 0 is the bottom row; the texel centres of a
//!   W x H level lie at ((i + 0.5) / W, 1 - (j + 0.5) / H);
//! * nearest and bilinear read level 0; trilinear blends the bilinear samples of levels
//!   floor(λ) and floor(λ) + 1 with λ = log2 of the longer of the pixel's footprint axes in
//!   level-0 texels (clamped to the pyramid); anisotropic averages n = min(ceil(major /
//!   minor), 16) trilinear samples spread over the major axis, on λ = log2(major / n);
//! * the screen derivatives of the texture coordinates come from the ray-cast barycentrics:
//!   central differences 1/1024 pixel apart of the exact f64 ray-plane intersection, a
//!   smooth function of the image point (the GPU evaluates the same derivative analytically
//!   from its interpolation planes);
//! * maps multiply k_d, k_a, k_s per channel and n by the red channel; bump maps perturb the
//!   normal by Blinn's formula, with the slope from central differences one texel apart on
//!   level 0 (a height step of 1 per texel is a slope of `-bm`); normal maps are tangent-space, in the frame of dP/du made orthogonal
//!   to N and N x T turned towards dP/dv, per triangle.

use super::fill::Rays;
use super::shade::Surface;
use crate::scene::texture::{MapKind, Texture, TextureLevel, Wrap};
use crate::scene::{Material, TextureFilter};
use glam::{DVec2, DVec3, DVec4};
use std::sync::Arc;

/// Image distance, in pixels, of the central differences of the barycentrics.  The
/// barycentrics are rational functions of the image point whose second derivative is of the
/// order of their first over the triangle's screen size; 1/1024 px keeps the truncation error
/// near 1e-7 of the derivative while f64 cancellation costs about 1e-13.
const DERIVATIVE_STEP: f64 = 1.0 / 1024.0;

/// Most samples of the anisotropic filter (MAX_ANISOTROPY of the GPU).
const MAX_ANISOTROPY: f64 = crate::abi::MAX_ANISOTROPY as f64;

/// One map of a material, in f64.
#[derive(Clone, Debug)]
pub(super) struct RefMap {
    texture: Arc<Texture>,
    scale: DVec2,
    offset: DVec2,
    cross: DVec2,
    wrap: [Wrap; 2],
    strength: f64,
}

impl RefMap {
    /// Texture coordinates `uv` transformed: scale, the cross terms of a rotation, offset.
    fn at(&self, uv: DVec2) -> DVec2 {
        self.along(uv) + self.offset
    }

    /// A direction (a derivative) in texture coordinates transformed, without the offset.
    fn along(&self, d: DVec2) -> DVec2 {
        d * self.scale + DVec2::new(d.y, d.x) * self.cross
    }

    /// Directions of the world tangents along the transformed u and v, from dP/du `pu` and
    /// dP/dv `pv` of the untransformed ones: [dP/du' dP/dv'] = [pu pv] A^-1, A the transform's
    /// matrix, each up to the positive factor 1 / |det A|.
    fn tangents(&self, pu: DVec3, pv: DVec3) -> (DVec3, DVec3) {
        let (a, e, b, d) = (self.scale.x, self.scale.y, self.cross.x, self.cross.y);
        let s = sign(a * e - b * d);
        ((pu * e - pv * d) * s, (pv * a - pu * b) * s)
    }
}

/// A material's maps, indexed by [`MapKind::index`].
#[derive(Clone, Debug, Default)]
pub(super) struct RefMaps {
    maps: [Option<RefMap>; 7],
}

impl RefMaps {
    /// The maps of `m`; `None` when it has none or its shading is not per pixel.
    pub(super) fn of(m: &Material) -> Option<RefMaps> {
        if !m.maps.any() || !m.shading.per_pixel() {
            return None;
        }
        let mut out = RefMaps::default();
        for kind in MapKind::ALL {
            out.maps[kind.index()] = m.maps.get(kind).map(|map| RefMap {
                texture: map.texture.clone(),
                scale: map.scale.as_dvec2(),
                offset: map.offset.as_dvec2(),
                cross: map.cross.as_dvec2(),
                wrap: map.wrap,
                strength: map.strength as f64,
            });
        }
        Some(out)
    }

    pub(super) fn get(&self, kind: MapKind) -> Option<&RefMap> {
        self.maps[kind.index()].as_ref()
    }

    /// The level of detail λ that map `kind` takes at `tc` with `filter`, and its top level;
    /// `None` without such a map or without mip-mapping (nearest, bilinear, bump maps).
    pub(super) fn lod(
        &self,
        kind: MapKind,
        filter: TextureFilter,
        tc: &TexCoords,
    ) -> Option<(f64, f64)> {
        if kind == MapKind::Bump {
            return None;
        }
        let map = self.get(kind)?;
        let l = lod(&map.texture, filter, map.along(tc.dx), map.along(tc.dy))?;
        Some((l, (map.texture.levels.len() - 1) as f64))
    }
}

fn texel(level: &TextureLevel, x: i64, y: i64) -> DVec4 {
    let t = level.texels[(y * level.width as i64 + x) as usize];
    DVec4::new(t[0] as f64, t[1] as f64, t[2] as f64, t[3] as f64) / 255.0
}

/// Index `i` (in [-1, n], from coordinates [`wrap_uv`] brought into one period) brought into
/// [0, n): by one period (repeat), to the edge (clamp, and mirror, whose neighbour beyond an
/// edge is the edge texel itself).
fn wrap_index(i: i64, n: i64, wrap: Wrap) -> i64 {
    match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::Clamp | Wrap::Mirror => i.clamp(0, n - 1),
    }
}

/// One coordinate brought into the period the lookups index: its fraction (repeat), folded
/// into [0, 1] (mirror), or bounded (clamp: the edge texel is taken anyway; the bound keeps
/// the integer conversion in range).
fn wrap_coord(t: f64, wrap: Wrap) -> f64 {
    match wrap {
        Wrap::Repeat => t - t.floor(),
        Wrap::Clamp => t.clamp(-1.0, 2.0),
        Wrap::Mirror => {
            let m = t - 2.0 * (t * 0.5).floor();
            if m > 1.0 {
                2.0 - m
            } else {
                m
            }
        }
    }
}

fn wrap_uv(uv: DVec2, wrap: [Wrap; 2]) -> DVec2 {
    DVec2::new(wrap_coord(uv.x, wrap[0]), wrap_coord(uv.y, wrap[1]))
}

/// The indices of the texel of `level` whose square contains `uv` (not yet transformed by a
/// map: the caller has).
fn nearest_index(level: &TextureLevel, uv: DVec2, wrap: [Wrap; 2]) -> (i64, i64) {
    let st = wrap_uv(uv, wrap);
    let (w, h) = (level.width as i64, level.height as i64);
    let x = wrap_index((st.x * w as f64).floor() as i64, w, wrap[0]);
    let y = wrap_index(((1.0 - st.y) * h as f64).floor() as i64, h, wrap[1]);
    (x, y)
}

fn nearest(level: &TextureLevel, uv: DVec2, wrap: [Wrap; 2]) -> DVec4 {
    let (x, y) = nearest_index(level, uv, wrap);
    texel(level, x, y)
}

/// The alpha (0..=255) of `map`'s level-0 texel nearest to the untransformed texture
/// coordinates `uv` (the cut-out rule, `crate::raster` step 6).
pub(super) fn nearest_alpha(map: &RefMap, uv: DVec2) -> u8 {
    let level = &map.texture.levels[0];
    let (x, y) = nearest_index(level, map.at(uv), map.wrap);
    level.texels[(y * level.width as i64 + x) as usize][3]
}

fn bilinear(level: &TextureLevel, uv: DVec2, wrap: [Wrap; 2]) -> DVec4 {
    let st = wrap_uv(uv, wrap);
    let (w, h) = (level.width as i64, level.height as i64);
    let p = DVec2::new(st.x * w as f64, (1.0 - st.y) * h as f64) - 0.5;
    let p0 = p.floor();
    let f = p - p0;
    let (x0, y0) = (p0.x as i64, p0.y as i64);
    let (xa, xb) = (wrap_index(x0, w, wrap[0]), wrap_index(x0 + 1, w, wrap[0]));
    let (ya, yb) = (wrap_index(y0, h, wrap[1]), wrap_index(y0 + 1, h, wrap[1]));
    let top = texel(level, xa, ya) * (1.0 - f.x) + texel(level, xb, ya) * f.x;
    let bottom = texel(level, xa, yb) * (1.0 - f.x) + texel(level, xb, yb) * f.x;
    top * (1.0 - f.y) + bottom * f.y
}

fn trilinear(texture: &Texture, uv: DVec2, lod: f64, wrap: [Wrap; 2]) -> DVec4 {
    let top = (texture.levels.len() - 1) as f64;
    // NaN (no footprint at all) counts as level 0, like the GPU's clamp.
    let lod = if lod.is_nan() {
        0.0
    } else {
        lod.clamp(0.0, top)
    };
    let lo = lod.floor();
    let t = lod - lo;
    let a = bilinear(&texture.levels[lo as usize], uv, wrap);
    if t > 0.0 {
        let b = bilinear(&texture.levels[lo as usize + 1], uv, wrap);
        a * (1.0 - t) + b * t
    } else {
        a
    }
}

/// The level-of-detail λ that the trilinear filter takes for the derivatives (`None` for the
/// filters without mip-mapping); used to report where the two renderers' levels may differ.
fn lod(texture: &Texture, filter: TextureFilter, dx: DVec2, dy: DVec2) -> Option<f64> {
    let (w, h) = texture.size();
    let size = DVec2::new(w as f64, h as f64);
    let (lx, ly) = ((dx * size).length(), (dy * size).length());
    match filter {
        TextureFilter::Nearest | TextureFilter::Bilinear => None,
        TextureFilter::Trilinear => Some(lx.max(ly).log2()),
        TextureFilter::Anisotropic => {
            let (major, minor) = (lx.max(ly), lx.min(ly));
            Some((major / anisotropic_count(major, minor)).log2())
        }
    }
}

/// Samples of the anisotropic filter for a footprint of axes `major` >= `minor` texels.
fn anisotropic_count(major: f64, minor: f64) -> f64 {
    if major > 0.0 {
        if minor > 0.0 {
            (major / minor).ceil().min(MAX_ANISOTROPY)
        } else {
            MAX_ANISOTROPY
        }
    } else {
        1.0
    }
}

/// `map` at texture coordinates `uv` (not yet transformed) with screen derivatives `dx`, `dy`.
fn sample(map: &RefMap, filter: TextureFilter, uv: DVec2, dx: DVec2, dy: DVec2) -> DVec4 {
    let (uv, dx, dy) = (map.at(uv), map.along(dx), map.along(dy));
    let t = &*map.texture;
    match filter {
        TextureFilter::Nearest => nearest(&t.levels[0], uv, map.wrap),
        TextureFilter::Bilinear => bilinear(&t.levels[0], uv, map.wrap),
        TextureFilter::Trilinear => {
            trilinear(t, uv, lod(t, filter, dx, dy).unwrap_or(0.0), map.wrap)
        }
        TextureFilter::Anisotropic => {
            let (w, h) = t.size();
            let size = DVec2::new(w as f64, h as f64);
            let (lx, ly) = ((dx * size).length(), (dy * size).length());
            let n = anisotropic_count(lx.max(ly), lx.min(ly));
            let lod = lod(t, filter, dx, dy).unwrap_or(0.0);
            let axis = if lx >= ly { dx } else { dy };
            let mut sum = DVec4::ZERO;
            for k in 0..n as u32 {
                let at = uv + axis * ((k as f64 + 0.5) / n - 0.5);
                sum += trilinear(t, at, lod, map.wrap);
            }
            sum / n
        }
    }
}

/// The bump map's slope along u and v at `uv` (not yet transformed): the height difference
/// per level-0 texel (central differences one texel apart, halved) times the strength.
fn bump_slope(map: &RefMap, uv: DVec2) -> DVec2 {
    let uv = map.at(uv);
    let level = &map.texture.levels[0];
    let step = DVec2::new(1.0 / level.width as f64, 1.0 / level.height as f64);
    let h = |d: DVec2| bilinear(level, uv + d, map.wrap).x;
    let hu = h(DVec2::new(step.x, 0.0)) - h(DVec2::new(-step.x, 0.0));
    let hv = h(DVec2::new(0.0, step.y)) - h(DVec2::new(0.0, -step.y));
    map.strength * 0.5 * DVec2::new(hu, hv)
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The texture coordinates of a triangle's pixel and their screen derivatives.
pub(super) struct TexCoords {
    /// At the shaded point.
    pub uv: DVec2,
    /// Per pixel to the right.
    pub dx: DVec2,
    /// Per pixel down.
    pub dy: DVec2,
}

impl TexCoords {
    /// At the image point (cx, cy) (a pixel centre, or a sample's centroid) of the triangle
    /// with world vertices `p` and texture coordinates `uv`, where its barycentrics are `bary`.
    pub(super) fn at(
        rays: &Rays,
        p: &[DVec3; 3],
        uv: &[DVec2; 3],
        bary: [f64; 3],
        cx: f64,
        cy: f64,
    ) -> TexCoords {
        let interpolate = |b: [f64; 3]| uv[0] * b[0] + uv[1] * b[1] + uv[2] * b[2];
        let at = |sx: f64, sy: f64| rays.cast_at(p, sx, sy).map(|hit| interpolate(hit.bary));
        let centre = interpolate(bary);
        let h = DERIVATIVE_STEP;
        let diff = |a: Option<DVec2>, b: Option<DVec2>| match (a, b) {
            (Some(a), Some(b)) => (a - b) / (2.0 * h),
            _ => DVec2::ZERO,
        };
        TexCoords {
            uv: centre,
            dx: diff(at(cx + h, cy), at(cx - h, cy)),
            dy: diff(at(cx, cy + h), at(cx, cy - h)),
        }
    }
}

/// Applies `maps` to `surface` and the unit normal `n` at texture coordinates `tc` of the
/// triangle with world vertices `p` and texture coordinates `uv`.
pub(super) fn apply(
    maps: &RefMaps,
    filter: TextureFilter,
    tc: &TexCoords,
    p: &[DVec3; 3],
    uv: &[DVec2; 3],
    surface: &mut Surface,
    n: &mut DVec3,
) {
    let s = |kind: MapKind| {
        maps.get(kind)
            .map(|m| sample(m, filter, tc.uv, tc.dx, tc.dy))
    };
    if let Some(c) = s(MapKind::Diffuse) {
        surface.kd *= c.truncate();
    }
    if let Some(c) = s(MapKind::Ambient) {
        surface.ka *= c.truncate();
    }
    if let Some(c) = s(MapKind::Specular) {
        surface.ks *= c.truncate();
    }
    if let Some(c) = s(MapKind::Shininess) {
        surface.n *= c.x;
    }
    if maps.get(MapKind::Bump).is_none() && maps.get(MapKind::Normal).is_none() {
        return;
    }
    // dP/du and dP/dv of the triangle's linear parametrisation.
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
    let det = d1.x * d2.y - d2.x * d1.y;
    if det == 0.0 || !det.is_finite() {
        return;
    }
    let pu = (e1 * d2.y - e2 * d1.y) / det;
    let pv = (e2 * d1.x - e1 * d2.x) / det;
    if let Some(map) = maps.get(MapKind::Bump) {
        // Blinn: N' = N + (F_u (N x P_v) - F_v (N x P_u)) / ((P_u x P_v) . N).
        let f = bump_slope(map, tc.uv)
            * DVec2::new(pu.length(), pv.length())
            * DVec2::new(sign(map.scale.x), sign(map.scale.y));
        let scale = pu.cross(pv).dot(*n);
        if scale != 0.0 {
            let bumped = *n + (n.cross(pv) * f.x - n.cross(pu) * f.y) / scale;
            if bumped.length() > 0.0 {
                *n = bumped.normalize();
            }
        }
    }
    if let Some(map) = maps.get(MapKind::Normal) {
        let c = sample(map, filter, tc.uv, tc.dx, tc.dy).truncate() * 2.0 - 1.0;
        // The tangent frame of the transformed coordinates (a negative scale flips its axis).
        let (tu, tv) = map.tangents(pu, pv);
        let t = tu - *n * n.dot(tu);
        if t.length() > 0.0 {
            let t = t.normalize();
            let mut b = n.cross(t);
            if b.dot(tv) < 0.0 {
                b = -b;
            }
            let mapped = t * c.x + b * c.y + *n * c.z;
            if mapped.length() > 0.0 {
                *n = mapped.normalize();
            }
        }
    }
}
