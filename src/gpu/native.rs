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
use super::images::Image;
use super::pipeline::{pipeline_layout, set_layout, single_set};
use super::recorder::Recorder;
use super::scene_data::{Geometry, SceneData};
use super::Skips;
use crate::abi::*;
use crate::frame::{Frame, FrameStats, Outputs};
use crate::scene::{Material, Scene};
use crate::{raster, Error, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;
use std::time::Instant;

const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
const ID_FORMAT: vk::Format = vk::Format::R32_UINT;
const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// Timestamps per frame: before the render pass and after it.
const TIMESTAMPS: u32 = 2;

/// The attachments of one resolution, the framebuffers of both passes and the read-back
/// buffer.
struct Target {
    ctx: Arc<Context>,
    width: u32,
    height: u32,
    /// Colour and depth: the plain pass.
    plain: vk::Framebuffer,
    /// Colour, ids and depth: the ids pass.
    framebuffer: vk::Framebuffer,
    color: Image,
    id: Image,
    depth: Image,
    /// Colour, then ids, then depth: 4 bytes per pixel each.
    readback: Buffer,
    /// The multi-sampled attachments, when the frame has several samples per pixel.
    msaa: Option<MsaaTarget>,
}

impl Target {
    fn new(
        ctx: &Arc<Context>,
        passes: [vk::RenderPass; 2],
        width: u32,
        height: u32,
        msaa: Option<&MsaaPass>,
    ) -> Result<Self> {
        let image = |name, format, usage, aspect| {
            Image::new(ctx, name, format, usage, aspect, width, height)
        };
        let (attachment, aspect) = (
            vk::ImageUsageFlags::COLOR_ATTACHMENT,
            vk::ImageAspectFlags::COLOR,
        );
        let color = image("native colour", COLOR_FORMAT, attachment, aspect)?;
        let id = image("native triangle ids", ID_FORMAT, attachment, aspect)?;
        let depth = image(
            "native depth",
            DEPTH_FORMAT,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            vk::ImageAspectFlags::DEPTH,
        )?;
        let pixels = width as u64 * height as u64;
        let readback = Buffer::new(
            ctx,
            "native read-back",
            pixels * 12,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        let make_framebuffer = |pass: vk::RenderPass, views: &[vk::ImageView]| {
            let info = vk::FramebufferCreateInfo::default()
                .render_pass(pass)
                .attachments(views)
                .width(width)
                .height(height)
                .layers(1);
            // SAFETY: the views and the render pass are alive and compatible (same formats and
            // sample counts); the framebuffer is destroyed in Drop, before the images.
            unsafe { ctx.device.create_framebuffer(&info, None) }
                .map_err(vk_err("creating a native framebuffer"))
        };
        let plain = make_framebuffer(passes[0], &[color.view, depth.view])?;
        let framebuffer = match make_framebuffer(passes[1], &[color.view, id.view, depth.view]) {
            Ok(f) => f,
            Err(e) => {
                // SAFETY: just created, not in use.
                unsafe { ctx.device.destroy_framebuffer(plain, None) };
                return Err(e);
            }
        };
        let mut target = Target {
            ctx: ctx.clone(),
            width,
            height,
            plain,
            framebuffer,
            color,
            id,
            depth,
            readback,
            msaa: None,
        };
        if let Some(pass) = msaa {
            let n = vk::SampleCountFlags::from_raw(pass.samples);
            let ms_color = Image::multisampled(
                ctx,
                "native multi-sampled colour",
                COLOR_FORMAT,
                vk::ImageUsageFlags::COLOR_ATTACHMENT,
                vk::ImageAspectFlags::COLOR,
                (width, height),
                n,
            )?;
            let ms_depth = Image::multisampled(
                ctx,
                "native multi-sampled depth",
                DEPTH_FORMAT,
                vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
                vk::ImageAspectFlags::DEPTH,
                (width, height),
                n,
            )?;
            // Attachment order of the multi-sampled pass: colour, depth, resolve.
            let views = [ms_color.view, ms_depth.view, target.color.view];
            // On error `target` is dropped, which destroys the two framebuffers made above.
            let framebuffer = make_framebuffer(pass.render_pass, &views)?;
            target.msaa = Some(MsaaTarget {
                samples: pass.samples,
                framebuffer,
                _color: ms_color,
                _depth: ms_depth,
            });
        }
        Ok(target)
    }
}

impl Drop for Target {
    fn drop(&mut self) {
        // SAFETY: the renderer waits for its fence before replacing or dropping the target;
        // the images it refers to are dropped after this (field order).
        unsafe {
            self.ctx.device.destroy_framebuffer(self.plain, None);
            self.ctx.device.destroy_framebuffer(self.framebuffer, None);
            if let Some(m) = &self.msaa {
                self.ctx.device.destroy_framebuffer(m.framebuffer, None);
            }
        }
    }
}

/// The host-visible buffers the shaders read.
#[derive(Default)]
struct SceneBuffers {
    vertices: Option<Buffer>,
    indices: Option<Buffer>,
    frame: Option<Buffer>,
    objects: Option<Buffer>,
    materials: Option<Buffer>,
    lights: Option<Buffer>,
}

/// Keeps `slot` at least `size` bytes large and writes `data` to it.
fn upload<T: bytemuck::Pod>(
    ctx: &Arc<Context>,
    slot: &mut Option<Buffer>,
    name: &'static str,
    usage: vk::BufferUsageFlags,
    data: &[T],
) -> Result<()> {
    let size = std::mem::size_of_val(data) as u64;
    if slot.as_ref().is_none_or(|b| b.size < size) {
        // Drop the old buffer first so its memory can be reused.
        *slot = None;
        *slot = Some(Buffer::new(
            ctx,
            name,
            size,
            usage,
            MemoryLocation::CpuToGpu,
        )?);
    }
    slot.as_mut().expect("just created").write(data)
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
    /// The plain pass [0] (colour and depth) and the ids pass [1].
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

/// The plain pass at more than one sample per pixel: a render pass with multi-sampled colour
/// and depth attachments resolved into the single-sample colour image at the end of the
/// subpass (inside the timed render pass, as in a user's frame), and its two pipelines.
struct MsaaPass {
    samples: u32,
    per_sample: bool,
    render_pass: vk::RenderPass,
    /// Culling back faces, and culling nothing.
    pipelines: (vk::Pipeline, vk::Pipeline),
}

impl MsaaPass {
    /// # Safety
    /// Nothing may use the pass or its pipelines any more.
    unsafe fn destroy(&self, device: &ash::Device) {
        // SAFETY: forwarded to the caller; null handles are ignored.
        unsafe {
            device.destroy_pipeline(self.pipelines.0, None);
            device.destroy_pipeline(self.pipelines.1, None);
            device.destroy_render_pass(self.render_pass, None);
        }
    }
}

/// The multi-sampled attachments of a [`Target`] and their framebuffer (multi-sampled colour,
/// depth, and the target's single-sample colour as the resolve attachment).
struct MsaaTarget {
    samples: u32,
    framebuffer: vk::Framebuffer,
    _color: Image,
    _depth: Image,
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

    /// Creates every Vulkan object of the renderer.  On error the partially filled renderer
    /// is dropped, which destroys only the non-null handles.
    fn create_objects(&mut self) -> Result<()> {
        let device = &self.ctx.device;
        let vf = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let bindings = [
            (NATIVE_BIND_FRAME, vk::DescriptorType::UNIFORM_BUFFER, vf),
            (NATIVE_BIND_OBJECTS, vk::DescriptorType::STORAGE_BUFFER, vf),
            (
                NATIVE_BIND_MATERIALS,
                vk::DescriptorType::STORAGE_BUFFER,
                vk::ShaderStageFlags::FRAGMENT,
            ),
            (
                NATIVE_BIND_LIGHTS,
                vk::DescriptorType::STORAGE_BUFFER,
                vk::ShaderStageFlags::FRAGMENT,
            ),
        ];
        // SAFETY (this block): plain object creation on a valid device, every create info
        // refers to locals alive across its call; each handle is stored at once so Drop
        // destroys it should a later step fail.
        unsafe {
            self.set_layout = set_layout(device, &bindings, "native ")?;
            self.layout = pipeline_layout(
                device,
                self.set_layout,
                vf,
                std::mem::size_of::<NativePush>() as u32,
                "native ",
            )?;
            (self.pool, self.set) = single_set(device, self.set_layout, 1, 3, "native ")?;
            for ids in [false, true] {
                let pass = create_render_pass(device, ids, 1)?;
                self.render_passes[ids as usize] = pass;
                self.pipelines[ids as usize] =
                    create_pipelines(device, self.layout, pass, ids, SINGLE_SAMPLE)?;
            }
        }
        Ok(())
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
        scene.validate()?;
        raster::check_resolution(width, height, self.ctx.info.max_viewport)?;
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
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        upload(
            ctx,
            &mut b.vertices,
            "native vertices",
            vk::BufferUsageFlags::VERTEX_BUFFER,
            vertices,
        )?;
        upload(
            ctx,
            &mut b.indices,
            "native indices",
            vk::BufferUsageFlags::INDEX_BUFFER,
            indices,
        )?;
        upload(
            ctx,
            &mut b.frame,
            "native frame",
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            std::slice::from_ref(&d.frame),
        )?;
        upload(ctx, &mut b.objects, "native objects", storage, &d.objects)?;
        upload(
            ctx,
            &mut b.materials,
            "native materials",
            storage,
            &d.materials,
        )?;
        upload(ctx, &mut b.lights, "native lights", storage, &d.lights)?;
        Ok(())
    }

    fn update_descriptors(&mut self) {
        let b = &self.buffers;
        let slots = [
            (NATIVE_BIND_FRAME, &b.frame),
            (NATIVE_BIND_OBJECTS, &b.objects),
            (NATIVE_BIND_MATERIALS, &b.materials),
            (NATIVE_BIND_LIGHTS, &b.lights),
        ]
        .map(|(binding, buffer)| {
            let ty = if binding == NATIVE_BIND_FRAME {
                vk::DescriptorType::UNIFORM_BUFFER
            } else {
                vk::DescriptorType::STORAGE_BUFFER
            };
            (binding, buffer, ty)
        });
        let infos: Vec<_> = slots
            .iter()
            .map(|(_, buf, _)| {
                [vk::DescriptorBufferInfo::default()
                    .buffer(buf.as_ref().expect("uploaded").raw)
                    .offset(0)
                    .range(vk::WHOLE_SIZE)]
            })
            .collect();
        let writes: Vec<_> = slots
            .iter()
            .zip(&infos)
            .map(|((binding, _, ty), info)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(self.set)
                    .dst_binding(*binding)
                    .descriptor_type(*ty)
                    .buffer_info(info)
            })
            .collect();
        // SAFETY: the set is not in use (the previous frame's fence was waited on) and every
        // buffer is alive.
        unsafe { self.ctx.device.update_descriptor_sets(&writes, &[]) };
    }

    /// Records and runs the frame: the ids pass when `ids`, else the plain pass.
    fn record_and_submit(
        &mut self,
        scene: &Scene,
        geometry: &Geometry,
        d: &SceneData,
        ids: bool,
    ) -> Result<()> {
        let device = &self.ctx.device;
        let rec = &self.recorder;
        let cmd = rec.cmd;
        let t = self.target.as_ref().expect("target created");
        let (w, h) = (t.width, t.height);
        let bg = scene.background.to_array();
        let colour_clear = vk::ClearValue {
            color: vk::ClearColorValue { float32: bg },
        };
        let id_clear = vk::ClearValue {
            color: vk::ClearColorValue {
                uint32: [NO_TRIANGLE; 4],
            },
        };
        let depth_clear = vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        };
        let all_clears = [colour_clear, id_clear, depth_clear];
        let plain_clears = [colour_clear, depth_clear];
        // The multi-sampled pass: colour, depth, resolve (not cleared: every pixel is written).
        let msaa_clears = [colour_clear, depth_clear, colour_clear];
        let msaa = match (&self.msaa, &t.msaa) {
            (Some(p), Some(m)) if scene.antialias.samples > 1 && !ids => Some((p, m)),
            _ => None,
        };
        let (clears, framebuffer, pass, (cull_back, two_sided)): (&[vk::ClearValue], _, _, _) =
            if let Some((p, m)) = msaa {
                (&msaa_clears, m.framebuffer, p.render_pass, p.pipelines)
            } else if ids {
                (
                    &all_clears,
                    t.framebuffer,
                    self.render_passes[1],
                    self.pipelines[1],
                )
            } else {
                (
                    &plain_clears,
                    t.plain,
                    self.render_passes[0],
                    self.pipelines[0],
                )
            };
        let full = vk::Rect2D {
            offset: vk::Offset2D { x: 0, y: 0 },
            extent: vk::Extent2D {
                width: w,
                height: h,
            },
        };
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: w as f32,
            height: h as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        let pixels = w as u64 * h as u64;
        let copy = |aspect: vk::ImageAspectFlags, slot: u64| {
            vk::BufferImageCopy::default()
                .buffer_offset(slot * pixels * 4)
                .image_subresource(
                    vk::ImageSubresourceLayers::default()
                        .aspect_mask(aspect)
                        .layer_count(1),
                )
                .image_offset(vk::Offset3D::default())
                .image_extent(vk::Extent3D {
                    width: w,
                    height: h,
                    depth: 1,
                })
        };
        let all_copies = [
            (t.color.raw, copy(vk::ImageAspectFlags::COLOR, 0)),
            (t.id.raw, copy(vk::ImageAspectFlags::COLOR, 1)),
            (t.depth.raw, copy(vk::ImageAspectFlags::DEPTH, 2)),
        ];
        // The plain pass reads back its colour only.
        let copies = if ids {
            &all_copies[..]
        } else {
            &all_copies[..1]
        };
        let vertices = self.buffers.vertices.as_ref().expect("uploaded").raw;
        let indices = self.buffers.indices.as_ref().expect("uploaded").raw;
        // SAFETY (this block): standard command recording; every handle is alive until the
        // fence below is signalled, and the command buffer is not in use (fence waited on).
        unsafe {
            rec.begin("the native frame")?;
            rec.reset_stamps();
            rec.stamp(vk::PipelineStageFlags::TOP_OF_PIPE, 0);
            // Orders the previous frame's read-back copies (another submission, already
            // finished: the fence was waited on) before this frame's clears; on lavapipe it
            // also flushes the timestamp above out before the draws are binned (module docs).
            self.ctx.memory_barrier(
                cmd,
                (
                    vk::PipelineStageFlags::TRANSFER,
                    vk::AccessFlags::TRANSFER_READ,
                ),
                (
                    vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
                        | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS
                        | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS,
                    vk::AccessFlags::COLOR_ATTACHMENT_WRITE
                        | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE,
                ),
            );
            device.cmd_begin_render_pass(
                cmd,
                &vk::RenderPassBeginInfo::default()
                    .render_pass(pass)
                    .framebuffer(framebuffer)
                    .render_area(full)
                    .clear_values(clears),
                vk::SubpassContents::INLINE,
            );
            device.cmd_set_viewport(cmd, 0, &[viewport]);
            device.cmd_set_scissor(cmd, 0, &[full]);
            device.cmd_bind_vertex_buffers(cmd, 0, &[vertices], &[0]);
            device.cmd_bind_index_buffer(cmd, indices, 0, vk::IndexType::UINT32);
            device.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout,
                0,
                &[self.set],
                &[],
            );
            let mut bound = vk::Pipeline::null();
            let mut first_triangle = 0u32;
            for (i, o) in scene.objects.iter().enumerate() {
                let count = o.mesh.triangles.len() as u32;
                if count > 0 {
                    let pipeline = if d.objects[i].flags & OBJECT_CULL_BACK != 0 {
                        cull_back
                    } else {
                        two_sided
                    };
                    if pipeline != bound {
                        device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
                        bound = pipeline;
                    }
                    let push = NativePush {
                        object: i as u32,
                        first_triangle,
                        ..Default::default()
                    };
                    device.cmd_push_constants(
                        cmd,
                        self.layout,
                        vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                        0,
                        bytemuck::bytes_of(&push),
                    );
                    // The indices already hold the base vertex of the object's stored mesh;
                    // instances draw the same stored triangles.
                    let stored = geometry.objects[i].stored_triangle;
                    device.cmd_draw_indexed(cmd, 3 * count, 1, 3 * stored, 0, 0);
                }
                first_triangle += count;
            }
            device.cmd_end_render_pass(cmd);
            rec.stamp(vk::PipelineStageFlags::BOTTOM_OF_PIPE, 1);
            // The render pass's own dependency already orders the attachment writes before
            // the copies; this barrier repeats it so that lavapipe flushes the timestamp above
            // now rather than after the copies (module docs).
            self.ctx.memory_barrier(
                cmd,
                (
                    vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
                        | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS,
                    vk::AccessFlags::COLOR_ATTACHMENT_WRITE
                        | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE,
                ),
                (
                    vk::PipelineStageFlags::TRANSFER,
                    vk::AccessFlags::TRANSFER_READ,
                ),
            );
            for (image, region) in copies {
                device.cmd_copy_image_to_buffer(
                    cmd,
                    *image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    t.readback.raw,
                    std::slice::from_ref(region),
                );
            }
            self.ctx.memory_barrier(
                cmd,
                (
                    vk::PipelineStageFlags::TRANSFER,
                    vk::AccessFlags::TRANSFER_WRITE,
                ),
                (vk::PipelineStageFlags::HOST, vk::AccessFlags::HOST_READ),
            );
            rec.submit("the native frame")
        }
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

/// Colour (and with `ids` the triangle id) as colour attachments, depth; all cleared, all kept
/// for the copies.  With `samples > 1` (never with `ids`): multi-sampled colour and depth,
/// cleared and discarded, and a third, single-sample colour attachment that the subpass
/// resolves the colour into, kept for the copy.
fn create_render_pass(device: &ash::Device, ids: bool, samples: u32) -> Result<vk::RenderPass> {
    let msaa = samples > 1;
    let ms = vk::SampleCountFlags::from_raw(samples);
    let discard = if msaa {
        vk::AttachmentStoreOp::DONT_CARE
    } else {
        vk::AttachmentStoreOp::STORE
    };
    let attachment = |format: vk::Format| {
        vk::AttachmentDescription::default()
            .format(format)
            .samples(ms)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(discard)
            .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
            .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
            // The previous contents are cleared anyway.
            .initial_layout(vk::ImageLayout::UNDEFINED)
            .final_layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL)
    };
    // Attachment order: colour, [ids,] depth.
    let mut attachments = vec![attachment(COLOR_FORMAT)];
    if ids {
        attachments.push(attachment(ID_FORMAT));
    }
    attachments.push(attachment(DEPTH_FORMAT));
    if msaa {
        attachments[0] = attachments[0].final_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL);
        attachments[1] =
            attachments[1].final_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
        // The resolve target: every pixel is written by the resolve.
        attachments.push(
            attachment(COLOR_FORMAT)
                .samples(vk::SampleCountFlags::TYPE_1)
                .load_op(vk::AttachmentLoadOp::DONT_CARE)
                .store_op(vk::AttachmentStoreOp::STORE),
        );
    }
    let color_ref = |attachment: u32| vk::AttachmentReference {
        attachment,
        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
    };
    let color_refs = if ids {
        vec![color_ref(0), color_ref(1)]
    } else {
        vec![color_ref(0)]
    };
    let depth_ref = vk::AttachmentReference {
        attachment: if ids { 2 } else { 1 },
        layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
    };
    let resolve_refs = [color_ref(2)];
    let mut subpass = vk::SubpassDescription::default()
        .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
        .color_attachments(&color_refs)
        .depth_stencil_attachment(&depth_ref);
    if msaa {
        subpass = subpass.resolve_attachments(&resolve_refs);
    }
    let subpasses = [subpass];
    let attachment_stages = vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
        | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS
        | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS;
    let attachment_writes =
        vk::AccessFlags::COLOR_ATTACHMENT_WRITE | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE;
    let dependencies = [
        // The previous frame's copies read these images: its reads before our layout
        // transitions and clears.
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(vk::PipelineStageFlags::TRANSFER)
            .dst_stage_mask(attachment_stages)
            .src_access_mask(vk::AccessFlags::empty())
            .dst_access_mask(attachment_writes | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ),
        // Our attachment writes (and the transitions to TRANSFER_SRC) before the copies.
        vk::SubpassDependency::default()
            .src_subpass(0)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(attachment_stages)
            .dst_stage_mask(vk::PipelineStageFlags::TRANSFER)
            .src_access_mask(attachment_writes)
            .dst_access_mask(vk::AccessFlags::TRANSFER_READ),
    ];
    let info = vk::RenderPassCreateInfo::default()
        .attachments(&attachments)
        .subpasses(&subpasses)
        .dependencies(&dependencies);
    // SAFETY: valid device; the create info refers to locals alive across the call.
    unsafe { device.create_render_pass(&info, None) }
        .map_err(vk_err("creating the native render pass"))
}

/// One sample per pixel, shaded once.
const SINGLE_SAMPLE: (u32, bool) = (1, false);

/// The two graphics pipelines of a pass (the ids pass with `ids`): culling back faces, and
/// culling nothing; `(samples, per_sample)` as the pass's attachments have them, with sample
/// shading (every sample shaded) when `per_sample`.
fn create_pipelines(
    device: &ash::Device,
    layout: vk::PipelineLayout,
    render_pass: vk::RenderPass,
    ids: bool,
    (samples, per_sample): (u32, bool),
) -> Result<(vk::Pipeline, vk::Pipeline)> {
    let read = |name: &str, spirv: &[u8]| {
        ash::util::read_spv(&mut std::io::Cursor::new(spirv))
            .map_err(|e| Error::Internal(format!("the SPIR-V of {name} does not parse: {e}")))
    };
    let vert_code = read("native.vert", super::shaders::NATIVE_VERT)?;
    let frag_code = if ids {
        read("native_ids.frag", super::shaders::NATIVE_IDS_FRAG)?
    } else {
        read("native.frag", super::shaders::NATIVE_FRAG)?
    };
    // SAFETY: the SPIR-V was produced by shaderc at build time for Vulkan 1.2.
    let vert = unsafe {
        device.create_shader_module(
            &vk::ShaderModuleCreateInfo::default().code(&vert_code),
            None,
        )
    }
    .map_err(vk_err("creating the shader module native.vert"))?;
    // SAFETY: as above; the vertex module is destroyed if this fails.
    let frag = match unsafe {
        device.create_shader_module(
            &vk::ShaderModuleCreateInfo::default().code(&frag_code),
            None,
        )
    } {
        Ok(m) => m,
        Err(e) => {
            // SAFETY: the module is not used by anything yet.
            unsafe { device.destroy_shader_module(vert, None) };
            return Err(vk_err("creating the shader module native.frag")(e));
        }
    };
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vert)
            .name(c"main"),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(frag)
            .name(c"main"),
    ];
    // VertexIn: object-space position at offset 0, normal at 16 (src/abi_defs.rs).
    let vertex_bindings = [vk::VertexInputBindingDescription {
        binding: 0,
        stride: std::mem::size_of::<VertexIn>() as u32,
        input_rate: vk::VertexInputRate::VERTEX,
    }];
    let vertex_attributes = [
        vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: std::mem::offset_of!(VertexIn, px) as u32,
        },
        vk::VertexInputAttributeDescription {
            location: 1,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: std::mem::offset_of!(VertexIn, nx) as u32,
        },
    ];
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(&vertex_bindings)
        .vertex_attribute_descriptions(&vertex_attributes);
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    let raster = |cull: vk::CullModeFlags| {
        vk::PipelineRasterizationStateCreateInfo::default()
            // Depth clip on (no clamp): the compute path clips at the near and far planes.
            .depth_clamp_enable(false)
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(cull)
            // Same triangles front-facing as in the contract: see the module docs.
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0)
    };
    let raster_cull = raster(vk::CullModeFlags::BACK);
    let raster_none = raster(vk::CullModeFlags::NONE);
    // minSampleShading 1: every sample gets its own fragment shader invocation.
    let multisample = vk::PipelineMultisampleStateCreateInfo::default()
        .rasterization_samples(vk::SampleCountFlags::from_raw(samples))
        .sample_shading_enable(per_sample)
        .min_sample_shading(if per_sample { 1.0 } else { 0.0 });
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        .depth_compare_op(vk::CompareOp::LESS);
    let blend_attachments = [vk::PipelineColorBlendAttachmentState::default()
        .blend_enable(false)
        .color_write_mask(vk::ColorComponentFlags::RGBA); 2];
    let blend_attachments = &blend_attachments[..if ids { 2 } else { 1 }];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(blend_attachments);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let base = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&assembly)
        .viewport_state(&viewport)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout)
        .render_pass(render_pass)
        .subpass(0);
    let infos = [
        base.rasterization_state(&raster_cull),
        base.rasterization_state(&raster_none),
    ];
    // SAFETY: every create info refers to locals alive across the call; the modules may be
    // destroyed once the pipelines exist.
    let result =
        unsafe { device.create_graphics_pipelines(vk::PipelineCache::null(), &infos, None) };
    // SAFETY: pipeline creation is over; nothing else uses the modules.
    unsafe {
        device.destroy_shader_module(vert, None);
        device.destroy_shader_module(frag, None);
    }
    match result {
        Ok(p) => Ok((p[0], p[1])),
        Err((partial, e)) => {
            for p in partial {
                // SAFETY: unused pipelines (null handles are ignored).
                unsafe { device.destroy_pipeline(p, None) };
            }
            Err(vk_err("creating the native graphics pipelines")(e))
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_layout_matches_the_shader() {
        // native.vert reads the position at location 0 and the normal at location 1.
        assert_eq!(std::mem::offset_of!(VertexIn, px), 0);
        assert_eq!(std::mem::offset_of!(VertexIn, nx), 16);
        assert_eq!(std::mem::size_of::<VertexIn>(), 32);
    }
}
