//! Shadow maps of the reference, in f64: each map rendered by the reference's own vertex, setup
//! and fill stages from the light's view ([`crate::scene::shadow`]), with depth by ray casting
//! (so coverage is the GPU's bit for bit, depth an independent f64 value), and the lookup and
//! percentage-closer filter written out again here.

use super::fill;
use crate::scene::shadow::{cube_face, depth_scene, light_views, ShadowView, MAX_SLOPE};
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

/// One map: the light's view in f64 and the nearest depth of every texel.
struct Map {
    size: usize,
    view_proj: DMat4,
    ortho: bool,
    texel: f64,
    /// Nearest depth z/w per texel, row-major; infinity where no triangle covers it.
    depth: Vec<f64>,
}

impl Map {
    fn render(scene: &Scene, view: &ShadowView, size: u32) -> Result<Self> {
        let n = size as usize;
        let view_proj = if view.ortho {
            view.view_proj.as_dmat4()
        } else {
            view.camera.projection(1.0).as_dmat4() * view.camera.view().as_dmat4()
        };
        let depth = if view.empty {
            vec![f64::INFINITY; n * n]
        } else {
            let r = super::Reference::new(&depth_scene(scene, view), size, size)?;
            // depth_scene has one sample per pixel: a texel per map pixel.
            let target = fill::Target {
                rays: &r.rays,
                width: size,
                height: size,
                pattern: &r.pattern,
            };
            fill::run(&r.setup.fans, &|t| r.world(t), &target).depth
        };
        Ok(Map {
            size: n,
            view_proj,
            ortho: view.ortho,
            texel: view.texel as f64,
            depth,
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
        let near_boundary = |x: f64| (x - x.round()).abs() < SHADOW_TIE_TEXEL;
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
                if x < 0 || y < 0 || x >= m.size as i64 || y >= m.size as i64 {
                    lit_count += 1;
                    continue;
                }
                let stored = m.depth[y as usize * m.size + x as usize];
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
