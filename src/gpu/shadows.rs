//! Shadow maps on the compute path: each casting light's views ([`crate::scene::shadow`]) are
//! rendered by the renderer's own vertex, setup, binning and fill stages, depth only (the
//! visibility pass of a chunked frame: no shade), at the map's size; the nearest depth of each
//! texel is read back and uploaded with the views for shade's lookup (shaders/shadow.glsl).
//!
//! A light's maps are kept, and reused by later frames, while the light's views (its position,
//! direction, the map size and the scene's bounds they are fitted to) and the casting geometry
//! (every object's mesh, by identity, and transform) are unchanged; a frame then renders no
//! shadow pass.  A view whose frustum misses the scene's bounds (a cube face looking away from
//! everything) is not rendered: its map is empty.

use super::{GpuRenderer, Pass};
use crate::abi::*;
use crate::frame::FrameStats;
use crate::scene::shadow::{depth_scene, light_views, ShadowView};
use crate::scene::Scene;
use crate::{raster, Error, Result};
use gpu_allocator::MemoryLocation;

/// What a light's maps depend on.
#[derive(Clone, Debug, PartialEq)]
struct LightKey {
    views: Vec<([f32; 16], bool)>,
    size: u32,
    /// Every object's mesh (by address) and transform.
    casters: Vec<(usize, [f32; 16])>,
}

/// A light's rendered maps: the texels of its views, one after another.
struct LightMaps {
    key: LightKey,
    views: Vec<ShadowView>,
    texels: Vec<f32>,
}

/// The maps kept between frames, per light.
#[derive(Default)]
pub(super) struct ShadowCache {
    lights: Vec<Option<LightMaps>>,
    /// Whether the device buffers hold exactly `lights`.
    uploaded: bool,
}

/// What the frame's uniforms and lights need from the shadow maps.
pub(super) struct ShadowFrame {
    /// Per light: its first view in shadow_views[], or NO_SHADOW.
    pub(super) first_view: Vec<u32>,
    /// FrameUniforms.shadow.
    pub(super) uniforms: [f32; 4],
}

impl GpuRenderer {
    /// Brings the shadow maps of `scene` up to date, rendering those whose light or casters
    /// changed, and uploads them; returns what the frame's uniforms need.  Without casting
    /// lights the bindings hold placeholders.
    pub(super) fn sync_shadows(&mut self, scene: &Scene) -> Result<ShadowFrame> {
        let s = &scene.shadows;
        let uniforms = [s.bias, s.normal_offset, s.radius() as f32, 0.0];
        let casters: Vec<(usize, [f32; 16])> = scene
            .objects
            .iter()
            .map(|o| {
                (
                    std::sync::Arc::as_ptr(&o.mesh) as usize,
                    o.transform.to_cols_array(),
                )
            })
            .collect();
        // The depth passes below bind every buffer: the shadow bindings need placeholders.
        let up = MemoryLocation::CpuToGpu;
        let views_bytes = (MAX_SHADOW_VIEWS as usize * size_of::<ShadowViewGpu>()) as u64;
        if self.buffers[BIND_SHADOW_VIEWS as usize].is_none() {
            self.ensure(BIND_SHADOW_VIEWS, "shadow views", views_bytes, up)?;
            self.ensure(BIND_SHADOW_MAPS, "shadow maps", 16, up)?;
        }
        let mut cache = std::mem::take(&mut self.shadow_cache);
        cache.lights.resize_with(scene.lights.len(), || None);
        cache.lights.truncate(scene.lights.len());
        self.last_shadow_passes = 0;
        for light in 0..scene.lights.len() {
            let views = light_views(scene, light);
            if views.is_empty() {
                if cache.lights[light].take().is_some() {
                    cache.uploaded = false;
                }
                continue;
            }
            let key = LightKey {
                views: views
                    .iter()
                    .map(|v| (v.view_proj.to_cols_array(), v.empty))
                    .collect(),
                size: s.map_size,
                casters: casters.clone(),
            };
            let reuse = self.skips.shadow_cache
                && cache.lights[light].as_ref().is_some_and(|m| m.key == key);
            if reuse {
                continue;
            }
            let n = s.map_size as usize * s.map_size as usize;
            let mut texels = Vec::with_capacity(n * views.len());
            for v in &views {
                if v.empty && self.skips.shadow_faces {
                    texels.resize(texels.len() + n, f32::INFINITY);
                } else {
                    texels.extend(self.render_depth(&depth_scene(scene, v), s.map_size)?);
                    self.last_shadow_passes += 1;
                }
            }
            cache.lights[light] = Some(LightMaps { key, views, texels });
            cache.uploaded = false;
        }
        let result = self.upload_shadows(&mut cache, uniforms);
        self.shadow_cache = cache;
        result
    }

    /// Writes the cached maps and their views to the shadow bindings (unless they hold them).
    fn upload_shadows(
        &mut self,
        cache: &mut ShadowCache,
        uniforms: [f32; 4],
    ) -> Result<ShadowFrame> {
        let mut first_view = Vec::with_capacity(cache.lights.len());
        let mut views = Vec::new();
        let mut texels = 0usize;
        for maps in &cache.lights {
            let Some(m) = maps else {
                first_view.push(NO_SHADOW);
                continue;
            };
            first_view.push(views.len() as u32);
            let size = m.key.size;
            for v in &m.views {
                views.push(ShadowViewGpu {
                    view_proj: v.view_proj.to_cols_array_2d(),
                    texel: [
                        v.texel,
                        if v.ortho { 0.0 } else { 1.0 },
                        // A and B of the perspective clip z = A z_view + B (shadow.glsl).
                        v.camera.far / (v.camera.near - v.camera.far),
                        v.camera.near * v.camera.far / (v.camera.near - v.camera.far),
                    ],
                    first: texels as u32,
                    size,
                    ..Default::default()
                });
                texels += size as usize * size as usize;
            }
        }
        // Slot j names the j-th casting light (see ShadowViewGpu.caster).
        let casters: Vec<u32> = (0..first_view.len() as u32)
            .filter(|&l| first_view[l as usize] != NO_SHADOW)
            .collect();
        for (j, &l) in casters.iter().enumerate() {
            if j < views.len() {
                views[j].caster = l;
            }
        }
        let mut uniforms = uniforms;
        uniforms[3] = casters.len() as f32;
        let bytes = (texels * 4) as u64;
        if bytes > self.binding_range() || texels > u32::MAX as usize {
            return Err(Error::InvalidScene(format!(
                "the shadow maps need {} MiB, more than one storage buffer binding of {} MiB \
                 allows; use a smaller map_size or fewer casting lights",
                bytes >> 20,
                self.binding_range() >> 20
            )));
        }
        let up = MemoryLocation::CpuToGpu;
        if views.len() > MAX_SHADOW_VIEWS as usize {
            return Err(Error::InvalidScene(format!(
                "{} shadow map views, at most {MAX_SHADOW_VIEWS} are supported",
                views.len()
            )));
        }
        self.ensure(
            BIND_SHADOW_VIEWS,
            "shadow views",
            (MAX_SHADOW_VIEWS as usize * size_of::<ShadowViewGpu>()) as u64,
            up,
        )?;
        self.ensure(BIND_SHADOW_MAPS, "shadow maps", bytes.max(16), up)?;
        if !cache.uploaded {
            self.buf(BIND_SHADOW_VIEWS).write(&views)?;
            let mut offset = 0;
            for m in cache.lights.iter().flatten() {
                self.buf(BIND_SHADOW_MAPS).write_at(offset, &m.texels)?;
                offset += m.texels.len() * 4;
            }
            cache.uploaded = true;
        }
        Ok(ShadowFrame {
            first_view,
            uniforms,
        })
    }

    /// Renders the depth of `scene` (a shadow map's, from [`depth_scene`]) at `size` x `size`
    /// through vertex, setup, binning and fill, and returns the nearest depth z/w of each
    /// texel, row-major, infinity where no triangle covers it.
    fn render_depth(&mut self, scene: &Scene, size: u32) -> Result<Vec<f32>> {
        raster::check_resolution(size, size, self.ctx.info.max_viewport)?;
        let band = self.band_height(size, size, 1);
        let limits = self.plan_memory(scene, size, band)?;
        self.sync_geometry(scene)?;
        let (mut data, chunks) = self.frame_data(scene, size, size, limits);
        self.upload_scene(&data)?;
        self.sync_textures(scene)?;
        let mut depth = Vec::with_capacity(size as usize * size as usize);
        let mut stats = FrameStats::default();
        let mut y0 = 0;
        while y0 < size {
            let rows = band.min(size - y0);
            let (tiles_x, tiles_y) = raster::tile_grid(size, rows);
            data.frame.band_y0 = y0;
            data.frame.band_rows = rows;
            data.frame.tiles_y = tiles_y;
            for (k, chunk) in chunks.iter().enumerate() {
                let c =
                    self.render_chunk(&data, chunk, Pass::Visibility, k == 0, tiles_x * tiles_y)?;
                super::add_counters(&mut stats, &c, Pass::Visibility);
            }
            let pixels = size as usize * rows as usize;
            let keys: &[u64] = bytemuck::try_cast_slice(self.buf(BIND_DEPTH).bytes(pixels * 8)?)
                .map_err(|e| Error::Internal(format!("the depth buffer's mapping: {e}")))?;
            depth.extend(keys.iter().map(|&k| {
                if k as u32 == NO_TRIANGLE {
                    f32::INFINITY
                } else {
                    f32::from_bits((k >> 32) as u32)
                }
            }));
            y0 += rows;
        }
        Ok(depth)
    }
}
