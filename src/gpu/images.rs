//! 2D images with their memory and view (the native baseline's attachments, single- or
//! multi-sampled).

use super::context::{vk_err, Context};
use super::memory::Memory;
use crate::Result;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// A 2D image with its memory and view; freed on drop.
pub(crate) struct Image {
    ctx: Arc<Context>,
    pub(crate) raw: vk::Image,
    pub(crate) view: vk::ImageView,
    memory: Option<Memory>,
}

impl Image {
    /// A single-sample image.
    pub(crate) fn new(
        ctx: &Arc<Context>,
        name: &'static str,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
        width: u32,
        height: u32,
    ) -> Result<Self> {
        let one = vk::SampleCountFlags::TYPE_1;
        Self::multisampled(ctx, name, format, usage, aspect, (width, height), one)
    }

    /// An image of `samples` samples per pixel (a multi-sampled attachment when more than
    /// one: it is resolved, never copied, so it is not a transfer source).
    pub(crate) fn multisampled(
        ctx: &Arc<Context>,
        name: &'static str,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
        (width, height): (u32, u32),
        samples: vk::SampleCountFlags,
    ) -> Result<Self> {
        let device = &ctx.device;
        let usage = if samples == vk::SampleCountFlags::TYPE_1 {
            usage | vk::ImageUsageFlags::TRANSFER_SRC
        } else {
            usage
        };
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width,
                height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid device and create info; the image is destroyed in Drop (or below).
        let raw = unsafe { device.create_image(&info, None) }
            .map_err(vk_err(format!("creating image {name} ({width}x{height})")))?;
        let mut image = Image {
            ctx: ctx.clone(),
            raw,
            view: vk::ImageView::null(),
            memory: None,
        };
        // SAFETY: `raw` was just created from this device.
        let requirements = unsafe { device.get_image_memory_requirements(raw) };
        let what = format!("image {name} ({width}x{height})");
        let memory = Memory::bind(
            ctx,
            name,
            &what,
            requirements,
            MemoryLocation::GpuOnly,
            false,
            |m, o| {
                // SAFETY: memory and offset come from an allocation made for these
                // requirements, and the image has no memory bound yet.
                unsafe { device.bind_image_memory(raw, m, o) }
            },
        )?;
        image.memory = Some(memory);
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(
                vk::ImageSubresourceRange::default()
                    .aspect_mask(aspect)
                    .level_count(1)
                    .layer_count(1),
            );
        // SAFETY: the image is valid and bound to memory; the view is destroyed in Drop.
        image.view = unsafe { device.create_image_view(&view_info, None) }
            .map_err(vk_err(format!("creating the view of image {name}")))?;
        Ok(image)
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: the owner waits for its fence (or the device) before dropping images, so the
        // GPU no longer uses this one; null handles are ignored by the destroy functions.  The
        // memory is freed after the image (field drop).
        unsafe {
            self.ctx.device.destroy_image_view(self.view, None);
            self.ctx.device.destroy_image(self.raw, None);
        }
    }
}
