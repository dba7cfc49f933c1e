//! Storage buffers backed by gpu-allocator.

use super::context::{vk_err, Context};
use super::memory::Memory;
use crate::{Error, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// A buffer and its memory; freed on drop.
pub struct Buffer {
    ctx: Arc<Context>,
    pub(crate) raw: vk::Buffer,
    memory: Memory,
    /// Size in bytes.
    pub size: u64,
    name: &'static str,
    /// The device address, for buffers created with `SHADER_DEVICE_ADDRESS` usage.
    address: Option<u64>,
    /// Unique among the buffers of the process: a descriptor set that was written with this
    /// id still points at this buffer.
    pub(crate) id: u64,
}

/// The next [`Buffer::id`].
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl Buffer {
    /// Creates a buffer of at least `size` bytes (never zero: Vulkan forbids empty buffers).
    pub fn new(
        ctx: &Arc<Context>,
        name: &'static str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Self> {
        let size = size.max(16).next_multiple_of(16);
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage | vk::BufferUsageFlags::TRANSFER_DST | vk::BufferUsageFlags::TRANSFER_SRC)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        let device = &ctx.device;
        // SAFETY: valid device and create info.
        let raw = unsafe { device.create_buffer(&info, None) }
            .map_err(vk_err(format!("creating buffer {name} ({size} bytes)")))?;
        // SAFETY: `raw` was just created from this device.
        let requirements = unsafe { device.get_buffer_memory_requirements(raw) };
        let what = format!("buffer {name} ({size} bytes)");
        let memory = Memory::bind(ctx, name, &what, requirements, location, true, |m, o| {
            // SAFETY: memory and offset come from an allocation made for these requirements,
            // and the buffer has no memory bound yet.
            unsafe { device.bind_buffer_memory(raw, m, o) }
        });
        match memory {
            Ok(memory) => {
                let address = usage
                    .contains(vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS)
                    .then(|| {
                        let info = vk::BufferDeviceAddressInfo::default().buffer(raw);
                        // SAFETY: the buffer is alive and bound to memory allocated with the
                        // device-address flag (the allocator is created with
                        // buffer_device_address).
                        unsafe { device.get_buffer_device_address(&info) }
                    });
                Ok(Buffer {
                    ctx: ctx.clone(),
                    raw,
                    memory,
                    size,
                    name,
                    address,
                    id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
                })
            }
            Err(e) => {
                // SAFETY: the buffer has no memory bound and is not in use.
                unsafe { device.destroy_buffer(raw, None) };
                Err(e)
            }
        }
    }

    /// The buffer's device address, for shaders that reach it through a buffer reference;
    /// `None` unless it was created with `SHADER_DEVICE_ADDRESS` usage.
    pub fn address(&self) -> Option<u64> {
        self.address
    }

    fn mapped(&mut self) -> Result<&mut [u8]> {
        let name = self.name;
        self.memory.mapped_slice_mut().ok_or_else(|| Error::Memory {
            context: format!("buffer {name}"),
            message: "not host visible".into(),
        })
    }

    /// Copies `data` to the start of a host-visible buffer.
    pub fn write<T: bytemuck::Pod>(&mut self, data: &[T]) -> Result<()> {
        self.write_at(0, data)
    }

    /// Copies `data` to byte `offset` of a host-visible buffer.
    pub fn write_at<T: bytemuck::Pod>(&mut self, offset: usize, data: &[T]) -> Result<()> {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let dst = self.mapped()?;
        dst[offset..offset + bytes.len()].copy_from_slice(bytes);
        Ok(())
    }

    /// The first `len` bytes of a host-visible buffer, in place.
    pub fn bytes(&mut self, len: usize) -> Result<&[u8]> {
        Ok(&self.mapped()?[..len])
    }

    /// Reads `count` values from the start of a host-visible buffer.
    pub fn read<T: bytemuck::Pod>(&mut self, count: usize) -> Result<Vec<T>> {
        let src = self.mapped()?;
        let n = count * std::mem::size_of::<T>();
        let mut out = vec![T::zeroed(); count];
        bytemuck::cast_slice_mut::<T, u8>(&mut out).copy_from_slice(&src[..n]);
        Ok(out)
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: the renderer waits for its fence before dropping buffers, so the GPU no longer
        // uses this one; its memory is freed after it (field drop).
        unsafe { self.ctx.device.destroy_buffer(self.raw, None) };
    }
}
