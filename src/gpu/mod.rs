//! The Vulkan compute path: the only module that uses `ash`.
//!
//! [`GpuRenderer`] records one command buffer per frame running the five stages
//! (`shaders/vertex.comp`, `setup.comp`, `binning*.comp`, `fill.comp`, `shade.comp`), with a
//! timestamp after each.  Buffers whose size depends on the scene's output (fan triangles,
//! large triangles, bin entries) are sized from an estimate; the stages count exactly what they
//! need, and when a count exceeds its buffer the renderer grows it and renders again, so no
//! triangle is ever dropped.  A frame whose per-pixel buffers would exceed one storage-buffer
//! binding is rendered in horizontal bands of whole tile rows.
//!
//! [`native::NativeRenderer`] draws the same scene through an ordinary graphics pipeline on the
//! same device: the benchmark's baseline and an external check of coverage.

mod buffer;
mod context;
mod images;
mod memory;
pub mod native;
mod pipeline;
mod recorder;
mod scene_data;
mod shaders;
mod skips;
mod textures;

pub use context::{Context, DeviceInfo, DEVICE_ENV, VALIDATE_ENV};
pub use recorder::TIMEOUT_ENV;
pub use skips::Skips;

use crate::abi::*;
use crate::frame::{Frame, FrameStats, Stage, StageTimes};
use crate::scene::Scene;
use crate::{raster, Error, Result};
use ash::vk;
use buffer::Buffer;
use gpu_allocator::MemoryLocation;
use pipeline::Pipelines;
use recorder::Recorder;
use scene_data::{Capacities, Geometry, Run, SceneData};
use std::sync::Arc;
use std::time::Instant;

/// Timestamps written per frame: before vertex, then after each of the five stages.
const TIMESTAMPS: u32 = Stage::ALL.len() as u32 + 1;

/// Renders scenes with the compute pipeline.  Create it once and render many frames: the
/// pipelines are built once, and buffers are kept while they are large enough.
///
/// ```no_run
/// let scene = fiatlux::scene::Scene::default_scene();
/// let mut gpu = fiatlux::gpu::GpuRenderer::new()?;
/// let frame = gpu.render(&scene, 1920, 1080)?;
/// frame.color.save("frame.png").unwrap();
/// # Ok::<(), fiatlux::Error>(())
/// ```
pub struct GpuRenderer {
    buffers: Vec<Option<Buffer>>,
    /// The pipelines that reach every buffer through bindings: all scenes whose buffers fit
    /// one binding each.
    pipelines: Pipelines,
    /// The variant that reaches the scene's large buffers by device address, created when a
    /// scene first needs it ([`pipeline::ADDRESSED`]).
    addressed: Option<Pipelines>,
    recorder: Recorder,
    ctx: Arc<Context>,
    band_rows: Option<u32>,
    skips: Skips,
    /// The geometry in the vertex, index and edge buffers.
    geometry: Option<Geometry>,
    /// What the texture-coordinate and texel buffers hold.
    textures: Option<textures::TextureData>,
    /// Device buffers created so far.
    allocations: u64,
    /// Device memory a frame may use, if lower than the device's (for tests).
    memory_budget: Option<u64>,
    /// Whether the last frame ran the addressed variant of the pipelines.
    last_addressed: bool,
    /// A buffer was replaced since the descriptor set of the bound [0] or addressed [1]
    /// variant was last written.
    descriptors_dirty: [bool; 2],
}

impl GpuRenderer {
    /// Creates the Vulkan context (see [`Context::new`]) and the pipelines.
    pub fn new() -> Result<Self> {
        Self::with_context(Arc::new(Context::new()?))
    }

    /// Creates a renderer on an existing context.
    pub fn with_context(ctx: Arc<Context>) -> Result<Self> {
        let pipelines = Pipelines::new(&ctx, false)?;
        let recorder = Recorder::new(&ctx, TIMESTAMPS)?;
        ctx.check_validation()?;
        Ok(GpuRenderer {
            buffers: (0..BINDING_COUNT).map(|_| None).collect(),
            pipelines,
            addressed: None,
            recorder,
            ctx,
            band_rows: None,
            skips: Skips::DEFAULT,
            geometry: None,
            textures: None,
            allocations: 0,
            memory_budget: None,
            last_addressed: false,
            descriptors_dirty: [true; 2],
        })
    }

    /// Renders frames in horizontal bands of at most `rows` rows (rounded down to whole tile
    /// rows), as frames too large for one storage-buffer binding are; `None`: only when needed.
    /// Banding changes no pixel; it exists so that this can be tested at small sizes.
    #[doc(hidden)]
    pub fn set_band_rows(&mut self, rows: Option<u32>) {
        self.band_rows = rows;
    }

    /// Chooses which skips are on ([`Skips::DEFAULT`] unless set).  Skips change no pixel, only
    /// the time; turning them off exists for the benchmark's ablation.
    ///
    /// ```no_run
    /// use fiatlux::gpu::{GpuRenderer, Skips};
    /// let scene = fiatlux::scene::Scene::default_scene();
    /// let mut gpu = GpuRenderer::new()?;
    /// let fast = gpu.render(&scene, 320, 180)?;
    /// gpu.set_skips(Skips::NONE); // every skip off: slower, the same image
    /// let slow = gpu.render(&scene, 320, 180)?;
    /// assert_eq!(fast.color.as_raw(), slow.color.as_raw());
    /// # Ok::<(), fiatlux::Error>(())
    /// ```
    pub fn set_skips(&mut self, skips: Skips) {
        self.skips = skips;
    }

    /// The skips in use.
    pub fn skips(&self) -> Skips {
        self.skips
    }

    /// Lowers the device memory a frame may use below the device's own (`None`: the device's
    /// largest device-local heap), so that refusals can be tested without filling a device.
    #[doc(hidden)]
    pub fn set_memory_budget(&mut self, bytes: Option<u64>) {
        self.memory_budget = bytes;
    }

    /// Whether the last frame reached the scene's large buffers by device address (some buffer
    /// exceeded one binding) rather than through bindings.
    #[doc(hidden)]
    pub fn last_frame_addressed(&self) -> bool {
        self.last_addressed
    }

    /// Device buffers this renderer has created so far.  A frame like the previous one (same
    /// meshes, resolution and no more triangles, lights or bin entries) creates none: buffers
    /// are kept while they are large enough.
    #[doc(hidden)]
    pub fn device_allocations(&self) -> u64 {
        self.allocations
    }

    /// The device in use.
    pub fn device(&self) -> &DeviceInfo {
        &self.ctx.info
    }

    /// Runs every pipeline once on a tiny scene and returns the wall time in milliseconds.
    /// On lavapipe, shaders are compiled at their first dispatch; call this before timing
    /// frames so that compile time is reported on its own.
    pub fn warm_up(&mut self) -> Result<f64> {
        let t = Instant::now();
        let scene = Scene::default_scene();
        self.render(&scene, 64, 48)?;
        Ok(t.elapsed().as_secs_f64() * 1e3)
    }

    /// Renders one frame.
    pub fn render(&mut self, scene: &Scene, width: u32, height: u32) -> Result<Frame> {
        scene.validate()?;
        raster::check_resolution(width, height, self.ctx.info.max_viewport)?;
        let band = self.band_height(width, height);
        self.check_memory(scene, width, band)?;
        self.sync_geometry(scene)?;
        let geometry = self
            .geometry
            .as_ref()
            .expect("geometry uploaded by sync_geometry");
        let mut data = SceneData::new(scene, geometry, self.skips, width, height);
        self.upload_scene(&data)?;
        self.sync_textures(scene)?;
        let pixels = width as usize * height as usize;
        let mut out = Frame {
            color: image::RgbaImage::new(0, 0),
            depth: Vec::with_capacity(pixels),
            triangle: Vec::with_capacity(pixels),
            stats: FrameStats {
                triangles_in: scene.triangle_count() as u64,
                ..Default::default()
            },
        };
        let mut rgba = Vec::with_capacity(pixels * 4);
        let mut y0 = 0;
        while y0 < height {
            let rows = band.min(height - y0);
            let (tiles_x, tiles_y) = raster::tile_grid(width, rows);
            data.frame.band_y0 = y0;
            data.frame.band_rows = rows;
            data.frame.tiles_y = tiles_y;
            let counters = self.render_band(&data, tiles_x * tiles_y)?;
            self.read_band(
                &mut out,
                &mut rgba,
                width as usize * rows as usize,
                &counters,
            )?;
            // Objects culled whole count as frustum-culled, band by band like the others.
            out.stats.culled_frustum += data.culled_triangles;
            y0 += rows;
        }
        out.stats.meshes_culled = data.culled_objects;
        out.stats.device_bytes = self.buffers.iter().flatten().map(|b| b.size).sum();
        out.color = image::RgbaImage::from_raw(width, height, rgba).ok_or_else(|| {
            Error::Internal("the colour buffer read back has the wrong size".into())
        })?;
        Ok(out)
    }

    /// Rows per band.  The depth/id buffer (8 bytes a pixel) is the largest per-pixel buffer; a
    /// frame whose buffer would not fit one storage-buffer binding is rendered in horizontal
    /// bands of whole tile rows, each a full pass over the scene.  Snapping and planes use the
    /// whole image's coordinates, so banding changes no pixel.
    fn band_height(&self, width: u32, height: u32) -> u32 {
        let max_pixels = self.ctx.info.max_storage_buffer_range / 8;
        let mut rows_fit = (max_pixels / width as u64).min(height as u64) as u32;
        if let Some(rows) = self.band_rows {
            rows_fit = rows_fit.min(rows);
        }
        if rows_fit >= height {
            height
        } else {
            (rows_fit / TILE_SIZE * TILE_SIZE).max(TILE_SIZE)
        }
    }

    /// Refuses, before any allocation, a scene whose buffers cannot fit the device: one buffer
    /// larger than the largest allocation, or all of them together larger than the device's
    /// memory (or the budget of [`GpuRenderer::set_memory_budget`]).  The buffers are those of
    /// the first pass over a band (`width` x `rows`); a pass that needs more (bins grown after
    /// counting) can still fail later, with [`Error::Memory`].
    fn check_memory(&self, scene: &Scene, width: u32, rows: u32) -> Result<()> {
        let (v, t) = (scene.vertex_count() as u64, scene.triangle_count() as u64);
        let (tiles_x, tiles_y) = raster::tile_grid(width, rows);
        let frame = FrameUniforms {
            width,
            band_rows: rows,
            tiles_x,
            tiles_y,
            vertex_count: v.min(u32::MAX as u64) as u32,
            triangle_count: t.min(u32::MAX as u64) as u32,
            ..Default::default()
        };
        let caps = Capacities::estimate(frame.triangle_count, tiles_x * tiles_y);
        let geometry = [
            ("vertices", v.saturating_mul(size_of::<VertexIn>() as u64)),
            ("indices", t.saturating_mul(12)),
            ("polygon edges", t.saturating_mul(4)),
            ("texture coordinates", textures::uv_bytes(scene)),
            ("texels", textures::texel_bytes(scene)),
        ];
        let buffers = geometry.into_iter().chain(
            frame_buffers(&frame, caps)
                .into_iter()
                .map(|(_, name, size, _)| (name, size)),
        );
        let mut total = 0u64;
        let max = self.ctx.info.max_allocation;
        for (name, size) in buffers {
            if size > max {
                return Err(Error::InvalidScene(format!(
                    "buffer {name} would need {} MiB, more than the device's largest allocation \
                     of {} MiB ({t} triangles, {v} vertices)",
                    size >> 20,
                    max >> 20
                )));
            }
            total = total.saturating_add(size);
        }
        let budget = self.memory_budget.unwrap_or(self.ctx.info.device_memory);
        if total > budget {
            return Err(Error::InvalidScene(format!(
                "the scene needs about {} MiB of device memory ({t} triangles, {v} vertices, \
                 {width}x{rows} pixels a pass), more than the {} MiB the device has",
                total.div_ceil(1 << 20),
                budget >> 20
            )));
        }
        Ok(())
    }

    /// Renders the band set in `data.frame`, growing the counted buffers until nothing
    /// overflows.
    fn render_band(&mut self, data: &SceneData, tiles: u32) -> Result<Counters> {
        let mut caps = Capacities::estimate(data.frame.triangle_count, tiles);
        // Each re-run sizes a buffer from an exact count; a raster overflow hides the true bin
        // count, so up to three runs can be needed.
        for _ in 0..4 {
            let counters = self.run_frame(data, caps)?;
            let needed = Capacities {
                raster: caps.raster.max(counters.raster_count),
                large: caps.large.max(counters.large_count),
                bins: caps.bins.max(counters.bin_total),
            };
            if needed == caps {
                return Ok(counters);
            }
            caps = Capacities {
                raster: needed.raster.saturating_add(needed.raster / 8),
                large: needed.large.saturating_add(needed.large / 8),
                bins: needed.bins.saturating_add(needed.bins / 8),
            };
        }
        Err(Error::InvalidScene(
            "intermediate buffers kept overflowing after growing".into(),
        ))
    }

    fn ensure(
        &mut self,
        binding: u32,
        name: &'static str,
        size: u64,
        location: MemoryLocation,
    ) -> Result<()> {
        let addressed = pipeline::is_addressed(binding);
        let (limit, what) = if addressed {
            (self.ctx.info.max_allocation, "largest allocation")
        } else {
            (
                self.ctx.info.max_storage_buffer_range,
                "storage buffer limit",
            )
        };
        if size > limit {
            return Err(Error::InvalidScene(format!(
                "buffer {name} needs {size} bytes, more than the device's {what} of {limit} \
                 bytes; reduce the triangle count or the resolution"
            )));
        }
        // A buffer is kept while it is large enough, unless it exceeds one binding where the
        // frame needs no more than one: then it would put the frame on the addressed variant
        // (slower on lavapipe) only because an earlier scene was larger.
        let range = self.ctx.info.max_storage_buffer_range;
        let slot = &mut self.buffers[binding as usize];
        if slot
            .as_ref()
            .is_some_and(|b| b.size >= size && (b.size <= range || size > range))
        {
            return Ok(());
        }
        let usage = if pipeline::is_uniform(binding) {
            vk::BufferUsageFlags::UNIFORM_BUFFER
        } else if binding == BIND_COUNTERS {
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::INDIRECT_BUFFER
        } else if addressed {
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS
        } else {
            vk::BufferUsageFlags::STORAGE_BUFFER
        };
        // Drop the old buffer first so its memory can be reused.
        *slot = None;
        *slot = Some(Buffer::new(&self.ctx, name, size, usage, location)?);
        self.allocations += 1;
        self.descriptors_dirty = [true; 2];
        Ok(())
    }

    fn buf(&mut self, binding: u32) -> &mut Buffer {
        self.buffers[binding as usize]
            .as_mut()
            .expect("buffer created by ensure")
    }

    /// Uploads the scene's geometry unless the buffers already hold it.
    fn sync_geometry(&mut self, scene: &Scene) -> Result<()> {
        let cache = self.skips.geometry_cache;
        if cache && self.geometry.as_ref().is_some_and(|g| g.matches(scene)) {
            return Ok(());
        }
        self.geometry = None;
        let (geometry, vertices, indices, edges) = Geometry::build(scene, cache);
        // Device-local buffers, filled by one copy from a staging buffer: a discrete GPU then
        // reads its geometry from its own memory, and the staging memory is freed at once.
        let parts: [&[u8]; 3] = [
            bytemuck::cast_slice(&vertices),
            bytemuck::cast_slice(&indices),
            bytemuck::cast_slice(&edges),
        ];
        let targets = [
            (BIND_VERTICES, "vertices"),
            (BIND_INDICES, "indices"),
            (BIND_EDGES, "polygon edges"),
        ];
        let mut offsets = [0usize; 3];
        let mut total = 0;
        for (k, part) in parts.iter().enumerate() {
            offsets[k] = total;
            // Copy regions start at multiples of 16 bytes (any alignment would do).
            total += part.len().next_multiple_of(16);
        }
        for ((binding, name), part) in targets.iter().zip(&parts) {
            self.ensure(*binding, name, part.len() as u64, MemoryLocation::GpuOnly)?;
        }
        let mut staging = Buffer::new(
            &self.ctx,
            "geometry staging",
            total as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        self.allocations += 1;
        for (part, &offset) in parts.iter().zip(&offsets) {
            staging.write_at(offset, part)?;
        }
        let device = &self.ctx.device;
        let cmd = self.recorder.cmd;
        // SAFETY: the command buffer and fence are idle (every frame waits for its fence); both
        // buffers stay alive until the wait below returns.
        unsafe {
            self.recorder.begin("the geometry upload")?;
            for ((binding, _), (part, &offset)) in targets.iter().zip(parts.iter().zip(&offsets)) {
                if part.is_empty() {
                    continue;
                }
                let region = vk::BufferCopy::default()
                    .src_offset(offset as u64)
                    .dst_offset(0)
                    .size(part.len() as u64);
                let dst = self.buffers[*binding as usize]
                    .as_ref()
                    .expect("ensured")
                    .raw;
                device.cmd_copy_buffer(cmd, staging.raw, dst, &[region]);
            }
            self.ctx.memory_barrier(
                cmd,
                (
                    vk::PipelineStageFlags::TRANSFER,
                    vk::AccessFlags::TRANSFER_WRITE,
                ),
                (
                    vk::PipelineStageFlags::COMPUTE_SHADER,
                    vk::AccessFlags::SHADER_READ,
                ),
            );
            self.recorder.submit("the geometry upload")?;
        }
        drop(staging);
        self.geometry = Some(geometry);
        Ok(())
    }

    /// Uploads the per-frame part of the scene: objects, materials and lights.
    fn upload_scene(&mut self, d: &SceneData) -> Result<()> {
        use std::mem::size_of_val;
        let up = MemoryLocation::CpuToGpu;
        self.ensure(
            BIND_OBJECTS,
            "objects",
            size_of_val(&d.objects[..]) as u64,
            up,
        )?;
        self.ensure(
            BIND_MATERIALS,
            "materials",
            size_of_val(&d.materials[..]) as u64,
            up,
        )?;
        self.ensure(BIND_LIGHTS, "lights", size_of_val(&d.lights[..]) as u64, up)?;
        let ubo_lights = &d.lights[..d.lights.len().min(MAX_UBO_LIGHTS as usize)];
        self.ensure(
            BIND_LIGHTS_UBO,
            "uniform lights",
            (MAX_UBO_LIGHTS as usize * size_of::<LightGpu>()) as u64,
            up,
        )?;
        self.buf(BIND_LIGHTS_UBO).write(ubo_lights)?;
        self.buf(BIND_OBJECTS).write(&d.objects)?;
        self.buf(BIND_MATERIALS).write(&d.materials)?;
        self.buf(BIND_LIGHTS).write(&d.lights)?;
        Ok(())
    }

    /// Sizes the buffers and writes the frame's uniforms; returns them and whether the frame
    /// needs the addressed pipelines (some buffer larger than one binding allows).
    fn prepare_frame(&mut self, d: &SceneData, caps: Capacities) -> Result<(FrameUniforms, bool)> {
        for (binding, name, size, location) in frame_buffers(&d.frame, caps) {
            self.ensure(binding, name, size, location)?;
        }
        let addr = |b: u32| {
            let buffer = self.buffers[b as usize].as_ref().expect("ensured");
            buffer
                .address()
                .expect("created with SHADER_DEVICE_ADDRESS usage")
        };
        let uniforms = FrameUniforms {
            raster_capacity: caps.raster,
            large_capacity: caps.large,
            bin_capacity: caps.bins,
            addr_vertices: addr(BIND_VERTICES),
            addr_indices: addr(BIND_INDICES),
            addr_edges: addr(BIND_EDGES),
            addr_clip: addr(BIND_CLIP),
            addr_world: addr(BIND_WORLD),
            addr_raster: addr(BIND_RASTER),
            addr_interp: addr(BIND_INTERP),
            addr_large: addr(BIND_LARGE),
            addr_bins: addr(BIND_BINS),
            addr_small: addr(BIND_SMALL),
            addr_uvs: addr(BIND_UVS),
            addr_texels: addr(BIND_TEXELS),
            ..d.frame
        };
        self.buf(BIND_FRAME).write(&[uniforms])?;
        let range = self.ctx.info.max_storage_buffer_range;
        let addressed = pipeline::ADDRESSED.iter().any(|&b| {
            self.buffers[b as usize]
                .as_ref()
                .is_some_and(|b| b.size > range)
        });
        if addressed && self.addressed.is_none() {
            self.addressed = Some(Pipelines::new(&self.ctx, true)?);
        }
        if !std::mem::take(&mut self.descriptors_dirty[addressed as usize]) {
            return Ok((uniforms, addressed));
        }
        let set = self.variant(addressed).set;
        let infos: Vec<_> = pipeline::bound(addressed)
            .map(|b| {
                (
                    b,
                    [vk::DescriptorBufferInfo::default()
                        .buffer(self.buffers[b as usize].as_ref().unwrap().raw)
                        .offset(0)
                        .range(vk::WHOLE_SIZE)],
                )
            })
            .collect();
        let writes: Vec<_> = infos
            .iter()
            .map(|(b, info)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(*b)
                    .descriptor_type(if pipeline::is_uniform(*b) {
                        vk::DescriptorType::UNIFORM_BUFFER
                    } else {
                        vk::DescriptorType::STORAGE_BUFFER
                    })
                    .buffer_info(info)
            })
            .collect();
        // SAFETY: the set is not in use (the previous frame's fence was waited on) and every
        // buffer is alive.
        unsafe { self.ctx.device.update_descriptor_sets(&writes, &[]) };
        Ok((uniforms, addressed))
    }

    /// The bound or the addressed pipelines (the latter created by `prepare_frame`).
    fn variant(&mut self, addressed: bool) -> &mut Pipelines {
        if addressed {
            self.addressed.as_mut().expect("created by prepare_frame")
        } else {
            &mut self.pipelines
        }
    }

    fn run_frame(&mut self, d: &SceneData, caps: Capacities) -> Result<Counters> {
        let (u, addressed) = self.prepare_frame(d, caps)?;
        self.last_addressed = addressed;
        let lit = self.variant(addressed).lit(d.spec)?;
        let device = &self.ctx.device;
        let rec = &self.recorder;
        let cmd = rec.cmd;
        let p = if addressed {
            self.addressed.as_ref().expect("created by prepare_frame")
        } else {
            &self.pipelines
        };
        let raw = |b: u32| self.buffers[b as usize].as_ref().unwrap().raw;
        let counters = raw(BIND_COUNTERS);
        let barrier = || {
            // SAFETY: recording into a command buffer in the recording state.
            unsafe {
                self.ctx.memory_barrier(
                    cmd,
                    (
                        vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER,
                        vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE,
                    ),
                    (
                        vk::PipelineStageFlags::COMPUTE_SHADER
                            | vk::PipelineStageFlags::DRAW_INDIRECT,
                        vk::AccessFlags::SHADER_READ
                            | vk::AccessFlags::SHADER_WRITE
                            | vk::AccessFlags::INDIRECT_COMMAND_READ,
                    ),
                )
            }
        };
        // SAFETY (this block): standard command recording; every handle is alive until the
        // fence below is signalled, and the command buffer is not in use (fence waited).
        unsafe {
            rec.begin("the frame")?;
            rec.reset_stamps();
            device.cmd_fill_buffer(cmd, counters, 0, vk::WHOLE_SIZE, 0);
            device.cmd_fill_buffer(cmd, raw(BIND_TILE_COUNT), 0, vk::WHOLE_SIZE, 0);
            // All ones: the largest (depth, id) key, i.e. "no triangle".
            device.cmd_fill_buffer(cmd, raw(BIND_DEPTH), 0, vk::WHOLE_SIZE, u32::MAX);
            // Shade only visits non-empty tiles: everything else is background.
            device.cmd_fill_buffer(cmd, raw(BIND_COLOR), 0, vk::WHOLE_SIZE, d.background_rgba8);
            barrier();
            // Timestamp 0 opens the frame; timestamp k + 1 closes stage k.
            let stamp_at = |i: u32| {
                rec.stamp(vk::PipelineStageFlags::BOTTOM_OF_PIPE, i);
                // lavapipe takes a timestamp when its rasterizer threads reach the query, and
                // only a flush (which every pipeline barrier is there) hands it to them: without
                // this barrier, once a render pass has run on the device, each stamp would be
                // taken after the next stage's dispatch.
                barrier();
            };
            let stamp_start = || stamp_at(0);
            let stamp = |done: Stage| stamp_at(done.index() as u32 + 1);
            let push = |push: StagePush| {
                device.cmd_push_constants(
                    cmd,
                    p.layout,
                    vk::ShaderStageFlags::COMPUTE,
                    0,
                    bytemuck::bytes_of(&push),
                );
            };
            let bind = |pipe: vk::Pipeline, mode: Option<u32>| {
                device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pipe);
                device.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::COMPUTE,
                    p.layout,
                    0,
                    &[p.set],
                    &[],
                );
                if let Some(mode) = mode {
                    push(StagePush {
                        mode,
                        ..Default::default()
                    });
                }
            };
            let dispatch_groups = |groups: u32| {
                let y = groups.div_ceil(MAX_GROUPS_X).max(1);
                let x = if y > 1 { MAX_GROUPS_X } else { groups };
                if x > 0 {
                    device.cmd_dispatch(cmd, x, y, 1);
                }
            };
            let dispatch_items = |items: u32| dispatch_groups(items.div_ceil(WG_SIZE));
            let args =
                |field: usize| (std::mem::offset_of!(Counters, args_raster) + field * 16) as u64;
            let indirect = |mode: u32| {
                bind(p.indirect, Some(mode));
                device.cmd_dispatch(cmd, 1, 1, 1);
                barrier();
            };

            // Vertex and setup run over the runs of objects not culled whole.
            let ranges = |pipe: vk::Pipeline, range: fn(&Run) -> (u32, u32)| {
                bind(pipe, None);
                for run in &d.runs {
                    let (first, count) = range(run);
                    push(StagePush {
                        first,
                        count,
                        ..Default::default()
                    });
                    dispatch_items(count);
                }
            };
            stamp_start();
            ranges(lit.vertex, |r| (r.first_vertex, r.vertices));
            barrier();
            stamp(Stage::Vertex);
            ranges(lit.setup, |r| (r.first_triangle, r.triangles));
            barrier();
            stamp(Stage::Setup);

            indirect(INDIRECT_RASTER);
            bind(p.binning, Some(BINNING_COUNT));
            device.cmd_dispatch_indirect(cmd, counters, args(0));
            barrier();
            indirect(INDIRECT_LARGE);
            bind(p.binning_large, Some(BINNING_COUNT));
            device.cmd_dispatch_indirect(cmd, counters, args(1));
            barrier();
            bind(p.binning_scan, None);
            device.cmd_dispatch(cmd, 1, 1, 1);
            barrier();
            indirect(INDIRECT_FILL);
            bind(p.binning, Some(BINNING_SCATTER));
            device.cmd_dispatch_indirect(cmd, counters, args(0));
            barrier();
            bind(p.binning_large, Some(BINNING_SCATTER));
            device.cmd_dispatch_indirect(cmd, counters, args(1));
            barrier();
            stamp(Stage::Binning);

            bind(p.fill, Some(FILL_BINS));
            device.cmd_dispatch_indirect(cmd, counters, args(2));
            barrier();
            if self.skips.small_triangles {
                indirect(INDIRECT_SMALL);
                bind(p.fill, Some(FILL_SMALL));
                device.cmd_dispatch_indirect(cmd, counters, args(4));
                barrier();
            }
            stamp(Stage::Fill);

            if self.skips.empty_tiles {
                indirect(INDIRECT_SHADE);
                bind(lit.shade, None);
                device.cmd_dispatch_indirect(cmd, counters, args(3));
            } else {
                bind(lit.shade, None);
                dispatch_groups(u.tiles_x * u.tiles_y);
            }
            self.ctx.memory_barrier(
                cmd,
                (
                    vk::PipelineStageFlags::COMPUTE_SHADER,
                    vk::AccessFlags::SHADER_WRITE,
                ),
                (vk::PipelineStageFlags::HOST, vk::AccessFlags::HOST_READ),
            );
            stamp(Stage::Shade);
            rec.submit("the frame")?;
        }
        Ok(self.buf(BIND_COUNTERS).read::<Counters>(1)?[0])
    }

    fn stage_times(&self) -> Option<StageTimes> {
        let ms = self.recorder.intervals_ms()?;
        Some(StageTimes::from_fn(|s| ms[s.index()]))
    }

    /// Appends the band just rendered (`pixels` pixels) to `out` and `rgba`, and adds its
    /// counters.  Counters of banded frames are sums over bands: a triangle that reaches two
    /// bands is set up, and counted, in both.
    fn read_band(
        &mut self,
        out: &mut Frame,
        rgba: &mut Vec<u8>,
        pixels: usize,
        c: &Counters,
    ) -> Result<()> {
        // Decoded straight from the mapped buffers: one pass, no intermediate copies.
        for k in self.buf(BIND_DEPTH).bytes(pixels * 8)?.chunks_exact(8) {
            let k = u64::from_le_bytes(k.try_into().expect("8-byte chunk"));
            let id = k as u32;
            out.triangle.push(id);
            out.depth.push(if id == NO_TRIANGLE {
                f32::INFINITY
            } else {
                f32::from_bits((k >> 32) as u32)
            });
        }
        rgba.extend_from_slice(self.buf(BIND_COLOR).bytes(pixels * 4)?);
        let s = &mut out.stats;
        s.triangles_drawn += c.raster_count as u64;
        s.culled_backface += c.culled_backface as u64;
        s.culled_frustum += c.culled_frustum as u64;
        s.culled_degenerate += c.culled_degenerate as u64;
        s.clipped += c.clipped as u64;
        s.bin_entries += c.bin_total as u64;
        s.tiles_nonempty += c.tiles_nonempty as u64;
        s.pixels_shaded += c.pixels_shaded as u64;
        if let Some(t) = self.stage_times() {
            let sum = s.stage_ms.get_or_insert_with(StageTimes::default);
            for stage in Stage::ALL {
                sum[stage] += t[stage];
            }
            s.gpu_ms = Some(sum.total());
        }
        Ok(())
    }
}

/// The per-frame buffers of a frame (band) with uniforms `f` and capacities `caps`: slot,
/// name, bytes and memory location.  The one list both for allocating and for the memory
/// estimate that refuses a scene before any allocation.
fn frame_buffers(
    f: &FrameUniforms,
    caps: Capacities,
) -> [(u32, &'static str, u64, MemoryLocation); 13] {
    let pixels = f.width as u64 * f.band_rows as u64;
    let tiles = (f.tiles_x * f.tiles_y) as u64;
    let v = f.vertex_count as u64;
    let t = f.triangle_count as u64;
    let gpu = MemoryLocation::GpuOnly;
    let down = MemoryLocation::GpuToCpu;
    let bytes = |n: u64, each: usize| n.saturating_mul(each as u64);
    [
        (
            BIND_FRAME,
            "frame",
            size_of::<FrameUniforms>() as u64,
            MemoryLocation::CpuToGpu,
        ),
        (BIND_CLIP, "clip positions", bytes(v, 16), gpu),
        (
            BIND_WORLD,
            "world attributes",
            bytes(v, size_of::<VertexOut>()),
            gpu,
        ),
        (
            BIND_RASTER,
            "raster triangles",
            bytes(caps.raster as u64, size_of::<RasterTri>()),
            gpu,
        ),
        (
            BIND_INTERP,
            "interpolation planes",
            bytes(t, size_of::<TriInterp>()),
            gpu,
        ),
        (
            BIND_COUNTERS,
            "counters",
            size_of::<Counters>() as u64,
            down,
        ),
        (BIND_TILE_COUNT, "tile counts", bytes(tiles, 4), gpu),
        (BIND_TILE_LIST, "non-empty tiles", bytes(tiles, 4), gpu),
        (
            BIND_LARGE,
            "large triangles",
            bytes(caps.large as u64, 4),
            gpu,
        ),
        (
            BIND_SMALL,
            "small triangles",
            bytes(caps.raster as u64, 4),
            gpu,
        ),
        (BIND_BINS, "bins", bytes(caps.bins as u64, 8), gpu),
        (BIND_DEPTH, "depth and id", bytes(pixels, 8), down),
        (BIND_COLOR, "colour", bytes(pixels, 4), down),
    ]
}

impl Drop for GpuRenderer {
    fn drop(&mut self) {
        // SAFETY: waiting for the device first guarantees nothing is in use when the recorder,
        // buffers and pipelines drop after this (field order), the context last (Arc).
        unsafe {
            let _ = self.ctx.device.device_wait_idle();
        }
    }
}
