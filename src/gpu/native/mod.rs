//! The native backend: the same scene through an ordinary Vulkan graphics pipeline on the same
//! device, as the speed baseline and as an independent oracle for coverage.
//!
//! `shaders/native.vert` computes the clip position exactly as `vertex.comp` does (the same
//! f32 matrix of [`crate::raster::object_clip_matrix`], the same operation order, no fused
//! multiply-add) and passes the world-space position and normal on; `shaders/native.frag`
//! evaluates the Phong model of `shade.comp` (the shared `lighting.glsl`) per fragment.
//! The device's own rasterizer decides coverage.  On lavapipe it snaps to 8 sub-pixel bits and
//! applies the top-left rule like [`crate::raster`]'s contract, so the covered pixels should be
//! the same; the frame's triangle ids (an R32_UINT attachment written from `gl_PrimitiveID`
//! plus the object's first triangle id) make that checkable pixel by pixel.  `gl_PrimitiveID`
//! in a fragment shader needs the device's `geometryShader` feature.
//!
//! They are the same but for rare pixels (1 of 248,229 covered on the Stanford bunny at
//! 1920x1080, 2 of 165,646 on the benchmark's triangle soup): lavapipe divides by w as
//! `x * (1/w)` and then applies the viewport transform, where the contract rounds
//! `(x/w + 1) * W*128`; when a vertex lies within an f32 rounding error of a half sub-pixel
//! step the two snap it one step apart, and a pixel centre that close to the edge changes side.
//! tests/native.rs re-derives every such pixel.
//!
//! Two render passes, of which a frame runs one:
//! - the **plain** pass, the timed baseline: colour (R8G8B8A8_UNORM, cleared to the
//!   background) and depth (D32_SFLOAT, cleared to 1, test LESS), what a user's pipeline
//!   writes, then a copy of the colour to a host-visible buffer.  A frame asked for
//!   [`Outputs::COLOR`] runs it.
//! - the **ids** pass, for the coverage comparison: the same with a triangle-id attachment
//!   (R32_UINT, cleared to [`NO_TRIANGLE`]) written by `shaders/native_ids.frag`, then copies
//!   of all three.  A frame asked for depth or ids runs it; the benchmark times only the plain
//!   pass and renders one ids frame, untimed, for the comparisons.  The id attachment and
//!   `gl_PrimitiveID` made the frame about 18% slower on lavapipe.
//!
//! With several samples per pixel (`scene.antialias`, a count in
//! [`NativeRenderer::sample_counts`]) the plain pass draws into multi-sampled colour and depth
//! attachments that the subpass resolves into the colour image (a box filter, inside the
//! timed render pass); per-sample shading enables sample shading (minSampleShading 1).  Such
//! frames give the colour only: the ids pass stays single-sample.
//!
//! One draw per object, with the pipeline that culls back faces for one-sided materials and
//! the one that culls nothing for two-sided ones.  Every material is shaded with Phong's model
//! here, whatever its `shading` says.
//!
//! # Orientation
//!
//! The contract calls a triangle front-facing when its snapped signed area
//! `A = (X1-X0)(Y2-Y0) - (Y1-Y0)(X2-X0)` (framebuffer coordinates, y down) is negative.
//! Vulkan computes `a = -A/2` from the same framebuffer coordinates and, with
//! `FrontFace::COUNTER_CLOCKWISE`, calls `a > 0` front-facing: the same triangles.  (The
//! projection already flips y, see [`crate::scene::Camera`], so the viewport is not flipped.)
//!
//! # Timing on lavapipe
//!
//! llvmpipe takes a timestamp when its rasterizer threads reach the query in the binned scene,
//! and a query reaches them only when lavapipe flushes, which it does at every pipeline
//! barrier.  So the first timestamp is followed by a barrier (it also orders the previous
//! frame's read-back before this frame's clears), lest it be taken only after the draws are
//! binned; on Mesa 22.3 the render pass's clears flush as well and the frame time is the same
//! without it.  The last timestamp is followed by one too, so that it is not held back until
//! the read-back copies are done.

use super::buffer::Buffer;
use super::context::{vk_err, Context};
use super::recorder::Recorder;
use super::resources::{grow, write_descriptors};
use super::scene_data::{Geometry, SceneData};
use super::Skips;
use crate::abi::*;
use crate::frame::{Frame, FrameStats, Outputs};
use crate::scene::{Material, Scene};
use crate::{raster, Error, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;
use passes::{create_render_pass, MsaaPass};
use pipelines::create_pipelines;
use std::sync::Arc;
use std::time::Instant;
use target::{Target, COLOR_FORMAT, DEPTH_FORMAT, ID_FORMAT};

mod passes;
mod pipelines;
mod target;

/// Timestamps per frame: before the render pass and after it.
const TIMESTAMPS: u32 = 2;

/// The host-visible buffers the shaders read.
#[derive(Default)]
struct SceneBuffers {
    vertices: Option<Buffer>,
    indices: Option<Buffer>,
    frame: Option<Buffer>,
    objects: Option<Buffer>,
    materials: Option<Buffer>,
    lights: Option<Buffer>,
    /// Buffers created so far.
    allocations: u64,
}

/// Keeps `slot` at least `size` bytes large (the compute path's growth rule) and writes
/// `data` to it: the baseline's buffers are host-visible uploads, as a plain pipeline's are.
fn upload<T: bytemuck::Pod>(
    ctx: &Arc<Context>,
    slot: &mut Option<Buffer>,
    allocations: &mut u64,
    (name, usage): (&'static str, vk::BufferUsageFlags),
    data: &[T],
) -> Result<()> {
    let size = std::mem::size_of_val(data) as u64;
    let location = MemoryLocation::CpuToGpu;
    grow(
        ctx,
        slot,
        name,
        size,
        usage,
        location,
        |_| false,
        allocations,
    )?;
    slot.as_mut().expect("grown").write(data)
}

/// Renders scenes with the device's own graphics pipeline.  Create it once and render many
/// frames: the pipelines are built once; attachments and buffers are kept while they fit.
///
/// ```no_run
/// use std::sync::Arc;
/// let ctx = Arc::new(fiatlux::gpu::Context::new()?);
/// let mut native = fiatlux::gpu::native::NativeRenderer::with_context(ctx)?;
/// let frame = native.render(&fiatlux::scene::Scene::default_scene(), 640, 360)?;
/// println!("{:?} ms", frame.stats.gpu_ms);
/// # Ok::<(), fiatlux::Error>(())
/// ```
pub struct NativeRenderer {
    target: Option<Target>,
    buffers: SceneBuffers,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    /// The plain pass (colour and depth) at index 0 and the ids pass at index 1.
    render_passes: [vk::RenderPass; 2],
    /// Per pass: the pipeline that culls back faces (one-sided materials) and the one that
    /// culls nothing (two-sided materials).
    pipelines: [(vk::Pipeline, vk::Pipeline); 2],
    /// The plain pass at the last multi-sampled frame's sample count, built at first use.
    msaa: Option<MsaaPass>,
    multisampling: Multisampling,
    recorder: Recorder,
    ctx: Arc<Context>,
}

/// What the device offers for multi-sampling: the sample counts both a colour and a depth
/// attachment may have (framebufferColorSampleCounts and framebufferDepthSampleCounts), and
/// whether it shades per sample (the sampleRateShading feature, which the context enables
/// where the device has it).
#[derive(Clone, Copy, Debug)]
struct Multisampling {
    counts: vk::SampleCountFlags,
    sample_shading: bool,
}

/// Checks that the context's queue can draw and that the attachment formats are supported,
/// and returns what the device offers for multi-sampling.
///
/// The context chose the first queue family with compute; on lavapipe (and the first family of
/// desktop GPUs) it also does graphics, but nothing guarantees it, so it is checked here.
fn check_device(ctx: &Context) -> Result<Multisampling> {
    let instance = &ctx.instance;
    // SAFETY: enumeration and property queries on a valid instance and the handles it returns.
    let found = unsafe {
        let devices = instance
            .enumerate_physical_devices()
            .map_err(vk_err("enumerating physical devices"))?;
        devices.into_iter().find(|&p| {
            instance
                .get_physical_device_properties(p)
                .device_name_as_c_str()
                .is_ok_and(|n| n.to_string_lossy() == ctx.info.name)
        })
    };
    let Some(physical) = found else {
        return Err(Error::VulkanUnavailable(format!(
            "native backend: cannot find the device {} again",
            ctx.info.name
        )));
    };
    // SAFETY: queries on a physical device handle returned by the instance.
    let (families, features, limits) = unsafe {
        (
            instance.get_physical_device_queue_family_properties(physical),
            instance.get_physical_device_features(physical),
            instance.get_physical_device_properties(physical).limits,
        )
    };
    let family = families
        .iter()
        .find(|f| f.queue_flags.contains(vk::QueueFlags::COMPUTE));
    if !family.is_some_and(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS)) {
        return Err(Error::VulkanUnavailable(format!(
            "native backend: the compute queue of {} cannot draw",
            ctx.info.name
        )));
    }
    if features.geometry_shader != vk::TRUE {
        // gl_PrimitiveID in a fragment shader needs the Geometry capability.
        return Err(Error::VulkanUnavailable(format!(
            "native backend: {} lacks the geometryShader feature (needed for gl_PrimitiveID)",
            ctx.info.name
        )));
    }
    for (format, feature, what) in [
        (
            COLOR_FORMAT,
            vk::FormatFeatureFlags::COLOR_ATTACHMENT,
            "R8G8B8A8_UNORM colour attachments",
        ),
        (
            ID_FORMAT,
            vk::FormatFeatureFlags::COLOR_ATTACHMENT,
            "R32_UINT colour attachments",
        ),
        (
            DEPTH_FORMAT,
            vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT,
            "D32_SFLOAT depth attachments",
        ),
    ] {
        // SAFETY: a property query on a valid physical device.
        let props = unsafe { instance.get_physical_device_format_properties(physical, format) };
        if !props.optimal_tiling_features.contains(feature) {
            return Err(Error::VulkanUnavailable(format!(
                "native backend: {} does not support {what}",
                ctx.info.name
            )));
        }
    }
    Ok(Multisampling {
        counts: limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts,
        sample_shading: features.sample_rate_shading == vk::TRUE,
    })
}

impl NativeRenderer {
    /// Creates the render pass and the two pipelines on an existing context.
    pub fn with_context(ctx: Arc<Context>) -> Result<Self> {
        let multisampling = check_device(&ctx)?;
        let recorder = Recorder::new(&ctx, TIMESTAMPS)?;
        let mut r = NativeRenderer {
            target: None,
            buffers: SceneBuffers::default(),
            set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            pool: vk::DescriptorPool::null(),
            set: vk::DescriptorSet::null(),
            render_passes: [vk::RenderPass::null(); 2],
            pipelines: [(vk::Pipeline::null(), vk::Pipeline::null()); 2],
            msaa: None,
            multisampling,
            recorder,
            ctx,
        };
        r.create_objects()?;
        r.ctx.check_validation()?;
        Ok(r)
    }

    /// The device in use.
    pub fn device(&self) -> &super::DeviceInfo {
        &self.ctx.info
    }

    /// The sample counts of [`crate::raster::SAMPLE_COUNTS`] this device renders (those its
    /// colour and depth attachments both support; 1 and 4 on lavapipe).
    ///
    /// ```no_run
    /// use std::sync::Arc;
    /// let ctx = Arc::new(fiatlux::gpu::Context::new()?);
    /// let native = fiatlux::gpu::native::NativeRenderer::with_context(ctx)?;
    /// assert!(native.sample_counts().contains(&1));
    /// # Ok::<(), fiatlux::Error>(())
    /// ```
    pub fn sample_counts(&self) -> Vec<u32> {
        raster::SAMPLE_COUNTS
            .into_iter()
            .filter(|&n| {
                self.multisampling
                    .counts
                    .contains(vk::SampleCountFlags::from_raw(n))
            })
            .collect()
    }

    /// Whether the device shades every sample on its own (the sampleRateShading feature),
    /// which [`crate::scene::Antialias::per_sample`] needs here.
    pub fn sample_shading(&self) -> bool {
        self.multisampling.sample_shading
    }

    /// Refuses an anti-aliasing setting the device cannot render: a count it does not offer
    /// (naming those it does), per-sample shading without sampleRateShading, or anything but
    /// the colour from a multi-sampled frame.
    fn check_antialias(&self, scene: &Scene, outputs: Outputs) -> Result<()> {
        let aa = scene.antialias;
        let offered = self.sample_counts();
        if !offered.contains(&aa.samples) {
            let list: Vec<String> = offered.iter().map(|n| n.to_string()).collect();
            return Err(Error::InvalidScene(format!(
                "the native baseline on {} renders {} samples per pixel, not {}",
                self.ctx.info.name,
                list.join(", "),
                aa.samples
            )));
        }
        if aa.per_sample && aa.samples > 1 && !self.multisampling.sample_shading {
            return Err(Error::InvalidScene(format!(
                "per-sample shading needs the sampleRateShading feature, which {} lacks",
                self.ctx.info.name
            )));
        }
        if aa.samples > 1 && outputs != Outputs::COLOR {
            return Err(Error::InvalidScene(
                "the native baseline's multi-sampled frames give the colour only \
                 (Outputs::COLOR); its depth and triangle ids are rendered at one sample"
                    .into(),
            ));
        }
        Ok(())
    }

    /// Builds the multi-sampled plain pass for the scene's setting unless it exists; a new
    /// one drops the target, whose framebuffer was made for the old one.
    fn prepare_msaa(&mut self, aa: crate::scene::Antialias) -> Result<()> {
        let per_sample = aa.per_sample && aa.samples > 1;
        if self
            .msaa
            .as_ref()
            .is_some_and(|m| (m.samples, m.per_sample) == (aa.samples, per_sample))
        {
            return Ok(());
        }
        let device = &self.ctx.device;
        // SAFETY: waiting for the device first guarantees the old pass, its pipelines and the
        // target's framebuffer are no longer in use; the new objects are stored at once (or
        // destroyed on error).
        unsafe {
            let _ = device.device_wait_idle();
            self.target = None;
            if let Some(old) = self.msaa.take() {
                old.destroy(device);
            }
            let render_pass = create_render_pass(device, false, aa.samples)?;
            let sampling = (aa.samples, per_sample);
            let pipelines =
                match create_pipelines(device, self.layout, render_pass, false, sampling) {
                    Ok(p) => p,
                    Err(e) => {
                        device.destroy_render_pass(render_pass, None);
                        return Err(e);
                    }
                };
            self.msaa = Some(MsaaPass {
                samples: aa.samples,
                per_sample,
                render_pass,
                pipelines,
            });
        }
        Ok(())
    }

    /// Renders a small scene with one-sided and two-sided materials, so that both pipelines
    /// have run once, and returns the wall time in milliseconds.  lavapipe compiles shader
    /// variants when they are first used; call this before timing frames.
    pub fn warm_up(&mut self) -> Result<f64> {
        let t = Instant::now();
        let mut scene = Scene::default_scene();
        scene.materials.push(Material {
            two_sided: true,
            ..Material::default()
        });
        if let Some(floor) = scene.objects.first_mut() {
            floor.material = scene.materials.len() - 1;
        }
        self.render(&scene, 64, 48)?;
        self.render_with(&scene, 64, 48, Outputs::COLOR)?;
        Ok(t.elapsed().as_secs_f64() * 1e3)
    }

    /// Renders one frame: colour, depth (z/w, `f32::INFINITY` where nothing is drawn) and the
    /// visible triangle's id per pixel, through the ids pass.  `stats.triangles_drawn` is not
    /// counted by this path (0) and `stats.stage_ms` is `None`; the frame's GPU time is
    /// `stats.gpu_ms`.
    pub fn render(&mut self, scene: &Scene, width: u32, height: u32) -> Result<Frame> {
        self.render_with(scene, width, height, Outputs::ALL)
    }

    /// Renders one frame with the buffers `outputs` asks for: [`Outputs::COLOR`] runs the
    /// plain pass (colour and depth attachments, as a user's pipeline; the benchmark's timed
    /// frames), anything more the ids pass of [`NativeRenderer::render`].
    ///
    /// With several samples per pixel (`scene.antialias`) the plain pass renders into
    /// multi-sampled colour and depth attachments and resolves the colour (the mean of the
    /// samples) into the image read back, at the end of the render pass, so the frame time
    /// includes the resolve.  The device's rasterizer places the samples (its standard
    /// positions where it reports standardSampleLocations) and shades once per pixel at the
    /// pixel centre, or per sample with `per_sample` (sample shading, minSampleShading 1).
    /// Only [`Outputs::COLOR`] is offered then (the ids pass stays single-sample, for the
    /// coverage comparison at one sample); a count the device does not render
    /// ([`NativeRenderer::sample_counts`]) is an error naming those it does.
    pub fn render_with(
        &mut self,
        scene: &Scene,
        width: u32,
        height: u32,
        outputs: Outputs,
    ) -> Result<Frame> {
        let ids = outputs != Outputs::COLOR;
        // No shadow maps here: the scene's limits and the frame's size only.
        crate::limits::check_scene(scene)?;
        crate::limits::check_resolution(width, height, self.ctx.info.max_viewport)?;
        self.check_antialias(scene, outputs)?;
        if scene.wireframe.is_some() {
            return Err(Error::InvalidScene(
                "the native baseline draws no wireframe; render this scene with the compute path"
                    .into(),
            ));
        }
        // Every object is drawn (the depth test and the rasterizer do the culling here), and
        // the geometry is uploaded each frame: the baseline is the plain graphics pipeline.
        let (geometry, vertices, indices, _) = Geometry::build(scene);
        let data = SceneData::new(scene, &geometry, Skips::NONE, width, height);
        self.upload(&data, &vertices, &indices)?;
        let samples = scene.antialias.samples;
        if samples > 1 {
            self.prepare_msaa(scene.antialias)?;
        }
        let msaa_samples = |t: &Target| t.msaa.as_ref().map_or(1, |m| m.samples);
        if self.target.as_ref().is_none_or(|t| {
            (t.width, t.height) != (width, height) || (samples > 1 && msaa_samples(t) != samples)
        }) {
            self.target = None;
            let msaa = self.msaa.as_ref().filter(|_| samples > 1);
            self.target = Some(Target::new(
                &self.ctx,
                self.render_passes,
                width,
                height,
                msaa,
            )?);
        }
        self.update_descriptors();
        self.record_and_submit(scene, &geometry, &data, ids)?;
        let gpu_ms = self.frame_ms();
        self.read_frame(scene, gpu_ms, outputs)
    }

    fn upload(&mut self, d: &SceneData, vertices: &[VertexIn], indices: &[u32]) -> Result<()> {
        let ctx = &self.ctx;
        let b = &mut self.buffers;
        let n = &mut b.allocations;
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let usage = |name, u| (name, u);
        let vertex = usage("native vertices", vk::BufferUsageFlags::VERTEX_BUFFER);
        upload(ctx, &mut b.vertices, n, vertex, vertices)?;
        let index = usage("native indices", vk::BufferUsageFlags::INDEX_BUFFER);
        upload(ctx, &mut b.indices, n, index, indices)?;
        let frame = usage("native frame", vk::BufferUsageFlags::UNIFORM_BUFFER);
        upload(ctx, &mut b.frame, n, frame, std::slice::from_ref(&d.frame))?;
        let objects = usage("native objects", storage);
        upload(ctx, &mut b.objects, n, objects, &d.objects)?;
        let materials = usage("native materials", storage);
        upload(ctx, &mut b.materials, n, materials, &d.materials)?;
        upload(
            ctx,
            &mut b.lights,
            n,
            usage("native lights", storage),
            &d.lights,
        )?;
        Ok(())
    }

    fn update_descriptors(&mut self) {
        let b = &self.buffers;
        let uniform = vk::DescriptorType::UNIFORM_BUFFER;
        let storage = vk::DescriptorType::STORAGE_BUFFER;
        let raw = |x: &Option<Buffer>| x.as_ref().expect("uploaded").raw;
        let bindings = [
            (NATIVE_BIND_FRAME, raw(&b.frame), uniform),
            (NATIVE_BIND_OBJECTS, raw(&b.objects), storage),
            (NATIVE_BIND_MATERIALS, raw(&b.materials), storage),
            (NATIVE_BIND_LIGHTS, raw(&b.lights), storage),
        ];
        // SAFETY: the set is not in use (the previous frame's fence was waited on) and every
        // buffer is alive.
        unsafe { write_descriptors(&self.ctx, self.set, &bindings) };
    }

    fn frame_ms(&self) -> Option<f64> {
        self.recorder.intervals_ms().map(|ms| ms[0])
    }

    /// The frame read back: colour, and what else `outputs` asks for (from the ids pass).
    fn read_frame(
        &mut self,
        scene: &Scene,
        gpu_ms: Option<f64>,
        outputs: Outputs,
    ) -> Result<Frame> {
        let t = self.target.as_mut().expect("target created");
        let (w, h) = (t.width, t.height);
        let pixels = w as usize * h as usize;
        let all = t.readback.bytes(if outputs == Outputs::COLOR {
            4 * pixels
        } else {
            12 * pixels
        })?;
        let (rgba, rest) = all.split_at(4 * pixels);
        let words = |b: &[u8]| -> Vec<u32> {
            b.chunks_exact(4)
                .map(|c| u32::from_le_bytes(c.try_into().expect("4-byte chunk")))
                .collect()
        };
        let (ids, depth) = if outputs == Outputs::COLOR {
            (Vec::new(), Vec::new())
        } else {
            let (id_bytes, depth_bytes) = rest.split_at(4 * pixels);
            let ids = words(id_bytes);
            let depth = if outputs.depth {
                ids.iter()
                    .zip(words(depth_bytes))
                    .map(|(&id, d)| {
                        if id == NO_TRIANGLE {
                            f32::INFINITY
                        } else {
                            f32::from_bits(d)
                        }
                    })
                    .collect()
            } else {
                Vec::new()
            };
            (if outputs.triangle { ids } else { Vec::new() }, depth)
        };
        let color = image::RgbaImage::from_raw(w, h, rgba.to_vec()).ok_or_else(|| {
            Error::Internal("the native colour image read back has the wrong size".into())
        })?;
        Ok(Frame {
            color,
            samples: 1,
            depth,
            triangle: ids,
            stats: FrameStats {
                triangles_in: scene.triangle_count() as u64,
                triangles_drawn: 0,
                bin_entries: 0,
                stage_ms: None,
                gpu_ms,
                ..Default::default()
            },
        })
    }
}

impl Drop for NativeRenderer {
    fn drop(&mut self) {
        let device = &self.ctx.device;
        // SAFETY: waiting for the device first guarantees nothing below is in use; the target
        // and buffers are dropped here too, before the context (an Arc, dropped last); null
        // handles are ignored by the destroy functions.
        unsafe {
            let _ = device.device_wait_idle();
            self.target = None;
            self.buffers = SceneBuffers::default();
            if let Some(m) = self.msaa.take() {
                m.destroy(device);
            }
            for (cull_back, two_sided) in self.pipelines {
                device.destroy_pipeline(cull_back, None);
                device.destroy_pipeline(two_sided, None);
            }
            for pass in self.render_passes {
                device.destroy_render_pass(pass, None);
            }
            device.destroy_descriptor_pool(self.pool, None);
            device.destroy_pipeline_layout(self.layout, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}
