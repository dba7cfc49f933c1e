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

mod bvh;
mod fill;
mod setup;
mod shade;
mod shadows;
mod texture;
mod vertex;
mod wire;

use crate::abi::{MAX_VIEWPORT, NO_TRIANGLE};
use crate::raster::{check_resolution, to_unorm8};
use crate::scene::Scene;
use crate::{Frame, FrameStats, Result};
use glam::{DVec2, DVec3};
use image::{Rgba, RgbaImage};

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
    /// Validates `scene` and the resolution, then runs the vertex and setup stages.
    pub fn new(scene: &Scene, width: u32, height: u32) -> Result<Self> {
        scene.validate()?;
        check_resolution(width, height, MAX_VIEWPORT)?;
        let vertices = vertex::run(scene, width, height);
        let setup = setup::run(scene, &vertices, width, height);
        let bg = scene.background.to_array().map(|c| to_unorm8(c as f64));
        Ok(Reference {
            width,
            height,
            triangles_in: scene.triangle_count() as u64,
            background: Rgba(bg),
            rays: fill::Rays::new(scene, width, height),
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
        let target = fill::Target {
            rays: &self.rays,
            width: w,
            height: h,
            pattern: &self.pattern,
        };
        let vis = fill::run(&self.setup.fans, &|t| self.world(t), &target);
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

    /// Whether the shading of `triangle` at pixel (x, y) makes a shadow lookup that is a near
    /// tie: a depth comparison within [`shadows::SHADOW_TIE_DEPTH`] of the map's depth, or a
    /// texel coordinate within [`shadows::SHADOW_TIE_TEXEL`] of a texel boundary, where the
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

    /// The shadow factor of light `light` at every pixel of `frame` (rendered from this scene)
    /// by this reference's shadow maps, against exact shadows: the shadow ray from the shaded
    /// point to the light tested against every triangle of the scene through a bounding-volume
    /// hierarchy (1 when it reaches the light, else 0).  Only pixels that the light reaches
    /// with N.L > 0 (inside a spot's cone) count, and only Phong or toon surfaces (flat and
    /// Gouraud shade elsewhere than at the pixel).  The exact ray starts a hair (1e-7 of the
    /// scene's size) off the surface along the normal, so that it does not hit the surface
    /// it starts on.
    pub fn shadow_error(&self, frame: &Frame, light: usize) -> ShadowError {
        let tris: Vec<[DVec3; 3]> = (0..self.setup.tris.len() as u32)
            .map(|t| self.world(t))
            .collect();
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in tris.iter().flatten() {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let hair = 1e-7 * (hi - lo).length().max(1e-12);
        let bvh = bvh::Bvh::new(tris);
        let mut e = ShadowError::default();
        let mut sq = 0.0;
        for (i, &t) in frame.triangle.iter().enumerate() {
            if t == NO_TRIANGLE
                || t as usize >= self.setup.tris.len()
                || light >= self.lighting.len()
            {
                continue;
            }
            let (x, y) = (i as u32 % self.width, i as u32 / self.width);
            let surface = &self.surfaces[self.setup.tris[t as usize].material];
            if !matches!(
                surface.shading,
                crate::scene::Shading::Phong | crate::scene::Shading::Toon { .. }
            ) {
                continue;
            }
            let (Some(back), p) = (self.back_at(t, x, y), self.world(t)) else {
                continue;
            };
            let Some(hit) = self.rays.cast(&p, x, y) else {
                continue;
            };
            let [(pos, n)] =
                shade::shading_points(surface, &p, &self.normals(t), hit.bary, back)[..]
            else {
                continue;
            };
            let Some(to) = self.lighting.towards(light, pos) else {
                continue;
            };
            if n.dot(to.l) <= 0.0 {
                continue;
            }
            let map = self.lighting.shadow_factor(light, pos, n, &to);
            let origin = pos + n * hair;
            let far = if to.distance.is_finite() {
                to.distance * (1.0 - 1e-9)
            } else {
                f64::INFINITY
            };
            let exact = if bvh.occluded(origin, to.l, 0.0, far) {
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

    /// The pixels of `frame` (rendered from this scene) whose mip level the trilinear or
    /// anisotropic filter could choose differently in f32: a textured pixel counts when, for
    /// one of its maps, λ lies within 1e-3 of an integer inside the pyramid, so that floor(λ)
    /// flips under a relative error of the derivatives far above f32 rounding.  Trilinear
    /// blending is continuous across levels, so such pixels differ only slightly.
    pub fn mip_level_boundary_pixels(&self, frame: &Frame) -> u64 {
        use crate::scene::texture::MapKind;
        let mut count = 0;
        for (i, &t) in frame.triangle.iter().enumerate() {
            if t == NO_TRIANGLE || t as usize >= self.setup.tris.len() {
                continue;
            }
            let pixel = i as u32 / frame.samples.max(1);
            let (x, y) = (pixel % self.width, pixel / self.width);
            let material = self.setup.tris[t as usize].material;
            let (Some(maps), Some(uv)) = (&self.maps[material], self.tri_uvs(t)) else {
                continue;
            };
            let p = self.world(t);
            let Some(hit) = self.rays.cast(&p, x, y) else {
                continue;
            };
            let tc = texture::TexCoords::at(
                &self.rays,
                &p,
                &uv,
                hit.bary,
                x as f64 + 0.5,
                y as f64 + 0.5,
            );
            let near_boundary = MapKind::ALL.iter().any(|&k| {
                maps.lod(k, self.filter, &tc).is_some_and(|(lod, top)| {
                    lod > -1e-3 && lod < top + 1e-3 && (lod - lod.round()).abs() < 1e-3
                })
            });
            count += u64::from(near_boundary);
        }
        count
    }

    /// Whether pixel (x, y) shows the back of `triangle` (see [`Reference::shade_at`]);
    /// `None` if the id is out of range.
    fn back_at(&self, triangle: u32, x: u32, y: u32) -> Option<bool> {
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
            crate::scene::Shading::Flat => shade::face_normal(&p),
            _ => {
                let hit = self.rays.cast(&p, x, y)?;
                shade::interpolated_normal(&p, &self.normals(triangle), hit.bary)
            }
        };
        Some(if back { -n } else { n })
    }
}

/// A shadow map's shadow factor against exact ray-cast shadows ([`Reference::shadow_error`]).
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
mod tests {
    use super::*;
    use crate::scene::{Camera, Light, Material, Mesh};
    use glam::{Mat4, Vec3};

    /// A camera on the +z axis looking at the origin with a 90 degree field of view: at the
    /// z = 0 plane one world unit is `size / 10` pixels.
    fn camera(eye: Vec3, target: Vec3) -> Camera {
        Camera {
            eye,
            target,
            up: Vec3::Y,
            fov_y: 90f32.to_radians(),
            near: 0.1,
            far: 100.0,
        }
    }

    fn material(two_sided: bool) -> Material {
        Material {
            two_sided,
            ..Material::default()
        }
    }

    /// A mesh of independent triangles, all with the same normal.
    fn mesh(tris: &[[Vec3; 3]], normal: Vec3) -> Mesh {
        let positions: Vec<Vec3> = tris.iter().flatten().copied().collect();
        Mesh {
            normals: vec![normal; positions.len()],
            triangles: (0..tris.len() as u32)
                .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
                .collect(),
            positions,
            polygon_edges: Vec::new(),
            uvs: Vec::new(),
        }
    }

    /// Points (x, y) of the z = 0 plane, at which the camera of [`scene`] looks.
    fn in_plane<const N: usize>(xy: [(f32, f32); N]) -> [Vec3; N] {
        xy.map(|(x, y)| Vec3::new(x, y, 0.0))
    }

    /// The triangle (-h, -h), (h, -h), (0, h) in the z = 0 plane, wound to face +z.
    fn upright(h: f32) -> [Vec3; 3] {
        in_plane([(-h, -h), (h, -h), (0.0, h)])
    }

    /// A scene with one object made of `tris`, front side towards +z, one light at the eye.
    fn scene(tris: &[[Vec3; 3]], two_sided: bool) -> Scene {
        let mut s = Scene::new(camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO));
        let m = s.add_material(material(two_sided));
        s.add_object(mesh(tris, Vec3::Z), Mat4::IDENTITY, m);
        s.lights.push(Light::point(
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::ONE,
            Vec3::new(1.0, 0.0, 0.0),
        ));
        s
    }

    fn drawn(f: &Frame) -> usize {
        f.triangle.iter().filter(|&&t| t != NO_TRIANGLE).count()
    }

    /// Depth z/w of a point at view distance d.
    fn depth_at_distance(cam: &Camera, d: f64) -> f64 {
        let (n, fa) = (cam.near as f64, cam.far as f64);
        fa * (d - n) / (d * (fa - n))
    }

    #[test]
    fn single_triangle_covers_its_area() {
        let t = in_plane([(-2.0, -2.0), (3.0, -1.0), (0.0, 2.5)]);
        let s = scene(&[t], false);
        let f = render(&s, 64, 64).unwrap();
        // World area 10.25 at 6.4 pixels per unit.
        let expect = 10.25 * 6.4 * 6.4;
        let n = drawn(&f) as f64;
        assert!((n - expect).abs() < 0.05 * expect, "{n} vs {expect}");
        assert_eq!(f.stats.triangles_in, 1);
        assert_eq!(f.stats.triangles_drawn, 1);
        assert_eq!((f.stats.bin_entries, f.stats.stage_ms.clone()), (0, None));
        let bg = s.background.to_array().map(|c| to_unorm8(c as f64));
        let d = depth_at_distance(&s.camera, 5.0);
        for (i, &id) in f.triangle.iter().enumerate() {
            let px = f.color.as_raw()[4 * i..4 * i + 4].to_vec();
            if id == NO_TRIANGLE {
                assert_eq!(f.depth[i], f32::INFINITY);
                assert_eq!(px, bg);
            } else {
                assert_eq!(id, 0);
                assert!((f.depth[i] as f64 - d).abs() < 1e-6);
                assert_ne!(px, bg);
                assert_eq!(px[3], 255);
            }
        }
    }

    #[test]
    fn quad_halves_cover_the_same_pixels_in_either_split() {
        // A quad split along either diagonal (and in the other vertex order) must cover the
        // same pixels: its outer edges are the same snapped segments, and each pixel on the
        // diagonal goes to exactly one half (counted per pixel in fill.rs's tests).
        let q = in_plane([(-3.1, -2.3), (2.7, -3.0), (3.3, 2.9), (-2.2, 3.4)]);
        // (triangles, two-sided): the last two are wound clockwise, i.e. back faces, and
        // need a two-sided material to be drawn at all.
        let splits = [
            ([[q[0], q[1], q[2]], [q[0], q[2], q[3]]], false),
            ([[q[1], q[2], q[3]], [q[1], q[3], q[0]]], false),
            ([[q[3], q[0], q[2]], [q[2], q[0], q[1]]], false),
            ([[q[0], q[2], q[1]], [q[0], q[3], q[2]]], true),
            ([[q[3], q[2], q[1]], [q[1], q[0], q[3]]], true),
        ];
        let masks: Vec<Vec<bool>> = splits
            .iter()
            .map(|(split, two_sided)| {
                let f = render(&scene(split, *two_sided), 64, 64).unwrap();
                assert!(f.triangle.iter().all(|&t| t <= 1 || t == NO_TRIANGLE));
                assert!(f.triangle.contains(&0) && f.triangle.contains(&1));
                f.triangle.iter().map(|&t| t != NO_TRIANGLE).collect()
            })
            .collect();
        for m in &masks[1..] {
            assert_eq!(&masks[0], m);
        }
        // Shoelace area of the quad, in pixels.
        let area: f32 = (0..4)
            .map(|i| q[i].x * q[(i + 1) % 4].y - q[i].y * q[(i + 1) % 4].x)
            .sum();
        let expect = (area.abs() / 2.0 * 6.4 * 6.4) as f64;
        let n = masks[0].iter().filter(|&&b| b).count() as f64;
        assert!((n - expect).abs() < 0.03 * expect, "{n} vs {expect}");
    }

    #[test]
    fn back_faces_are_culled_only_for_one_sided_materials() {
        let front = upright(2.0);
        let back = [front[0], front[2], front[1]];
        let one = render(&scene(&[back], false), 32, 32).unwrap();
        assert_eq!(drawn(&one), 0);
        assert_eq!(one.stats.triangles_drawn, 0);

        // Two-sided: drawn, and lit with the negated normal.  The back triangle's own normal
        // points away from the camera (-z); negated it faces the light at the eye, so the
        // image equals that of the front triangle with normal +z.
        let mut s = scene(&[back], true);
        std::sync::Arc::make_mut(&mut s.objects[0].mesh).normals = vec![-Vec3::Z; 3];
        let two = render(&s, 32, 32).unwrap();
        let reference = render(&scene(&[front], true), 32, 32).unwrap();
        assert!(drawn(&two) > 50);
        assert_eq!(two.stats.triangles_drawn, 1);
        assert_eq!(two.triangle, reference.triangle);
        assert_eq!(two.color, reference.color);
        // Diffuse light did reach it: brighter than ambient alone (0.2 * 0.2 -> 10).
        let i = two.triangle.iter().position(|&t| t == 0).unwrap();
        assert!(two.color.as_raw()[4 * i] > 100);
    }

    #[test]
    fn triangle_crossing_the_near_plane_covers_the_lower_half() {
        // A ground triangle at y = -1 reaching from far behind the camera to far ahead of it:
        // clipped by the near plane, the guard band and the far plane, it must cover exactly
        // the rows below the horizon (the middle of the image).
        let mut s = Scene::new(camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0)));
        let m = s.add_material(material(false));
        let t = [
            Vec3::new(-1000.0, -1.0, 1000.0),
            Vec3::new(1000.0, -1.0, 1000.0),
            Vec3::new(0.0, -1.0, -1000.0),
        ];
        s.add_object(mesh(&[t], Vec3::Y), Mat4::IDENTITY, m);
        s.lights
            .push(Light::point(Vec3::new(0.0, 5.0, -5.0), Vec3::ONE, Vec3::X));
        let r = Reference::new(&s, 64, 64).unwrap();
        let f = r.render();
        assert!(f.stats.triangles_drawn >= 1);
        for y in 0..64u32 {
            for x in 0..64u32 {
                let i = (y * 64 + x) as usize;
                if y >= 32 {
                    assert_eq!(f.triangle[i], 0, "pixel ({x},{y})");
                    assert!((0.0..=1.0).contains(&f.depth[i]), "depth {}", f.depth[i]);
                    let c = r.shade_at(0, x, y).unwrap();
                    assert!(c.iter().all(|v| v.is_finite()));
                } else {
                    assert_eq!(f.triangle[i], NO_TRIANGLE, "pixel ({x},{y})");
                }
            }
        }
    }

    #[test]
    fn huge_triangle_is_clipped_to_the_guard_band() {
        // Vertices about 1e5 pixels from the centre, far beyond the 32768-pixel guard band.
        let t = upright(1e5 / 6.4);
        let s = scene(&[t], false);
        let f = render(&s, 64, 64).unwrap();
        assert!(f.stats.triangles_drawn >= 1);
        assert!(f.triangle.iter().all(|&t| t == 0));
        let d = depth_at_distance(&s.camera, 5.0);
        assert!(f.depth.iter().all(|&z| (z as f64 - d).abs() < 1e-6));
    }

    #[test]
    fn equal_depths_go_to_the_smaller_id_and_nearer_wins() {
        let t = upright(2.0);
        let f = render(&scene(&[t, t], false), 32, 32).unwrap();
        assert!(drawn(&f) > 50);
        assert!(f.triangle.iter().all(|&id| id == 0 || id == NO_TRIANGLE));

        // A smaller triangle in front (z = 1) hides part of the first one.
        let near = t.map(|v| v * 0.5 + Vec3::Z);
        let r = Reference::new(&scene(&[t, near], false), 32, 32).unwrap();
        let f = r.render();
        let c = (16 * 32 + 16) as usize;
        assert_eq!(f.triangle[c], 1);
        assert!(f.triangle.contains(&0));
        for (i, &id) in f.triangle.iter().enumerate() {
            if id != NO_TRIANGLE {
                let (x, y) = (i as u32 % 32, i as u32 / 32);
                let d = r.depth_at(id, x, y).unwrap();
                assert_eq!(f.depth[i], d as f32);
                if id == 1 {
                    assert!(r.depth_at(0, x, y).unwrap() > d);
                }
            }
        }
        assert_eq!(r.depth_at(2, 0, 0), None);
        assert_eq!(r.shade_at(2, 0, 0), None);
    }

    #[test]
    fn phong_at_one_pixel_matches_hand_computation() {
        // 3x3 image: the centre pixel's ray is the camera axis, hitting the z = 0 plane at the
        // origin, so P = 0, N = V = +z.
        let big = upright(9.0);
        let mut s = Scene::new(camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO));
        s.ambient = Vec3::splat(0.2);
        let m = s.add_material(Material::new(
            "test",
            Vec3::new(0.1, 0.2, 0.4),
            Vec3::splat(0.6),
            Vec3::splat(0.25),
            2.0,
        ));
        s.add_object(mesh(&[big], Vec3::Z), Mat4::IDENTITY, m);
        // L = (0, 0.6, 0.8), d = 5, f_att = 1 / (1 + 0.04 * 25) = 0.5, N.L = 0.8,
        // R = (0, -0.6, 0.8), R.V = 0.8, (R.V)^2 = 0.64.
        s.lights.push(Light::point(
            Vec3::new(0.0, 3.0, 4.0),
            Vec3::ONE,
            Vec3::new(1.0, 0.0, 0.04),
        ));
        // Behind the surface: contributes nothing.
        s.lights
            .push(Light::point(Vec3::new(0.0, 0.0, -3.0), Vec3::ONE, Vec3::X));
        // I = 0.2 k_a + 0.5 (0.6 * 0.8 + 0.25 * 0.64) = 0.2 k_a + 0.32
        let expect = [0.02 + 0.32, 0.04 + 0.32, 0.08 + 0.32];
        let r = Reference::new(&s, 3, 3).unwrap();
        let got = r.shade_at(0, 1, 1).unwrap();
        for k in 0..3 {
            assert!((got[k] - expect[k]).abs() < 1e-6, "{got:?} vs {expect:?}");
        }
        let f = r.render();
        assert_eq!(f.color.get_pixel(1, 1).0, [87, 92, 102, 255]);
    }

    #[test]
    fn shading_guards_degenerate_inputs() {
        let lighting = shade::Lighting::new(&{
            let mut s = Scene::new(camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO));
            s.ambient = Vec3::ZERO;
            // Exactly at the shaded point (the origin): skipped.
            s.lights.push(Light::point(Vec3::ZERO, Vec3::ONE, Vec3::X));
            // Straight above, with n = 0 a full specular term: 1 * (0.5 * 1 + 0.5 * 1) = 1.
            s.lights.push(Light::point(
                Vec3::new(0.0, 0.0, 1.0),
                Vec3::splat(0.25),
                Vec3::X,
            ));
            s
        });
        let surface = shade::Surface {
            ka: DVec3::ONE,
            kd: DVec3::splat(0.5),
            ks: DVec3::splat(0.5),
            n: 0.0,
            shading: crate::scene::Shading::Phong,
            blinn: false,
        };
        let p = [
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let bary = [0.25, 0.25, 0.5];
        // Normals that cancel at this point: the face normal (+z) stands in.
        let n = [DVec3::Z, DVec3::Z, -DVec3::Z];
        assert_eq!(
            shade::shade(&lighting, &surface, &p, &n, bary, false),
            [0.25; 3]
        );
        // Seen from the back, N = -z faces away from both lights: black.
        assert_eq!(
            shade::shade(&lighting, &surface, &p, &n, bary, true),
            [0.0; 3]
        );
    }

    #[test]
    fn bands_do_not_change_the_result() {
        // Overlapping, intersecting and duplicated triangles at an odd size.
        let t = [
            Vec3::new(-3.0, -2.0, 0.0),
            Vec3::new(2.5, -2.5, 1.0),
            Vec3::new(0.5, 3.0, -1.0),
        ];
        let u = [
            Vec3::new(-2.0, 2.0, 0.5),
            Vec3::new(-1.0, -3.0, -0.5),
            Vec3::new(3.0, 0.5, 0.0),
        ];
        let r = Reference::new(&scene(&[t, u, t], true), 37, 23).unwrap();
        let world = |t| r.world(t);
        for samples in [1, 4] {
            let pattern = fill::Pattern::new(samples);
            let target = fill::Target {
                rays: &r.rays,
                width: 37,
                height: 23,
                pattern: &pattern,
            };
            let one = fill::run_banded(&r.setup.fans, &world, &target, 1);
            assert!(one.tri.contains(&0) && one.tri.contains(&1) && !one.tri.contains(&2));
            for n in [2, 3, 7, 23, 40] {
                assert_eq!(one, fill::run_banded(&r.setup.fans, &world, &target, n));
            }
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let t = upright(2.0);
        let s = scene(&[t], false);
        assert!(Reference::new(&s, 0, 10).is_err());
        assert!(Reference::new(&s, 10, MAX_VIEWPORT + 1).is_err());
        let mut bad = s.clone();
        bad.objects[0].material = 5;
        assert!(render(&bad, 10, 10).is_err());
    }
}
