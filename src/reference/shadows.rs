//! Shadow maps of the reference, in f64: each map rendered by the reference's own vertex, setup
//! and fill stages from the light's view ([`crate::scene::shadow`]), with depth by ray casting
//! (so coverage is the GPU's bit for bit, depth an independent f64 value), and the lookup and
//! percentage-closer filter written out again here.

use crate::scene::shadow::{cube_face, light_views, ShadowSettings, ShadowView, MAX_SLOPE};
use crate::scene::Scene;
use crate::Result;
use glam::{DMat4, DVec3, DVec4};

/// A shaded point whose depth lies within this of a map texel's depth (z/w) is a near tie: the
/// GPU, with f32 depths from plane equations, may decide the comparison the other way.  The
/// same size as [`crate::raster::DEPTH_TIE_EPSILON`], and for the same reason.
pub const SHADOW_TIE_DEPTH: f64 = 1e-5;

/// A lookup whose texel coordinate lies within this many texels of a texel boundary is a near
/// tie too: in f32 (a world position interpolated from f32 vertices, a f32 matrix) it may fall
/// in the neighbouring texel.  f32 positions carry ~1e-7 relative error, which at 8192 texels
/// is ~1e-3 of a texel; ten times that is safe.
pub const SHADOW_TIE_TEXEL: f64 = 1e-2;

/// Whether texel coordinate `x` lies within [`SHADOW_TIE_TEXEL`] of a texel boundary.
fn near_boundary(x: f64) -> bool {
    (x - x.round()).abs() < SHADOW_TIE_TEXEL
}

/// The map texel's depth and the point's own depth (z/w) that tap (x, y) of a point light's
/// face `m`, outside that face's map, compares: the tap's texel centre continues the face's
/// plane, so its direction from the light `o` lies in a neighbouring face, whose texel there
/// is read, and whose depth of the lookup point `q` it is compared with.  (Counting such taps
/// as lit, as beyond a spot's map, drew a light line through every shadow crossing a face
/// boundary.)  `None`: the point is behind that face (only a map far smaller than the filter
/// reaches that far), lit.  Sets `tie` where the face or the texel chosen is a near tie.
fn cube_tap(
    maps: &[Map],
    m: &Map,
    o: DVec3,
    q: DVec3,
    x: i64,
    y: i64,
    tie: &mut bool,
) -> Option<(f64, f64)> {
    let size = m.size as f64;
    let ndc = |i: i64| (i as f64 + 0.5) / size * 2.0 - 1.0;
    // A point on the tap's ray, by the face's own inverse projection (depth 0.5: any will do).
    let on_ray = m.view_proj.inverse() * DVec4::new(ndc(x), ndc(y), 0.5, 1.0);
    let t = on_ray.truncate() / on_ray.w - o;
    let g = cube_face(t.to_array());
    // Where the two largest coordinates are within a hundredth of a texel of each other (in the
    // face's plane) the f32 lookup may pick the other face.
    let mut a = t.abs().to_array();
    a.sort_by(f64::total_cmp);
    *tie |= a[2] - a[1] < SHADOW_TIE_TEXEL * 2.0 / size * a[2];
    let n = &maps[g];
    let c = n.view_proj * (o + t).extend(1.0);
    let p = n.view_proj * q.extend(1.0);
    if p.w.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let u = (c.x / c.w + 1.0) * 0.5 * size;
    let v = (c.y / c.w + 1.0) * 0.5 * size;
    *tie |= near_boundary(u) || near_boundary(v);
    let last = (n.size - 1) as f64;
    let (xi, yi) = (u.floor().clamp(0.0, last), v.floor().clamp(0.0, last));
    let stored = n.depth[yi as usize * n.size + xi as usize];
    Some((stored, p.z / p.w))
}

/// One map: the light's view in f64 and the nearest depth of every texel.
struct Map {
    size: usize,
    view_proj: DMat4,
    ortho: bool,
    texel: f64,
    /// Nearest depth z/w per texel, row-major; infinity where no triangle covers it.
    depth: Vec<f64>,
    /// Per texel, where the scene has cut-outs: whether a cut-out's alpha test there is a near
    /// tie, so that the GPU's map may hold another depth (empty without cut-outs).
    alpha_tie: Vec<bool>,
}

impl Map {
    fn render(scene: &Scene, view: &ShadowView, size: u32) -> Result<Self> {
        let n = size as usize;
        let view_proj = if view.ortho {
            view.view_proj.as_dmat4()
        } else {
            view.camera.projection(1.0).as_dmat4() * view.camera.view().as_dmat4()
        };
        let (depth, alpha_tie) = if view.empty {
            (vec![f64::INFINITY; n * n], Vec::new())
        } else {
            let ortho = view.ortho.then_some(view.view_proj);
            let r = super::Reference::through(&depth_scene(scene, view), size, size, ortho)?;
            // depth_scene has one sample per pixel: a texel per map pixel.  Cut-outs are tested
            // as in the image, and their near ties recorded.
            let vis = r.visibility(true);
            (vis.depth, vis.alpha_tie)
        };
        Ok(Map {
            size: n,
            view_proj,
            ortho: view.ortho,
            texel: view.texel as f64,
            depth,
            alpha_tie,
        })
    }
}

/// Every casting light's maps and the lookup's settings.
#[derive(Default)]
pub(super) struct Shadows {
    /// Per light: its maps (one, or six cube faces), empty when it casts none.
    lights: Vec<Vec<Map>>,
    bias: f64,
    normal_offset: f64,
    radius: i64,
}

impl std::fmt::Debug for Shadows {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Shadows")
            .field(
                "maps",
                &self.lights.iter().map(Vec::len).collect::<Vec<_>>(),
            )
            .finish()
    }
}

/// Where a light is, for the lookup.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Source {
    /// A point light at this position (which picks a cube face).
    Point(DVec3),
    /// A spot light at this position with this unit axis.
    Spot(DVec3, DVec3),
    /// A directional light.
    Directional,
}

/// A shadow factor and whether a comparison or a texel choice was a near tie.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Lookup {
    pub factor: f64,
    pub tie: bool,
}

impl Shadows {
    /// Renders the maps of every casting light of `scene`; `None` when no light casts.
    pub(super) fn new(scene: &Scene) -> Result<Option<Self>> {
        if !scene.shadows.any(scene) {
            return Ok(None);
        }
        let size = scene.shadows.map_size;
        let mut lights = Vec::new();
        for l in 0..scene.lights.len() {
            let maps = light_views(scene, l)
                .iter()
                .map(|v| Map::render(scene, v, size))
                .collect::<Result<Vec<_>>>()?;
            lights.push(maps);
        }
        Ok(Some(Shadows {
            lights,
            bias: scene.shadows.bias as f64,
            normal_offset: scene.shadows.normal_offset as f64,
            radius: scene.shadows.radius() as i64,
        }))
    }

    /// The shadow factor of light `light` at world point `p` with unit normal `n`, `l` the
    /// unit direction towards the light, N.L > 0, `source` where the light is.
    pub(super) fn lookup(
        &self,
        light: usize,
        source: Source,
        p: DVec3,
        n: DVec3,
        l: DVec3,
    ) -> Lookup {
        let lit = Lookup {
            factor: 1.0,
            tie: false,
        };
        let Some(maps) = self.lights.get(light).filter(|m| !m.is_empty()) else {
            return lit;
        };
        let face_of = |q: DVec3| match source {
            Source::Point(o) => cube_face((q - o).to_array()),
            _ => 0,
        };
        let m0 = &maps[face_of(p)];
        // A perspective texel's world size grows with the view distance (the clip w): the
        // largest coordinate from a point light (its cube face's axis), the distance along a
        // spot light's axis.
        let w0 = match source {
            _ if m0.ortho => 1.0,
            Source::Point(o) => (p - o).abs().max_element(),
            Source::Spot(o, axis) => (p - o).dot(axis).max(0.0),
            Source::Directional => 1.0,
        };
        let texel = m0.texel * w0;
        let cos = n.dot(l).clamp(0.0, 1.0);
        let tan = if cos > 0.0 {
            ((1.0 - cos * cos).sqrt() / cos).min(MAX_SLOPE as f64)
        } else {
            MAX_SLOPE as f64
        };
        let along_light = self.bias * texel * (1.0 + (self.radius as f64 + 1.0) * tan);
        let q = p + n * (self.normal_offset * texel) + l * along_light;
        let m = &maps[face_of(q)];
        let c: DVec4 = m.view_proj * q.extend(1.0);
        if c.w.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return lit;
        }
        let size = m.size as f64;
        let u = (c.x / c.w + 1.0) * 0.5 * size;
        let v = (c.y / c.w + 1.0) * 0.5 * size;
        let depth = c.z / c.w;
        let mut tie = near_boundary(u) || near_boundary(v);
        let (x0, y0) = (u.floor(), v.floor());
        if !(x0.is_finite() && y0.is_finite()) {
            return lit;
        }
        let (x0, y0) = (x0 as i64, y0 as i64);
        let r = self.radius;
        let mut lit_count = 0u32;
        for dy in -r..=r {
            for dx in -r..=r {
                let (x, y) = (x0 + dx, y0 + dy);
                let n = m.size as i64;
                let tap = if (0..n).contains(&x) && (0..n).contains(&y) {
                    let k = y as usize * m.size + x as usize;
                    tie |= m.alpha_tie.get(k) == Some(&true);
                    Some((m.depth[k], depth))
                } else if let Source::Point(o) = source {
                    cube_tap(maps, m, o, q, x, y, &mut tie)
                } else {
                    None
                };
                // Beyond a spot's or a directional light's map: lit.
                let Some((stored, depth)) = tap else {
                    lit_count += 1;
                    continue;
                };
                tie |= (depth - stored).abs() < SHADOW_TIE_DEPTH;
                lit_count += u32::from(depth <= stored);
            }
        }
        let side = (2 * r + 1) as f64;
        Lookup {
            factor: lit_count as f64 / (side * side),
            tie,
        }
    }
}

/// The scene a shadow map of `view` is rendered from: the same objects, seen from the light's
/// camera (an orthographic view's own projection is passed beside it), every material
/// two-sided (a map holds the nearest surface whichever way it faces), no lights, no
/// wireframe, no shadows of its own, one sample per texel.  The reference's own way; the
/// compute path builds a shadow view's data directly (`SceneData::shadow_map`).
fn depth_scene(scene: &Scene, view: &ShadowView) -> Scene {
    let mut s = scene.clone();
    s.camera = view.camera.clone();
    s.lights.clear();
    s.wireframe = None;
    s.shadows = ShadowSettings::default();
    // One sample per map texel: the lookup compares against one depth per texel.
    s.antialias = crate::scene::Antialias::default();
    for m in &mut s.materials {
        m.two_sided = true;
    }
    s
}
