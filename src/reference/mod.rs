//! The CPU reference renderer: the oracle the GPU path is checked against, pixel by pixel.
//!
//! It is written for obvious correctness, not speed, and shares nothing with the GPU path
//! beyond the scene, the f32 matrices of [`crate::raster::object_clip_matrix`] and the
//! rasterization contract of [`crate::raster`].  Its stages carry the pipeline's names:
//!
//! * **vertex** (`vertex.rs`): clip positions in f32, operation by operation as contract
//!   step 1; world positions and normals (through the normal matrix, the inverse transpose
//!   of the model's upper 3x3) in f64.
//! * **setup** (`setup.rs`): contract steps 2-5 in f32: plane distances, trivial
//!   accept/reject, Sutherland-Hodgman clipping, snapping with round-half-to-even, the fan
//!   `(p0, p_i, p_i+1)`, the i64 signed area and face culling.
//! * **binning**: not needed.  The GPU sorts triangles into screen tiles so that its fill
//!   invocations have bounded work; the reference simply walks each triangle's pixel
//!   bounding box, which gives the same coverage without the extra machinery.
//! * **fill** (`fill.rs`): coverage with i64 edge functions and the top-left rule, depth by
//!   ray casting, and visibility.
//! * **shade** (`shade.rs`): the Phong equation below, in f64.
//!
//! # Coverage and visibility
//!
//! A fan triangle covers pixel (x, y) when the pixel centre `(256x + 128, 256y + 128)` (sub-
//! pixel units, y down) is strictly inside each edge, or exactly on an edge that is a *top*
//! edge (horizontal, third vertex below it) or a *left* edge (not horizontal, interior to its
//! right).  Only pixels whose centres lie in the triangle's integer bounding box, clamped to
//! the viewport, are tested.
//!
//! Depth is computed independently of the GPU's screen-space plane equations: the camera ray
//! through the pixel centre — NDC `((x + 0.5) / W * 2 - 1, (y + 0.5) / H * 2 - 1)` unprojected
//! at depths 0 and 1 with the f64 inverse of `projection * view` — is intersected with the
//! world-space plane of the *input* triangle (Moller-Trumbore, barycentrics not clamped), and
//! the depth is z/w of the hit point through the f64 `projection * view`.  The barycentrics of
//! the hit are perspective-correct by construction and drive the shading.  Of the triangles
//! covering a pixel the smallest depth wins; exactly equal f64 depths go to the smaller
//! triangle id.  Ids number the input triangles object by object, in order; the fan pieces of
//! a clipped triangle share their input triangle's id.  A covered pixel whose ray is parallel
//! to the plane (a triangle seen exactly edge-on) has no depth and is skipped.
//!
//! # Shading
//!
//! With P the interpolated world position, N the normalised interpolated world normal, V the
//! unit vector from P to the eye and, per point light, L the unit vector from P to the light
//! at distance d and R = 2 (N·L) N - L:
//!
//! ```text
//! I = I_a k_a + Σ_lights f_att I_p [k_d (N·L) + k_s (R·V)^n],   f_att = 1 / (a + b d + c d²)
//! ```
//!
//! per RGB channel (component-wise products), each channel clamped to [0, 1] and converted
//! with [`crate::raster::to_unorm8`]; alpha is 255.  Conventions:
//!
//! * A light with N·L <= 0 contributes nothing (neither diffuse nor specular).
//! * R·V is clamped to 0 from below; with n = 0 the specular factor is 1.
//! * If the interpolated normal is shorter than 1e-12, the geometric face normal
//!   `normalize((P1 - P0) x (P2 - P0))` replaces it.
//! * A back face of a two-sided material (positive signed area, see [`crate::raster`]) is lit
//!   with -N.  Back faces of one-sided materials are culled.
//! * A light exactly on the surface (d = 0) has no direction and is skipped.
//! * No NaN reaches the image: a term that would be NaN (only possible as `0 * inf`, e.g. an
//!   attenuation that underflows to an infinite f_att on a zero coefficient) counts as 0.
//!
//! Pixels no triangle covers get the scene's background colour, depth `f32::INFINITY` and
//! triangle [`NO_TRIANGLE`].

mod cutout;
mod fill;
mod queries;
mod setup;
mod shade;
mod shadows;
mod texture;
mod vertex;
mod wire;

use crate::abi::{MAX_VIEWPORT, NO_TRIANGLE};
use crate::raster::to_unorm8;
use crate::scene::Scene;
use crate::{Frame, FrameStats, Result};
use glam::{DVec2, DVec3};
use image::{Rgba, RgbaImage};

pub use queries::ShadowLookup;

/// A scene prepared for one resolution: vertex and setup stages done, ready to render or to
/// answer per-pixel questions about any triangle.
pub struct Reference {
    width: u32,
    height: u32,
    triangles_in: u64,
    background: Rgba<u8>,
    rays: fill::Rays,
    lighting: shade::Lighting,
    /// The scene's materials, indexed like [`Scene::materials`].
    surfaces: Vec<shade::Surface>,
    vertices: vertex::Vertices,
    setup: setup::Setup,
    wire: Option<wire::Wire>,
    /// Per material: its texture maps, where its shading applies them.
    maps: Vec<Option<texture::RefMaps>>,
    /// Per vertex: its texture coordinates, `None` where its mesh has none.
    uvs: Vec<Option<DVec2>>,
    filter: crate::scene::TextureFilter,
    /// The sample points of a pixel and whether each is shaded on its own.
    pattern: fill::Pattern,
    per_sample: bool,
    merge_surfaces: bool,
    /// The background's rgb, which uncovered samples contribute to a resolved pixel.
    background_rgb: [f64; 3],
    /// The materials' alpha tests, when some material is a cut-out.
    cutouts: Option<cutout::Cutouts>,
}

/// One shading of a pixel: a triangle, where it is shaded (image point), how many of the
/// pixel's samples take its colour and the first of them.
struct Group {
    t: u32,
    at: (f64, f64),
    count: usize,
    first: usize,
}

impl Reference {
    /// Checks `scene` and the resolution ([`crate::limits::check`]), then runs the vertex and setup stages.
    pub fn new(scene: &Scene, width: u32, height: u32) -> Result<Self> {
        Self::through(scene, width, height, None)
    }

    /// [`Reference::new`] through the camera's projection, or through `ortho` (world ->
    /// clip of an orthographic shadow map, whose rays start on its near plane) where given.
    fn through(scene: &Scene, width: u32, height: u32, ortho: Option<glam::Mat4>) -> Result<Self> {
        crate::limits::check(scene, width, height, MAX_VIEWPORT)?;
        let view_proj = ortho.unwrap_or_else(|| scene.view_projection(width, height));
        let vertices = vertex::run(scene, view_proj);
        let setup = setup::run(scene, &vertices, width, height);
        let bg = scene.background.to_array().map(|c| to_unorm8(c as f64));
        Ok(Reference {
            width,
            height,
            triangles_in: scene.triangle_count() as u64,
            background: Rgba(bg),
            rays: fill::Rays::new(scene, width, height, ortho),
            lighting: shade::Lighting::new(scene)
                .with_shadows(shadows::Shadows::new(scene)?.map(std::sync::Arc::new)),
            surfaces: scene.materials.iter().map(shade::Surface::from).collect(),
            vertices,
            setup,
            wire: wire::Wire::new(scene, width, height),
            maps: scene.materials.iter().map(texture::RefMaps::of).collect(),
            uvs: scene
                .objects
                .iter()
                .flat_map(|o| {
                    (0..o.mesh.positions.len()).map(|k| o.mesh.uvs.get(k).map(|uv| uv.as_dvec2()))
                })
                .collect(),
            filter: scene.texture_filter,
            pattern: fill::Pattern::new(scene.antialias.samples),
            per_sample: scene.antialias.per_sample,
            merge_surfaces: scene.antialias.merge_surfaces,
            background_rgb: scene.background.truncate().as_dvec3().to_array(),
            cutouts: cutout::Cutouts::new(scene),
        })
    }

    /// Coverage and visibility of every sample (fill), cut-outs tested; with `ties`, the
    /// samples where a cut-out's test is a near tie marked too (an empty list without cut-outs).
    fn visibility(&self, ties: bool) -> fill::Visibility {
        let keeps = |t: u32, b: [f64; 3]| self.keeps(t, b);
        let tie = |t: u32, b: [f64; 3]| self.alpha_tie(t, b);
        let target = fill::Target {
            rays: &self.rays,
            width: self.width,
            height: self.height,
            pattern: &self.pattern,
            keeps: self
                .cutouts
                .as_ref()
                .map(|_| &keeps as &(dyn Fn(u32, [f64; 3]) -> bool + Sync)),
            alpha_ties: (ties && self.cutouts.is_some())
                .then_some(&tie as &(dyn Fn(u32, [f64; 3]) -> bool + Sync)),
        };
        fill::run(&self.setup.fans, &|t| self.world(t), &target)
    }

    /// The texture coordinates of input triangle `t` at barycentrics `b`, if its mesh has them.
    fn uv_at(&self, t: u32, b: [f64; 3]) -> Option<DVec2> {
        let uv = self.tri_uvs(t)?;
        Some(uv[0] * b[0] + uv[1] * b[1] + uv[2] * b[2])
    }

    /// The cut-outs and the material of input triangle `t`, when its material is one.  Called
    /// for every covered sample of a scene with cut-outs: the material is checked before any
    /// texture coordinate is interpolated.
    fn cutout_of(&self, t: u32) -> Option<(&cutout::Cutouts, usize)> {
        let cutouts = self.cutouts.as_ref()?;
        let material = self.setup.tris[t as usize].material;
        cutouts.applies(material).then_some((cutouts, material))
    }

    /// Whether input triangle `t` keeps a covered sample at barycentrics `b` (its material's
    /// alpha test; true for a triangle that is no cut-out).
    fn keeps(&self, t: u32, b: [f64; 3]) -> bool {
        self.cutout_of(t).is_none_or(|(cutouts, material)| {
            cutouts.keeps(material, self.maps[material].as_ref(), self.uv_at(t, b))
        })
    }

    /// Whether input triangle `t`'s alpha test at barycentrics `b` is a near tie
    /// ([`cutout::Cutouts::tie`]; false for a triangle that is no cut-out).
    fn alpha_tie(&self, t: u32, b: [f64; 3]) -> bool {
        self.cutout_of(t).is_some_and(|(cutouts, material)| {
            cutouts.tie(material, self.maps[material].as_ref(), self.uv_at(t, b))
        })
    }

    /// Texture coordinates of input triangle `t`, if its mesh has them.
    fn tri_uvs(&self, t: u32) -> Option<[DVec2; 3]> {
        let v = self.setup.tris[t as usize].v;
        Some([self.uvs[v[0]]?, self.uvs[v[1]]?, self.uvs[v[2]]?])
    }

    /// The lit colour of input triangle `t` at the image point (sx, sy) with its texture maps,
    /// if it has maps that apply.
    fn shade_textured(
        &self,
        t: u32,
        (sx, sy): (f64, f64),
        bary: [f64; 3],
        back: bool,
    ) -> Option<[f64; 3]> {
        let material = self.setup.tris[t as usize].material;
        let maps = self.maps[material].as_ref()?;
        let uv = self.tri_uvs(t)?;
        let p = self.world(t);
        let side = if back { -1.0 } else { 1.0 };
        let mut n = shade::interpolated_normal(&p, &self.normals(t), bary) * side;
        let pos = p[0] * bary[0] + p[1] * bary[1] + p[2] * bary[2];
        let tc = texture::TexCoords::at(&self.rays, &p, &uv, bary, sx, sy);
        let mut surface = self.surfaces[material];
        texture::apply(maps, self.filter, &tc, &p, &uv, &mut surface, &mut n);
        Some(shade::illuminate(&self.lighting, &surface, pos, n))
    }

    /// Whether input triangle `t` (in range) is flat-shaded.
    fn flat(&self, t: u32) -> bool {
        let material = self.setup.tris[t as usize].material;
        self.surfaces[material].shading == crate::scene::Shading::Flat
    }

    /// World-space vertices of input triangle `t` (which must be in range).
    fn world(&self, t: u32) -> [DVec3; 3] {
        self.setup.tris[t as usize]
            .v
            .map(|i| self.vertices.world[i])
    }

    /// World-space normals (not normalised) of input triangle `t`.
    fn normals(&self, t: u32) -> [DVec3; 3] {
        self.setup.tris[t as usize]
            .v
            .map(|i| self.vertices.normal[i])
    }

    /// The colour of input triangle `t` at pixel (x, y) seen from the `back` side: shaded
    /// (or the background, for a wireframe alone), with the wireframe blended in.
    fn shade_pixel(&self, t: u32, x: u32, y: u32, back: bool) -> Option<[f64; 3]> {
        self.shade_point(t, (x as f64 + 0.5, y as f64 + 0.5), back)
    }

    /// [`Reference::shade_pixel`] at the image point (sx, sy) (a pixel centre is at
    /// (x + 0.5, y + 0.5)), each channel clamped to [0, 1].
    fn shade_point(&self, t: u32, (sx, sy): (f64, f64), back: bool) -> Option<[f64; 3]> {
        let p = self.world(t);
        let hit = self.rays.cast_at(&p, sx, sy)?;
        let surface = &self.surfaces[self.setup.tris[t as usize].material];
        let lit = || {
            if let Some(c) = self.shade_textured(t, (sx, sy), hit.bary, back) {
                return c;
            }
            shade::shade(
                &self.lighting,
                surface,
                &p,
                &self.normals(t),
                hit.bary,
                back,
            )
        };
        let Some(wire) = &self.wire else {
            return Some(lit());
        };
        let base = if wire.alone { wire.background } else { lit() };
        let clip = self.setup.tris[t as usize].v.map(|i| self.vertices.clip[i]);
        Some(wire.blend(base, wire.distance(t, clip, sx, sy)))
    }

    /// Renders the prepared scene: fill (coverage, depth, visibility), then shade.
    pub fn render(&self) -> Frame {
        let (w, h) = (self.width, self.height);
        let n = self.pattern.len();
        let vis = self.visibility(false);
        // The f64 buffer is the largest one; convert it first so it can be freed before the
        // colour image is allocated (at 16384 x 16384 every buffer is gigabytes).
        let depth: Vec<f32> = vis.depth.iter().map(|&d| d as f32).collect();
        drop(vis.depth);
        let mut color = RgbaImage::from_pixel(w, h, self.background);
        // Shading is independent per pixel: bands of rows go to separate threads.
        let rows = fill::band_rows(h, fill::threads(h));
        let (tri, back) = (&vis.tri, &vis.back);
        let shaded: u64 = std::thread::scope(|scope| {
            let bands: Vec<_> = color
                .chunks_mut(rows * w as usize * 4)
                .enumerate()
                .map(|(band, out)| {
                    scope.spawn(move || {
                        let mut shaded = 0;
                        for (j, px) in out.chunks_exact_mut(4).enumerate() {
                            let i = band * rows * w as usize + j;
                            let ids = &tri[i * n..(i + 1) * n];
                            if ids.iter().all(|&t| t == NO_TRIANGLE) {
                                continue;
                            }
                            let (x, y) = ((i % w as usize) as u32, (i / w as usize) as u32);
                            let (rgb, points) = self.resolve(x, y, ids, &back[i * n..(i + 1) * n]);
                            shaded += points;
                            let [r, g, b] = rgb.map(to_unorm8);
                            px.copy_from_slice(&[r, g, b, 255]);
                        }
                        shaded
                    })
                })
                .collect();
            bands.into_iter().map(|b| b.join().unwrap_or(0)).sum()
        });
        Frame {
            color,
            samples: n as u32,
            depth,
            triangle: vis.tri,
            stats: FrameStats {
                triangles_in: self.triangles_in,
                triangles_drawn: self.setup.fans.len() as u64,
                culled_backface: self.setup.counts.backface,
                culled_frustum: self.setup.counts.frustum,
                culled_degenerate: self.setup.counts.degenerate,
                clipped: self.setup.counts.clipped,
                pixels_shaded: shaded,
                ..Default::default()
            },
        }
    }

    /// The shading groups of pixel (x, y) whose samples show triangles `ids` (contract step
    /// 8): per group its triangle, where it is shaded, its number of samples and its first
    /// sample.  Uncovered samples belong to no group.
    fn groups(&self, x: u32, y: u32, ids: &[u32]) -> Vec<Group> {
        let n = ids.len();
        let centre = (x as f64 + 0.5, y as f64 + 0.5);
        if n == 1 {
            return (ids[0] != NO_TRIANGLE)
                .then_some(Group {
                    t: ids[0],
                    at: centre,
                    count: 1,
                    first: 0,
                })
                .into_iter()
                .collect();
        }
        let mut groups = Vec::new();
        let mut done = vec![false; n];
        for s in 0..n {
            let t = ids[s];
            if done[s] || t == NO_TRIANGLE {
                continue;
            }
            if self.per_sample {
                let at = self.pattern.image_point(s, x, y);
                groups.push(Group {
                    t,
                    at,
                    count: 1,
                    first: s,
                });
                continue;
            }
            // With merged surfaces, the first two other triangles among the samples left join
            // t's group when they share a vertex with it.
            let merge = self.merge_surfaces && !self.flat(t);
            let tv = self.setup.tris[t as usize].v;
            let mut others = Vec::with_capacity(2);
            for k in s + 1..n {
                let u = ids[k];
                if !done[k]
                    && u != NO_TRIANGLE
                    && u != t
                    && !others.contains(&u)
                    && others.len() < 2
                {
                    others.push(u);
                }
            }
            let shares = |u: u32| self.setup.tris[u as usize].v.iter().any(|i| tv.contains(i));
            let joining: Vec<u32> = others.into_iter().filter(|&u| merge && shares(u)).collect();
            let joins = |u: u32| u == t || joining.contains(&u);
            let mut count = 0;
            let mut at = (0.0, 0.0);
            for k in s..n {
                if !done[k] && joins(ids[k]) {
                    done[k] = true;
                    count += 1;
                    let p = self.pattern.image_point(k, x, y);
                    at = (at.0 + p.0, at.1 + p.1);
                }
            }
            let at = if count == n {
                centre
            } else {
                (at.0 / count as f64, at.1 / count as f64)
            };
            groups.push(Group {
                t,
                at,
                count,
                first: s,
            });
        }
        groups
    }

    /// The colour of pixel (x, y) whose samples show triangles `ids` (seen from the sides
    /// `back`), and the number of points shaded for it (contract step 8): each of its
    /// [`Reference::groups`] shaded once; the mean of the samples' colours, uncovered samples
    /// taking the background.
    fn resolve(&self, x: u32, y: u32, ids: &[u32], back: &[bool]) -> ([f64; 3], u64) {
        let n = ids.len();
        let groups = self.groups(x, y, ids);
        let uncovered = n - groups.iter().map(|g| g.count).sum::<usize>();
        let mut sum = self.background_rgb.map(|c| c * uncovered as f64);
        for g in &groups {
            // fill::run cast the rays of these samples successfully, so the hits exist; the
            // fallback to black only keeps the function total.
            let c = self
                .shade_point(g.t, g.at, back[g.first])
                .unwrap_or([0.0; 3]);
            for k in 0..3 {
                sum[k] += c[k] * g.count as f64;
            }
        }
        // Dividing by 1 is exact: one sample keeps its colour bit for bit.
        (sum.map(|c| c / n as f64), groups.len() as u64)
    }

    /// Whether the shading of `triangle` at pixel (x, y) makes a shadow lookup that is a near
    /// tie: a depth comparison within `SHADOW_TIE_DEPTH` of the map's depth, or a
    /// texel coordinate within `SHADOW_TIE_TEXEL` of a texel boundary, where the
    /// GPU's f32 lookup may decide otherwise (like a depth tie in visibility).  Texture maps
    /// that perturb the normal are not applied here.
    pub fn shadow_tie_at(&self, triangle: u32, x: u32, y: u32) -> bool {
        self.lighting_has_shadows()
            && self.shadow_tie_point(triangle, x, y, (x as f64 + 0.5, y as f64 + 0.5))
    }

    /// [`Reference::shadow_tie_at`] for a pixel whose samples show triangles `ids` (one per
    /// sample of this reference's pattern): whether the shading of any of its groups, at the
    /// point where it is shaded, makes a shadow lookup that is a near tie.
    pub fn shadow_tie_in_pixel(&self, x: u32, y: u32, ids: &[u32]) -> bool {
        if !self.lighting_has_shadows() || ids.len() != self.pattern.len() {
            return false;
        }
        self.groups(x, y, ids)
            .iter()
            .any(|g| self.shadow_tie_point(g.t, x, y, g.at))
    }

    /// Whether `triangle`, shaded at the image point `at` of pixel (x, y) (whose covering
    /// fan piece gives the side), makes a shadow lookup that is a near tie.
    fn shadow_tie_point(&self, triangle: u32, x: u32, y: u32, at: (f64, f64)) -> bool {
        let Some(back) = self.back_at(triangle, x, y) else {
            return false;
        };
        let p = self.world(triangle);
        let Some(hit) = self.rays.cast_at(&p, at.0, at.1) else {
            return false;
        };
        let surface = &self.surfaces[self.setup.tris[triangle as usize].material];
        shade::shading_points(surface, &p, &self.normals(triangle), hit.bary, back)
            .into_iter()
            .any(|(pos, n)| shade::shadow_tie(&self.lighting, pos, n))
    }

    fn lighting_has_shadows(&self) -> bool {
        self.lighting.has_shadows()
    }
}

/// The reference's illumination equation on its own, for points that are not pixels of a
/// rendered triangle (the benchmark's analytic sphere).
pub struct Illumination {
    lighting: shade::Lighting,
}

impl Illumination {
    /// The lights, ambient intensity and eye of `scene`.
    pub fn new(scene: &Scene) -> Self {
        Illumination {
            lighting: shade::Lighting::new(scene),
        }
    }

    /// The equation at world point `p` with unit normal `n` for `material`, per channel,
    /// clamped to [0, 1].
    pub fn at(
        &self,
        material: &crate::scene::Material,
        p: glam::DVec3,
        n: glam::DVec3,
    ) -> [f64; 3] {
        shade::illuminate(&self.lighting, &shade::Surface::from(material), p, n)
    }
}

/// Renders `scene` at `width` x `height` with the reference.
pub fn render(scene: &Scene, width: u32, height: u32) -> Result<Frame> {
    Ok(Reference::new(scene, width, height)?.render())
}

#[cfg(test)]
mod tests;
