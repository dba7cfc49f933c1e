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
//! A mesh shared by several objects (instances) is stored on the device once.  The per-frame
//! data of the triangles (transformed vertices, raster triangles, interpolation planes, bins)
//! lives on the device one *chunk* at a time: a scene whose per-frame data does not fit the
//! device's memory beside its stored geometry is streamed through in chunks, twice per frame
//! (visibility of every chunk first, then each chunk shades the pixels it won), so that a frame
//! needs the memory of its stored geometry and one chunk.
//!
//! [`native::NativeRenderer`] draws the same scene through an ordinary graphics pipeline on the
//! same device: the benchmark's baseline and an external check of coverage.

mod buffer;
mod context;
mod images;
mod memory;
mod memory_types;
pub mod native;
mod pipeline;
mod recorder;
mod scene_data;
mod shaders;
mod shadows;
mod skips;
mod textures;

pub use context::{Context, DeviceInfo, DEVICE_ENV, VALIDATE_ENV};
pub use recorder::TIMEOUT_ENV;
pub use skips::Skips;

use crate::abi::*;
use crate::frame::{Frame, FrameStats, Outputs, Stage, StageTimes};
use crate::scene::Scene;
use crate::{raster, Error, Result};
use ash::vk;
use buffer::Buffer;
use gpu_allocator::MemoryLocation;
use pipeline::Pipelines;
use recorder::Recorder;
use scene_data::{Capacities, Chunk, ChunkLimits, Geometry, SceneData};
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
    /// A storage-buffer binding limit below the device's (for tests).
    binding_limit: Option<u64>,
    /// Most triangles per chunk ([`GpuRenderer::set_max_chunk_triangles`]).
    max_chunk_triangles: Option<u32>,
    /// Chunks in the last frame.
    last_chunks: usize,
    /// Whether the last frame ran the addressed variant of the pipelines.
    last_addressed: bool,
    /// A buffer was replaced since the descriptor set of the bound [0] or addressed [1]
    /// variant was last written.
    descriptors_dirty: [bool; 2],
    /// The shadow maps kept between frames.
    shadow_cache: shadows::ShadowCache,
    /// Shadow maps (views) rendered by the last frame.
    last_shadow_passes: usize,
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
            max_chunk_triangles: None,
            binding_limit: None,
            last_chunks: 0,
            last_addressed: false,
            descriptors_dirty: [true; 2],
            shadow_cache: Default::default(),
            last_shadow_passes: 0,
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

    /// Streams frames through chunks of at most `triangles` triangles (rounded up to whole
    /// blocks of 32768), bounding the per-frame device memory to about 220 bytes a triangle of
    /// one chunk beside the stored geometry; `None` (the default): only when the whole frame
    /// would not fit the device's memory.  Chunking changes no pixel; it costs vertex, setup
    /// and binning twice.
    pub fn set_max_chunk_triangles(&mut self, triangles: Option<u32>) {
        self.max_chunk_triangles = triangles;
    }

    /// Treats storage-buffer bindings as limited to `bytes` (at most the device's limit), so
    /// that scenes beyond one binding (the addressed variant, bands) can be tested at small
    /// sizes.
    #[doc(hidden)]
    pub fn set_binding_limit(&mut self, bytes: Option<u64>) {
        self.binding_limit = bytes;
    }

    /// The storage-buffer binding limit in force.
    fn binding_range(&self) -> u64 {
        let device = self.ctx.info.max_storage_buffer_range;
        self.binding_limit.map_or(device, |b| b.clamp(16, device))
    }

    /// Chunks the last frame was streamed through (1 unless it was chunked).
    pub fn last_frame_chunks(&self) -> usize {
        self.last_chunks
    }

    /// Shadow maps (a spot or directional light's map, a point light's cube face) the last
    /// frame rendered: 0 when every casting light's maps were reused from an earlier frame.
    pub fn last_frame_shadow_maps(&self) -> usize {
        self.last_shadow_passes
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

    /// Renders one frame: colour, depth and triangle ids ([`Outputs::ALL`]).
    pub fn render(&mut self, scene: &Scene, width: u32, height: u32) -> Result<Frame> {
        self.render_with(scene, width, height, Outputs::ALL)
    }

    /// Renders one frame and reads back the buffers `outputs` asks for; the colour image
    /// always.  [`Outputs::COLOR`] leaves [`Frame::depth`] and [`Frame::triangle`] empty and
    /// skips their read-back (12 bytes a pixel), the frame's largest host cost.
    pub fn render_with(
        &mut self,
        scene: &Scene,
        width: u32,
        height: u32,
        outputs: Outputs,
    ) -> Result<Frame> {
        let mut frame = Frame {
            color: image::RgbaImage::new(0, 0),
            samples: 1,
            depth: Vec::new(),
            triangle: Vec::new(),
            stats: FrameStats::default(),
        };
        self.render_into(scene, width, height, outputs, &mut frame)?;
        Ok(frame)
    }

    /// [`GpuRenderer::render_with`] into an existing frame, reusing its buffers' memory: a
    /// caller that renders frame after frame saves the allocation (and the first-touch page
    /// faults) of a new image each time.  On error the frame's contents are unspecified.
    ///
    /// ```no_run
    /// use fiatlux::{gpu::GpuRenderer, Outputs};
    /// let scene = fiatlux::scene::Scene::default_scene();
    /// let mut gpu = GpuRenderer::new()?;
    /// let mut frame = gpu.render_with(&scene, 1920, 1080, Outputs::COLOR)?;
    /// for _ in 0..10 {
    ///     gpu.render_into(&scene, 1920, 1080, Outputs::COLOR, &mut frame)?;
    /// }
    /// # Ok::<(), fiatlux::Error>(())
    /// ```
    pub fn render_into(
        &mut self,
        scene: &Scene,
        width: u32,
        height: u32,
        outputs: Outputs,
        frame: &mut Frame,
    ) -> Result<()> {
        scene.validate()?;
        raster::check_resolution(width, height, self.ctx.info.max_viewport)?;
        let samples = scene.antialias.samples;
        let band = self.band_height(width, height, samples);
        let limits = self.plan_memory(scene, width, band)?;
        // After the plan, so that a scene the device cannot hold is refused before any
        // allocation; the shadow passes plan their own memory.
        let shadow = self.sync_shadows(scene)?;
        self.sync_geometry(scene)?;
        let (mut data, chunks) = self.frame_data(scene, width, height, limits);
        if samples > 1 && chunks.len() > 1 {
            // A pixel's samples can show triangles of different chunks, and the resolve needs
            // all of their planes at once.
            return Err(Error::InvalidScene(format!(
                "{samples} samples per pixel need the frame's geometry in one chunk, and this \
                 scene streams through {} chunks: render it with 1 sample per pixel",
                chunks.len()
            )));
        }
        for (light, first) in data.lights.iter_mut().zip(&shadow.first_view) {
            light.shadow = *first;
        }
        data.frame.shadow = shadow.uniforms;
        self.last_chunks = chunks.len();
        self.upload_scene(&data)?;
        self.sync_textures(scene)?;
        let pixels = width as usize * height as usize;
        let out = frame;
        let mut rgba = std::mem::replace(&mut out.color, image::RgbaImage::new(0, 0)).into_raw();
        rgba.clear();
        rgba.reserve(pixels * 4);
        out.depth.clear();
        out.triangle.clear();
        out.stats = FrameStats {
            triangles_in: scene.triangle_count() as u64,
            ..Default::default()
        };
        let mut y0 = 0;
        while y0 < height {
            let rows = band.min(height - y0);
            let (tiles_x, tiles_y) = raster::tile_grid(width, rows);
            data.frame.band_y0 = y0;
            data.frame.band_rows = rows;
            data.frame.tiles_y = tiles_y;
            self.render_band(&data, &chunks, tiles_x * tiles_y, &mut out.stats)?;
            let pixels = width as usize * rows as usize;
            self.read_band(out, &mut rgba, pixels, samples as usize, outputs)?;
            // Objects culled whole count as frustum-culled, band by band like the others.
            out.stats.culled_frustum += data.culled_triangles;
            y0 += rows;
        }
        out.samples = samples;
        out.stats.meshes_culled = data.culled_objects;
        out.stats.device_bytes = self.buffers.iter().flatten().map(|b| b.size).sum();
        out.color = image::RgbaImage::from_raw(width, height, rgba).ok_or_else(|| {
            Error::Internal("the colour buffer read back has the wrong size".into())
        })?;
        Ok(())
    }

    /// The frame's scene data at `width` x `height` and the chunks it streams through (one
    /// when `limits` is `None`).
    fn frame_data(
        &self,
        scene: &Scene,
        width: u32,
        height: u32,
        limits: Option<ChunkLimits>,
    ) -> (SceneData, Vec<Chunk>) {
        let geometry = self
            .geometry
            .as_ref()
            .expect("geometry uploaded by sync_geometry");
        let mut data = SceneData::new(scene, geometry, self.skips, width, height);
        let chunks = match limits {
            None => geometry.chunks(&data.visible, ChunkLimits::NONE),
            Some(l) => {
                let floor = geometry.chunk_floor();
                let limits = ChunkLimits {
                    triangles: l.triangles.max(floor.triangles),
                    vertices: l.vertices.max(floor.vertices),
                };
                geometry.chunks(&data.visible, limits)
            }
        };
        // The per-frame buffers hold the largest chunk.
        data.frame.vertex_count = chunks.iter().map(|c| c.vertex_slots).max().unwrap_or(0);
        data.frame.triangle_count = chunks.iter().map(|c| c.span).max().unwrap_or(0);
        let chunks = if chunks.is_empty() {
            vec![Chunk::default()]
        } else {
            chunks
        };
        (data, chunks)
    }

    /// Rows per band.  The depth/id buffer (8 bytes a sample) is the largest per-pixel buffer;
    /// a frame whose buffer would not fit one storage-buffer binding is rendered in horizontal
    /// bands of whole tile rows, each a full pass over the scene.  Snapping and planes use the
    /// whole image's coordinates, so banding changes no pixel.
    fn band_height(&self, width: u32, height: u32, samples: u32) -> u32 {
        let max_pixels = self.binding_range() / (8 * samples.max(1) as u64);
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

    /// Plans the frame's device memory before any allocation: `None` when the whole frame
    /// fits (one chunk), else the chunk limits that fit beside the stored geometry; refuses a
    /// scene whose stored geometry and smallest chunk cannot fit the device's memory (or the
    /// budget of [`GpuRenderer::set_memory_budget`]), or whose buffers exceed the device's
    /// largest allocation.  The buffers counted are those of the first pass over a band
    /// (`width` x `rows`); a pass that needs more (bins grown after counting) can still fail
    /// later, with a clear allocation error.
    fn plan_memory(&self, scene: &Scene, width: u32, rows: u32) -> Result<Option<ChunkLimits>> {
        let samples = scene.antialias.samples;
        let (v, t) = (scene.vertex_count() as u64, scene.triangle_count() as u64);
        // Each distinct mesh is stored once.
        let mut seen = std::collections::HashSet::new();
        let (mut sv, mut st) = (0u64, 0u64);
        for o in &scene.objects {
            if seen.insert(Arc::as_ptr(&o.mesh)) {
                sv += o.mesh.positions.len() as u64;
                st += o.mesh.triangles.len() as u64;
            }
        }
        let (tiles_x, tiles_y) = raster::tile_grid(width, rows);
        let per_frame = |vertices: u64, triangles: u64| {
            let frame = FrameUniforms {
                width,
                band_rows: rows,
                samples,
                tiles_x,
                tiles_y,
                vertex_count: vertices.min(u32::MAX as u64) as u32,
                triangle_count: triangles.min(u32::MAX as u64) as u32,
                ..Default::default()
            };
            let caps = Capacities::estimate(frame.triangle_count, tiles_x * tiles_y);
            frame_buffers(&frame, caps).map(|(_, name, size, _)| (name, size))
        };
        let stored = [
            ("vertices", sv.saturating_mul(size_of::<VertexIn>() as u64)),
            ("indices", st.saturating_mul(12)),
            ("polygon edges", st.saturating_mul(4)),
            ("texture coordinates", textures::uv_bytes(scene)),
            ("texels", textures::texel_bytes(scene)),
        ];
        let max = self.ctx.info.max_allocation;
        let budget = self.memory_budget.unwrap_or(self.ctx.info.device_memory);
        let fits = |buffers: &[(&'static str, u64)]| {
            let too_large = buffers.iter().find(|(_, size)| *size > max).copied();
            let total = buffers.iter().fold(0u64, |a, (_, b)| a.saturating_add(*b));
            (too_large, total)
        };
        let with = |vertices: u64, triangles: u64| {
            let mut all = stored.to_vec();
            all.extend(per_frame(vertices, triangles));
            fits(&all)
        };
        if let Some((name, size)) = stored.iter().find(|(_, size)| *size > max) {
            return Err(Error::InvalidScene(format!(
                "buffer {name} would need {} MiB, more than the device's largest allocation \
                 of {} MiB ({st} triangles, {sv} vertices stored)",
                size >> 20,
                max >> 20
            )));
        }
        let wanted = self.max_chunk_triangles.map(|c| c as u64);
        if wanted.is_none_or(|c| c >= t) {
            if let (None, total) = with(v, t) {
                if total <= budget {
                    return Ok(None);
                }
            }
        }
        // Chunks: the largest whole number of blocks that fits, within any requested maximum.
        let block = scene_data::CHUNK_BLOCK as u64;
        let ratio = v as f64 / t.max(1) as f64;
        let vertices_for = |triangles: u64| (triangles as f64 * ratio * 1.25).ceil() as u64;
        let fits_chunk = |triangles: u64| {
            let (too_large, total) = with(vertices_for(triangles), triangles);
            too_large.is_none() && total <= budget
        };
        let mut blocks = wanted.unwrap_or(t).div_ceil(block).max(1);
        while blocks > 1 && !fits_chunk(blocks * block) {
            blocks = (blocks * 3 / 4).min(blocks - 1);
        }
        if !fits_chunk(blocks * block) {
            let (_, total) = with(vertices_for(block), block);
            return Err(Error::InvalidScene(format!(
                "the scene needs about {} MiB of device memory ({st} triangles and {sv} vertices \
                 stored, {t} triangles drawn, chunks of {block} triangles, {width}x{rows} \
                 pixels a pass), more than the {} MiB the device has",
                total.div_ceil(1 << 20),
                budget >> 20
            )));
        }
        let triangles = (blocks * block).min(u32::MAX as u64) as u32;
        Ok(Some(ChunkLimits {
            triangles,
            vertices: vertices_for(triangles as u64).min(u32::MAX as u64) as u32,
        }))
    }

    /// Renders the band set in `data.frame` chunk by chunk, adding the counters and stage
    /// times to `stats`.  One chunk: one pass.  Several: a visibility pass over every chunk,
    /// then a pass that shades, chunk by chunk, the pixels each chunk's triangles won.
    fn render_band(
        &mut self,
        data: &SceneData,
        chunks: &[Chunk],
        tiles: u32,
        stats: &mut FrameStats,
    ) -> Result<()> {
        let passes: &[Pass] = if chunks.len() == 1 {
            &[Pass::All]
        } else {
            &[Pass::Visibility, Pass::Shade]
        };
        for &pass in passes {
            for (k, chunk) in chunks.iter().enumerate() {
                let clear = k == 0;
                let counters = self.render_chunk(data, chunk, pass, clear, tiles)?;
                add_counters(stats, &counters, pass);
                if let Some(t) = self.stage_times() {
                    let sum = stats.stage_ms.get_or_insert_with(StageTimes::default);
                    for stage in Stage::ALL {
                        sum[stage] += t[stage];
                    }
                    stats.gpu_ms = Some(sum.total());
                }
            }
        }
        Ok(())
    }

    /// Renders one chunk's pass, growing the counted buffers until nothing overflows.  A
    /// re-run changes nothing already drawn: depth is an atomic minimum, and shade writes the
    /// same colours again.
    fn render_chunk(
        &mut self,
        data: &SceneData,
        chunk: &Chunk,
        pass: Pass,
        clear: bool,
        tiles: u32,
    ) -> Result<Counters> {
        let mut caps = Capacities::estimate(chunk.span, tiles);
        // Each re-run sizes a buffer from an exact count; a raster overflow hides the true bin
        // count, so up to three runs can be needed.
        for _ in 0..4 {
            let counters = self.run_frame(data, chunk, pass, clear, caps)?;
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
            (self.binding_range(), "storage buffer limit")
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
        let range = self.binding_range();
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
        let (geometry, vertices, indices, edges) = Geometry::build(scene);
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
        let range = self.binding_range();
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

    /// Records and runs `pass` over `chunk`; `clear` (the pass's first chunk) clears the depth
    /// image before fill and the colour image before shade, where the pass runs them.
    fn run_frame(
        &mut self,
        d: &SceneData,
        chunk: &Chunk,
        pass: Pass,
        clear: bool,
        caps: Capacities,
    ) -> Result<Counters> {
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
            // Fill reads the chunk's planes and shade the chunk's pixels: both from the chunk's
            // first triangle id.
            let chunk_push = |mode: u32| StagePush {
                mode,
                first: chunk.first_triangle,
                count: chunk.span,
                triangle_base: chunk.first_triangle,
                ..Default::default()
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
                    push(chunk_push(mode));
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

            // Vertex and setup run over the chunk's segments (see StagePush).
            stamp_start();
            bind(lit.vertex, None);
            for seg in &chunk.segments {
                let ranges = [
                    (seg.vertex_slot, seg.vertex_source, seg.vertices),
                    (seg.high_slot, seg.high_source, seg.high_vertices),
                ];
                for (first, source, count) in ranges.into_iter().filter(|r| r.2 > 0) {
                    push(StagePush {
                        first,
                        count,
                        source,
                        object: seg.object,
                        ..Default::default()
                    });
                    dispatch_items(count);
                }
            }
            barrier();
            stamp(Stage::Vertex);
            bind(lit.setup, None);
            for seg in &chunk.segments {
                push(StagePush {
                    first: seg.first_triangle,
                    count: seg.triangles,
                    source: seg.triangle_source,
                    object: seg.object,
                    vertex_delta: seg.vertex_delta(),
                    vertex_split: seg.vertex_split(),
                    vertex_delta_high: seg.high_delta(),
                    triangle_base: chunk.first_triangle,
                    ..Default::default()
                });
                dispatch_items(seg.triangles);
            }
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
            // The shading pass of a chunked frame needs the chunk's non-empty tiles only: its
            // visibility is already in the depth buffer.
            let visibility = pass != Pass::Shade;
            if visibility {
                indirect(INDIRECT_FILL);
                bind(p.binning, Some(BINNING_SCATTER));
                device.cmd_dispatch_indirect(cmd, counters, args(0));
                barrier();
                bind(p.binning_large, Some(BINNING_SCATTER));
                device.cmd_dispatch_indirect(cmd, counters, args(1));
                barrier();
            }
            stamp(Stage::Binning);

            if visibility {
                // The per-pixel clears are timed with the stage they serve, as the native
                // pass's clears are with its frame.  All ones: the largest (depth, id) key, "no
                // triangle".  Once per frame (band): chunks after the first add to it.
                if clear {
                    device.cmd_fill_buffer(cmd, raw(BIND_DEPTH), 0, vk::WHOLE_SIZE, u32::MAX);
                    barrier();
                }
                let fill = if u.samples > 1 { p.fill_multi } else { p.fill };
                bind(fill, Some(FILL_BINS));
                device.cmd_dispatch_indirect(cmd, counters, args(2));
                barrier();
                if self.skips.small_triangles {
                    indirect(INDIRECT_SMALL);
                    bind(fill, Some(FILL_SMALL));
                    device.cmd_dispatch_indirect(cmd, counters, args(4));
                    barrier();
                }
            }
            stamp(Stage::Fill);

            if pass != Pass::Visibility {
                // Shade only visits non-empty tiles: everything else is background.  Once per
                // frame (band): later chunks shade their own pixels over it.
                if clear {
                    device.cmd_fill_buffer(
                        cmd,
                        raw(BIND_COLOR),
                        0,
                        vk::WHOLE_SIZE,
                        d.background_rgba8,
                    );
                    barrier();
                }
                if self.skips.empty_tiles {
                    indirect(INDIRECT_SHADE);
                    bind(lit.shade, None);
                    push(chunk_push(0));
                    device.cmd_dispatch_indirect(cmd, counters, args(3));
                } else {
                    bind(lit.shade, None);
                    push(chunk_push(0));
                    dispatch_groups(u.tiles_x * u.tiles_y);
                }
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

    /// Appends the band just rendered (`pixels` pixels of `samples` samples) to `out` and
    /// `rgba`, the depth and ids only where `outputs` asks for them.
    fn read_band(
        &mut self,
        out: &mut Frame,
        rgba: &mut Vec<u8>,
        pixels: usize,
        samples: usize,
        outputs: Outputs,
    ) -> Result<()> {
        // Decoded straight from the mapped buffer (8-byte aligned: mappings are), one output
        // at a time so that each loop is a plain, vectorisable map.
        if outputs.depth || outputs.triangle {
            let bytes = self.buf(BIND_DEPTH).bytes(pixels * samples * 8)?;
            let keys: &[u64] = bytemuck::try_cast_slice(bytes)
                .map_err(|e| Error::Internal(format!("the depth buffer's mapping: {e}")))?;
            let depth = |k: u64| {
                if k as u32 == NO_TRIANGLE {
                    f32::INFINITY
                } else {
                    f32::from_bits((k >> 32) as u32)
                }
            };
            // A pixel's samples are together, as in the frame.
            if outputs.triangle {
                out.triangle.extend(keys.iter().map(|&k| k as u32));
            }
            if outputs.depth {
                out.depth.extend(keys.iter().map(|&k| depth(k)));
            }
        }
        rgba.extend_from_slice(self.buf(BIND_COLOR).bytes(pixels * 4)?);
        Ok(())
    }
}

/// What one submission over a chunk does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pass {
    /// Every stage: a frame in one chunk.
    All,
    /// Vertex, setup, binning and fill: the chunk's visibility.
    Visibility,
    /// Vertex, setup, binning's tile count and shade of the pixels the chunk won.
    Shade,
}

/// Adds the counters of one pass over a chunk to `s`.  Counters of banded frames are sums
/// over bands: a triangle that reaches two bands is set up, and counted, in both; a chunked
/// frame counts its triangles in the visibility pass and its pixels in the shading pass.
fn add_counters(s: &mut FrameStats, c: &Counters, pass: Pass) {
    if pass != Pass::Shade {
        s.triangles_drawn += c.raster_count as u64;
        s.culled_backface += c.culled_backface as u64;
        s.culled_frustum += c.culled_frustum as u64;
        s.culled_degenerate += c.culled_degenerate as u64;
        s.clipped += c.clipped as u64;
        s.bin_entries += c.bin_total as u64;
        s.tiles_nonempty += c.tiles_nonempty as u64;
    }
    s.pixels_shaded += c.pixels_shaded as u64;
}

/// The per-frame buffers of a frame (band) with uniforms `f` and capacities `caps`: slot,
/// name, bytes and memory location.  The one list both for allocating and for the memory
/// estimate that refuses a scene before any allocation.
fn frame_buffers(
    f: &FrameUniforms,
    caps: Capacities,
) -> [(u32, &'static str, u64, MemoryLocation); 13] {
    let pixels = f.width as u64 * f.band_rows as u64;
    let samples = pixels.saturating_mul(f.samples.max(1) as u64);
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
        (BIND_DEPTH, "depth and id", bytes(samples, 8), down),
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
