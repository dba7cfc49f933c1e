//! Device memory from gpu-allocator, bound to one buffer or image: the one place where both
//! are allocated and bound, and where the memory goes back to the allocator.

use super::context::{vk_err, Context};
use super::memory_types::Purpose;
use crate::{Error, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// One allocation, bound to the object it was made for; freed on drop.
pub(crate) struct Memory {
    ctx: Arc<Context>,
    allocation: Option<Allocation>,
}

impl Memory {
    /// Allocates memory meeting `requirements` for the purpose `location` names (shader
    /// memory, upload or read-back: [`Purpose`]) and binds it with `bind`
    /// (`vkBindBufferMemory` or `vkBindImageMemory` of the object).  `what` names the object
    /// in errors; `linear` is false for optimally tiled images.  On a failed bind the memory is
    /// freed again.
    pub(crate) fn bind(
        ctx: &Arc<Context>,
        name: &str,
        what: &str,
        requirements: vk::MemoryRequirements,
        location: MemoryLocation,
        linear: bool,
        bind: impl FnOnce(vk::DeviceMemory, u64) -> ash::prelude::VkResult<()>,
    ) -> Result<Memory> {
        // The memory type is ours to choose (gpu/memory_types.rs); restricted to it, with no
        // location of its own, gpu-allocator allocates from exactly that type.
        let purpose = match location {
            MemoryLocation::CpuToGpu => Purpose::Upload,
            MemoryLocation::GpuToCpu => Purpose::Readback,
            _ => Purpose::DeviceWritten,
        };
        let choice = ctx
            .memory_types
            .choose(purpose, &requirements)
            .map_err(|e| match e {
                Error::Memory { message, .. } => Error::Memory {
                    context: what.to_string(),
                    message,
                },
                other => other,
            })?;
        let allocation = ctx
            .allocator
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .allocate(&AllocationCreateDesc {
                name,
                requirements: choice.restrict(requirements),
                location: MemoryLocation::Unknown,
                linear,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|e| Error::Memory {
                context: what.to_string(),
                message: e.to_string(),
            })?;
        let (memory, offset) = (
            // SAFETY: the allocation is alive (it is owned right here).
            unsafe { allocation.memory() },
            allocation.offset(),
        );
        // The Memory owns the allocation before the bind, so a failed bind frees it.
        let owned = Memory {
            ctx: ctx.clone(),
            allocation: Some(allocation),
        };
        bind(memory, offset).map_err(vk_err(format!("binding memory of {what}")))?;
        Ok(owned)
    }

    /// The host mapping, for memory in a host-visible location.
    pub(crate) fn mapped_slice_mut(&mut self) -> Option<&mut [u8]> {
        self.allocation.as_mut().and_then(|a| a.mapped_slice_mut())
    }
}

impl Drop for Memory {
    fn drop(&mut self) {
        if let Some(a) = self.allocation.take() {
            let _ = self
                .ctx
                .allocator
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .free(a);
        }
    }
}
