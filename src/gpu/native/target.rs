//! The render target of the native baseline: the attachments of one resolution, their
//! framebuffers and the read-back buffer.

use crate::gpu::buffer::Buffer;
use crate::gpu::context::{vk_err, Context};
use crate::gpu::images::Image;
use crate::Result;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::passes::MsaaPass;

pub(super) const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
pub(super) const ID_FORMAT: vk::Format = vk::Format::R32_UINT;
pub(super) const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The attachments of one resolution, the framebuffers of both passes and the read-back
/// buffer.
pub(super) struct Target {
    ctx: Arc<Context>,
    pub(super) width: u32,
    pub(super) height: u32,
    /// Colour and depth: the plain pass.
    pub(super) plain: vk::Framebuffer,
    /// Colour, ids and depth: the ids pass.
    pub(super) framebuffer: vk::Framebuffer,
    pub(super) color: Image,
    pub(super) id: Image,
    pub(super) depth: Image,
    /// Colour, then ids, then depth: 4 bytes per pixel each.
    pub(super) readback: Buffer,
    /// The multi-sampled attachments, when the frame has several samples per pixel.
    pub(super) msaa: Option<MsaaTarget>,
}

impl Target {
    pub(super) fn new(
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

/// The multi-sampled attachments of a [`Target`] and their framebuffer (multi-sampled colour,
/// depth, and the target's single-sample colour as the resolve attachment).
pub(super) struct MsaaTarget {
    pub(super) samples: u32,
    pub(super) framebuffer: vk::Framebuffer,
    _color: Image,
    _depth: Image,
}
