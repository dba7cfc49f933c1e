//! The native baseline's render passes and the recording of one frame through them.

use super::target::{COLOR_FORMAT, DEPTH_FORMAT, ID_FORMAT};
use super::NativeRenderer;
use crate::abi::*;
use crate::gpu::context::vk_err;
use crate::gpu::scene_data::{Geometry, SceneData};
use crate::scene::Scene;
use crate::Result;
use ash::vk;

/// The plain pass at more than one sample per pixel: a render pass with multi-sampled colour
/// and depth attachments resolved into the single-sample colour image at the end of the
/// subpass (inside the timed render pass, as in a user's frame), and its two pipelines.
pub(super) struct MsaaPass {
    pub(super) samples: u32,
    pub(super) per_sample: bool,
    pub(super) render_pass: vk::RenderPass,
    /// Culling back faces, and culling nothing.
    pub(super) pipelines: (vk::Pipeline, vk::Pipeline),
}

impl MsaaPass {
    /// # Safety
    /// Nothing may use the pass or its pipelines any more.
    pub(super) unsafe fn destroy(&self, device: &ash::Device) {
        // SAFETY: forwarded to the caller; null handles are ignored.
        unsafe {
            device.destroy_pipeline(self.pipelines.0, None);
            device.destroy_pipeline(self.pipelines.1, None);
            device.destroy_render_pass(self.render_pass, None);
        }
    }
}

impl NativeRenderer {
    /// Records and runs the frame: the ids pass when `ids`, else the plain pass.
    pub(super) fn record_and_submit(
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
}

/// Colour (and with `ids` the triangle id) as colour attachments, depth; all cleared, all kept
/// for the copies.  With `samples > 1` (never with `ids`): multi-sampled colour and depth,
/// cleared and discarded, and a third, single-sample colour attachment that the subpass
/// resolves the colour into, kept for the copy.
pub(super) fn create_render_pass(
    device: &ash::Device,
    ids: bool,
    samples: u32,
) -> Result<vk::RenderPass> {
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
