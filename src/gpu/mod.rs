//! The Vulkan compute path: the only module that uses `ash`.
//!
//! [`GpuRenderer`] renders a frame in one submission per band (one band unless the frame's
//! per-pixel buffers exceed one storage-buffer binding): the shadow maps the frame needs
//! first, each through vertex, setup, binning and fill into its slice of a device buffer, then
//! the five stages of the camera's view (`shaders/vertex.comp`, `setup.comp`, `binning*.comp`,
//! `fill.comp`, `shade.comp`), with a timestamp after each stage of each pass.  Buffers whose
//! size depends on the scene's output (fan triangles, large triangles, bin entries) are sized
//! from an estimate; the stages count exactly what they need, and when a count exceeds its
//! buffer the renderer grows it and renders again, so no triangle is ever dropped.
//!
//! A mesh shared by several objects (instances) is stored on the device once.  The per-frame
//! data of the triangles (transformed vertices, raster triangles, interpolation planes, bins)
//! lives on the device one *chunk* at a time: a scene whose per-frame data does not fit the
//! device's memory beside its stored geometry is streamed through in chunks, twice per frame
//! (visibility of every chunk first, then each chunk shades the pixels it won).
//!
//! The modules, by what they own:
//! - `plan`: the frame's bands, chunks and memory, computed before any allocation;
//! - `resources`: the buffers, their growth, the descriptor sets, uploads and read-back;
//! - `submission` and `record`: one submission's passes, and their command recording;
//! - `shadows` and `textures`: components that own their buffers;
//! - `scene_data`: the scene converted into what the shaders read (no device);
//! - [`native`]: the same scene through an ordinary graphics pipeline on the same device,
//!   the benchmark's baseline and an external check of coverage.

mod buffer;
mod context;
mod images;
mod memory;
mod memory_types;
pub mod native;
mod pipeline;
mod plan;
mod record;
mod recorder;
mod resources;
mod scene_data;
mod shaders;
mod shadows;
mod skips;
mod submission;
mod textures;
mod upload;

pub use context::{Context, DeviceInfo, DEVICE_ENV, VALIDATE_ENV};
pub use recorder::TIMEOUT_ENV;
pub use skips::Skips;

use crate::frame::{Frame, FrameStats, Outputs};
use crate::scene::Scene;
use crate::{Error, Result};
use pipeline::Pipelines;
use plan::{MemoryLimits, SceneSize, ViewSize};
use record::STAMPS_PER_PASS;
use recorder::Recorder;
use resources::{Descriptors, ReadBack, Resources, Uploads};
use scene_data::{Geometry, SceneData};
use shadows::ShadowMaps;
use std::sync::Arc;
use std::time::Instant;
use submission::{Band, Shared, Submission, Target, Variants, View};
use textures::Textures;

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
    /// The bound and addressed pipelines.
    variants: Variants,
    recorder: Recorder,
    /// The per-frame buffers and the stored geometry.
    res: Resources,
    descriptors: Descriptors,
    uploads: Uploads,
    readback: ReadBack,
    textures: Textures,
    shadows: ShadowMaps,
    /// The geometry in the vertex, index and edge buffers.
    geometry: Option<Geometry>,
    skips: Skips,
    /// Rows per band at most ([`GpuRenderer::set_band_rows`]).
    band_rows: Option<u32>,
    /// Device memory a frame may use, if lower than the device's (for tests).
    memory_budget: Option<u64>,
    /// Most triangles per chunk ([`GpuRenderer::set_max_chunk_triangles`]).
    max_chunk_triangles: Option<u32>,
    /// What the last frame did.
    last: LastFrame,
    ctx: Arc<Context>,
}

/// What the last frame did, for the `last_frame_*` queries.
#[derive(Default)]
struct LastFrame {
    chunks: usize,
    addressed: bool,
    shadow_maps: usize,
}

impl GpuRenderer {
    /// Creates the Vulkan context (see [`Context::new`]) and the pipelines.
    pub fn new() -> Result<Self> {
        Self::with_context(Arc::new(Context::new()?))
    }

    /// Creates a renderer on an existing context.
    pub fn with_context(ctx: Arc<Context>) -> Result<Self> {
        let bound = Pipelines::new(&ctx, false)?;
        let recorder = Recorder::new(&ctx, STAMPS_PER_PASS)?;
        ctx.check_validation()?;
        Ok(GpuRenderer {
            variants: Variants {
                bound,
                addressed: None,
            },
            recorder,
            res: Resources::new(&ctx),
            descriptors: Descriptors::default(),
            uploads: Uploads::default(),
            readback: ReadBack::default(),
            textures: Textures::default(),
            shadows: ShadowMaps::default(),
            geometry: None,
            skips: Skips::DEFAULT,
            band_rows: None,
            memory_budget: None,
            max_chunk_triangles: None,
            last: LastFrame::default(),
            ctx,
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
        let device = self.ctx.info.max_storage_buffer_range;
        self.res.binding_range = bytes.map_or(device, |b| b.clamp(16, device));
    }

    /// Copies the frame's outputs into host-visible memory at the end of each frame even where
    /// the device's memory is host visible, as a discrete GPU needs: so that this path can be
    /// tested on any device.  Changes no pixel.
    #[doc(hidden)]
    pub fn set_copy_outputs(&mut self, copy: bool) {
        self.res.read_in_place = self.ctx.info.unified_memory && !copy;
    }

    /// Chunks the last frame was streamed through (1 unless it was chunked).
    pub fn last_frame_chunks(&self) -> usize {
        self.last.chunks
    }

    /// Shadow maps (a spot or directional light's map, a point light's cube face) the last
    /// frame rendered: 0 when every casting light's maps were reused from an earlier frame.
    pub fn last_frame_shadow_maps(&self) -> usize {
        self.last.shadow_maps
    }

    /// Whether the last frame reached the scene's large buffers by device address (some buffer
    /// exceeded one binding) rather than through bindings.
    #[doc(hidden)]
    pub fn last_frame_addressed(&self) -> bool {
        self.last.addressed
    }

    /// Device buffers this renderer has created so far.  A frame like the previous one (same
    /// meshes, resolution and no more triangles, lights or bin entries) creates none: buffers
    /// are kept while they are large enough.
    #[doc(hidden)]
    pub fn device_allocations(&self) -> u64 {
        self.res.allocations
    }

    /// Bytes of device memory this renderer holds now: every buffer of the resource set, the
    /// textures, the shadow maps, the uploads' staging and the read-back.
    #[doc(hidden)]
    pub fn device_bytes(&self) -> u64 {
        self.res.bytes()
            + self.textures.bytes()
            + self.shadows.bytes()
            + self.uploads.bytes()
            + self.readback.bytes()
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
        crate::limits::check(scene, width, height, self.ctx.info.max_viewport)?;
        let submissions = self.recorder.submissions();
        let result = self.frame(scene, width, height, outputs, frame);
        if result.is_err() {
            // The maps this frame was to render may be half written.
            self.shadows.forget();
        }
        frame.stats.submissions = self.recorder.submissions() - submissions;
        result
    }

    /// The frame's steps: plan, bring the geometry, shadow maps and textures up to date,
    /// then render band by band and read each band back.
    fn frame(
        &mut self,
        scene: &Scene,
        width: u32,
        height: u32,
        outputs: Outputs,
        out: &mut Frame,
    ) -> Result<()> {
        let samples = scene.antialias.samples;
        let range = self.res.binding_range;
        let band = plan::band_height(width, height, samples, range, self.band_rows);
        let map = scene.shadows.map_size;
        let map_band = plan::band_height(map, map, 1, range, self.band_rows);
        let mut views = vec![ViewSize {
            width,
            rows: band,
            samples,
        }];
        if scene.shadows.any(scene) {
            views.push(ViewSize {
                width: map,
                rows: map_band,
                samples: 1,
            });
        }
        let limits = plan::plan_memory(
            SceneSize::of(scene),
            &views,
            MemoryLimits {
                max_allocation: self.ctx.info.max_allocation,
                budget: self.memory_budget.unwrap_or(self.ctx.info.device_memory),
            },
            self.max_chunk_triangles,
        )?;
        upload::sync_geometry(
            &mut self.res,
            &self.recorder,
            &mut self.geometry,
            scene,
            self.skips.geometry_cache,
        )?;
        let geometry = self.geometry.as_ref().expect("synced");
        let skips = self.skips;
        let (data, chunks) =
            SceneData::new(scene, geometry, skips, width, height).chunked(geometry, limits);
        if samples > 1 && chunks.len() > 1 {
            // A pixel's samples can show triangles of different chunks, and the resolve needs
            // all of their planes at once.
            return Err(Error::InvalidScene(format!(
                "{samples} samples per pixel need the frame's geometry in one chunk, and this \
                 scene streams through {} chunks: render it with 1 sample per pixel",
                chunks.len()
            )));
        }
        let shadow = self.shadows.plan(&mut self.res, scene, skips)?;
        let maps: Vec<View> = shadow
            .jobs
            .iter()
            .map(|job| {
                let data = SceneData::shadow_map(scene, geometry, skips, &job.view, job.size);
                let (data, chunks) = data.chunked(geometry, limits);
                View {
                    data,
                    chunks,
                    width: job.size,
                    height: job.size,
                    band: map_band,
                    target: Target::Map { first: job.first },
                }
            })
            .collect();
        let mut camera = View {
            data,
            chunks,
            width,
            height,
            band,
            target: Target::Camera,
        };
        for (light, first) in camera.data.lights.iter_mut().zip(&shadow.first_view) {
            light.shadow = *first;
        }
        camera.data.frame.shadow = shadow.uniforms;
        let tex = self.textures.sync(&mut self.res, &self.recorder, scene)?;
        self.last = LastFrame {
            chunks: camera.chunks.len(),
            addressed: false,
            shadow_maps: maps.len(),
        };

        let pixels = width as usize * height as usize;
        let mut rgba = std::mem::replace(&mut out.color, image::RgbaImage::new(0, 0)).into_raw();
        rgba.clear();
        rgba.reserve(pixels * 4);
        out.depth.clear();
        out.triangle.clear();
        out.stats = FrameStats {
            triangles_in: scene.triangle_count() as u64,
            shadow_maps: maps.len() as u64,
            ..Default::default()
        };
        for (k, (y0, rows)) in plan::bands(height, band).enumerate() {
            // The first band's submission renders the shadow maps every band reads.
            let mut bands = Vec::new();
            if k == 0 {
                for view in &maps {
                    bands.extend(plan::bands(view.height, view.band).map(|(y0, rows)| Band {
                        view,
                        y0,
                        rows,
                    }));
                }
            }
            bands.push(Band {
                view: &camera,
                y0,
                rows,
            });
            let shared = Shared {
                materials: &camera.data.materials,
                lights: &camera.data.lights,
                shadow_views: &shadow.views,
                textures: &tex,
                empty_maps: if k == 0 { &shadow.empty } else { &[] },
            };
            let mut submission = Submission {
                ctx: &self.ctx,
                res: &mut self.res,
                variants: &mut self.variants,
                recorder: &mut self.recorder,
                descriptors: &mut self.descriptors,
                uploads: &mut self.uploads,
                readback: &mut self.readback,
                textures: &self.textures,
                shadows: &self.shadows,
                skips,
            };
            let (results, addressed) = submission.run(&bands, &shared, outputs)?;
            self.last.addressed = addressed;
            submission::add_results(&mut out.stats, &results);
            let pixels = width as usize * rows as usize;
            resources::read_band(
                &mut self.res,
                &mut self.readback,
                out,
                &mut rgba,
                (pixels, samples as usize),
                outputs,
            )?;
            out.stats.read_back_bytes += (results.len() * size_of::<crate::abi::Counters>()) as u64;
            // Objects culled whole count as frustum-culled, band by band like the others.
            out.stats.culled_frustum += camera.data.culled_triangles;
        }
        out.samples = samples;
        out.stats.meshes_culled = camera.data.culled_objects;
        out.stats.device_bytes = self.device_bytes();
        out.color = image::RgbaImage::from_raw(width, height, rgba).ok_or_else(|| {
            Error::Internal("the colour buffer read back has the wrong size".into())
        })?;
        Ok(())
    }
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
