//! The reference's answers about one triangle at one pixel, beside the frame it renders: for
//! the tests (the depth and colour a visible triangle has there) and for tools that measure
//! the renderers against other ground truths or explain their differences (the benchmark's
//! exact shadows, the texture tests' mip-level boundaries), so that those keep their metrics
//! to themselves and need no internals.

use super::{fill, shade, Reference};
use crate::scene::texture::MapKind;
use crate::scene::Shading;
use glam::DVec3;

/// What shading a triangle at a pixel asks of one light's shadow map
/// ([`Reference::shadow_lookup`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowLookup {
    /// The shaded world point.
    pub position: DVec3,
    /// Its unit normal, on the side the pixel sees.
    pub normal: DVec3,
    /// Unit direction from the point to the light.
    pub to_light: DVec3,
    /// Distance to the light (infinity for a directional light).
    pub distance: f64,
    /// The shadow factor the reference's map gives: 0 (shadowed) to 1 (lit); 1 where the
    /// light casts no shadows.
    pub factor: f64,
}

impl Reference {
    /// f64 depth z/w of the plane of input triangle `triangle` at the centre of pixel (x, y),
    /// by ray casting; `None` if the ray misses the plane (parallel) or the id is out of
    /// range.  The pixel need not be covered by the triangle (nor lie in the viewport).
    pub fn depth_at(&self, triangle: u32, x: u32, y: u32) -> Option<f64> {
        if triangle as usize >= self.setup.tris.len() {
            return None;
        }
        Some(self.rays.cast(&self.world(triangle), x, y)?.depth)
    }

    /// [`Reference::depth_at`] at sample `sample` of pixel (x, y), of the frame's sample
    /// pattern ([`crate::raster::sample_positions`]); `None` also for a sample out of range.
    pub fn sample_depth_at(&self, triangle: u32, x: u32, y: u32, sample: usize) -> Option<f64> {
        if triangle as usize >= self.setup.tris.len() || sample >= self.pattern.len() {
            return None;
        }
        let (sx, sy) = self.pattern.image_point(sample, x, y);
        Some(self.rays.cast_at(&self.world(triangle), sx, sy)?.depth)
    }

    /// Whether the alpha test of cut-out `triangle` at sample `sample` of pixel (x, y) is a
    /// near tie: it changes within [`crate::raster::ALPHA_TIE_UV`] of the sample's texture
    /// coordinates, so the GPU's f32 coordinates may decide it the other way.  False for a
    /// triangle that is no cut-out, an id or sample out of range, or a missed ray.
    pub fn alpha_tie_at(&self, triangle: u32, x: u32, y: u32, sample: usize) -> bool {
        if self.cutouts.is_none()
            || triangle as usize >= self.setup.tris.len()
            || sample >= self.pattern.len()
        {
            return false;
        }
        let (sx, sy) = self.pattern.image_point(sample, x, y);
        let Some(hit) = self.rays.cast_at(&self.world(triangle), sx, sy) else {
            return false;
        };
        self.alpha_tie(triangle, hit.bary)
    }

    /// The f64 shaded colour (rgb, each channel clamped to [0, 1]) of `triangle` at pixel
    /// (x, y), as [`Reference::render`] computes it when that triangle is visible there;
    /// `None` if the id is out of range or the ray misses the triangle's plane.
    ///
    /// Which side is lit comes from the surviving fan piece of the triangle that covers the
    /// pixel; if none covers it, from its first surviving piece; if none survived setup, the
    /// front side.
    pub fn shade_at(&self, triangle: u32, x: u32, y: u32) -> Option<[f64; 3]> {
        let back = self.back_at(triangle, x, y)?;
        self.shade_pixel(triangle, x, y, back)
    }

    /// Whether pixel (x, y) shows the back of `triangle` (see [`Reference::shade_at`]);
    /// `None` if the id is out of range.
    pub(super) fn back_at(&self, triangle: u32, x: u32, y: u32) -> Option<bool> {
        let t = triangle as usize;
        if t >= self.setup.tris.len() {
            return None;
        }
        let pieces = &self.setup.fans[self.setup.first[t]..self.setup.first[t + 1]];
        Some(
            pieces
                .iter()
                .find(|f| fill::covers(f, x, y))
                .or(pieces.first())
                .is_some_and(|f| f.back),
        )
    }

    /// The unit world-space normal that [`Reference::render`] lights `triangle` with at pixel
    /// (x, y): the face normal for flat shading, otherwise the perspective-correct
    /// interpolated vertex normal at the pixel centre's ray hit (Gouraud evaluates the equation
    /// at the vertices, but this is the normal it interpolates there), negated where the pixel
    /// shows a back face of a two-sided material.  `None` if the id is out of range or the ray
    /// misses the triangle's plane; zero for a degenerate triangle.  The side is chosen as in
    /// [`Reference::shade_at`].
    pub fn normal_at(&self, triangle: u32, x: u32, y: u32) -> Option<DVec3> {
        let back = self.back_at(triangle, x, y)?;
        let p = self.world(triangle);
        let surface = &self.surfaces[self.setup.tris[triangle as usize].material];
        let n = match surface.shading {
            Shading::Flat => shade::face_normal(&p),
            _ => {
                let hit = self.rays.cast(&p, x, y)?;
                shade::interpolated_normal(&p, &self.normals(triangle), hit.bary)
            }
        };
        Some(if back { -n } else { n })
    }

    /// Number of input triangles: the ids [`Reference::world_triangle`] and the per-pixel
    /// questions answer for are `0..triangles()`.
    pub fn triangles(&self) -> u32 {
        self.setup.tris.len() as u32
    }

    /// World-space vertices of input triangle `triangle` (in f64, as the reference shades
    /// it); `None` if the id is out of range.
    pub fn world_triangle(&self, triangle: u32) -> Option<[DVec3; 3]> {
        ((triangle as usize) < self.setup.tris.len()).then(|| self.world(triangle))
    }

    /// The lookup in light `light`'s shadow map that shading `triangle` at the centre of
    /// pixel (x, y) makes, as [`Reference::render`] makes it: `None` if an id is out of range,
    /// the ray misses the triangle's plane, the light does not reach the point (outside a
    /// spot's cone, or N.L <= 0: no lookup is made), or the surface is not shaded at the
    /// pixel itself (flat and Gouraud shading evaluate the equation at the face's centre or
    /// at its vertices; only Phong and toon surfaces answer).  The side is chosen as in
    /// [`Reference::shade_at`].
    pub fn shadow_lookup(
        &self,
        triangle: u32,
        x: u32,
        y: u32,
        light: usize,
    ) -> Option<ShadowLookup> {
        if light >= self.lighting.len() {
            return None;
        }
        let back = self.back_at(triangle, x, y)?;
        let surface = &self.surfaces[self.setup.tris[triangle as usize].material];
        if !surface.shading.per_pixel() {
            return None;
        }
        let p = self.world(triangle);
        let hit = self.rays.cast(&p, x, y)?;
        let [(pos, n)] =
            shade::shading_points(surface, &p, &self.normals(triangle), hit.bary, back)[..]
        else {
            return None;
        };
        let to = self.lighting.towards(light, pos)?;
        if n.dot(to.l) <= 0.0 {
            return None;
        }
        Some(ShadowLookup {
            position: pos,
            normal: n,
            to_light: to.l,
            distance: to.distance,
            factor: self.lighting.shadow_factor(light, pos, n, &to),
        })
    }

    /// The mip-mapping of `triangle`'s texture maps at the centre of pixel (x, y): per map of
    /// its material that the scene's filter mip-maps, the level of detail λ the filter takes
    /// there and the pyramid's top level, `(λ, top)`.  Empty if the id is out of range, the
    /// triangle has no maps or texture coordinates, the filter does not mip-map, or the ray
    /// misses its plane.
    pub fn mip_levels(&self, triangle: u32, x: u32, y: u32) -> Vec<(f64, f64)> {
        if triangle as usize >= self.setup.tris.len() {
            return Vec::new();
        }
        let material = self.setup.tris[triangle as usize].material;
        let (Some(maps), Some(uv)) = (&self.maps[material], self.tri_uvs(triangle)) else {
            return Vec::new();
        };
        let p = self.world(triangle);
        let Some(hit) = self.rays.cast(&p, x, y) else {
            return Vec::new();
        };
        let (sx, sy) = (x as f64 + 0.5, y as f64 + 0.5);
        let tc = super::texture::TexCoords::at(&self.rays, &p, &uv, hit.bary, sx, sy);
        MapKind::ALL
            .iter()
            .filter_map(|&k| maps.lod(k, self.filter, &tc))
            .collect()
    }
}
