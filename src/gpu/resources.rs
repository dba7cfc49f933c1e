//! The resource set: the buffers of the compute stages, their growth, the descriptor sets that
//! point at them, the frame's upload copies and its read-back.
//!
//! Buffers are keyed by binding (`BIND_*`).  The per-frame buffers and the stored geometry are
//! owned here; textures and shadow maps own theirs ([`super::textures`], [`super::shadows`]) and
//! lend them to the descriptor sets through a [`BindingTable`].  Every buffer is kept while it
//! is large enough ([`grow`], the one growth rule of both renderers).
//!
//! Memory: whatever the shaders write lives in device-local memory.  Uploads reach it through
//! copies from one host-visible staging buffer ([`Uploads`]) recorded in the frame's own
//! command buffer.  The host reads the frame's outputs in place where the device's memory is
//! host visible ([`super::DeviceInfo::unified_memory`]), else from one copy into host-visible
//! memory at the end of the frame ([`ReadBack`]).

use super::buffer::Buffer;
use super::context::Context;
use super::pipeline;
use super::plan::Placement;
use crate::abi::*;
use crate::frame::Frame;
use crate::{Error, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Makes `slot` hold a buffer of at least `size` bytes, creating one only when the buffer it
/// holds is too small, or when `shrink` says it is too large to keep; returns whether it
/// created one.  The old buffer is dropped first so that its memory can be reused.
#[allow(clippy::too_many_arguments)]
pub(crate) fn grow(
    ctx: &Arc<Context>,
    slot: &mut Option<Buffer>,
    name: &'static str,
    size: u64,
    usage: vk::BufferUsageFlags,
    location: MemoryLocation,
    shrink: impl Fn(&Buffer) -> bool,
    allocations: &mut u64,
) -> Result<bool> {
    if slot.as_ref().is_some_and(|b| b.size >= size && !shrink(b)) {
        return Ok(false);
    }
    *slot = None;
    *slot = Some(Buffer::new(ctx, name, size, usage, location)?);
    *allocations += 1;
    Ok(true)
}

/// Usage flags of the buffer of binding `b` (transfers are added by [`Buffer::new`]).
fn usage(b: u32) -> vk::BufferUsageFlags {
    if pipeline::is_uniform(b) {
        vk::BufferUsageFlags::UNIFORM_BUFFER
    } else if b == BIND_COUNTERS {
        vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::INDIRECT_BUFFER
    } else if pipeline::is_addressed(b) {
        vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS
    } else {
        vk::BufferUsageFlags::STORAGE_BUFFER
    }
}

/// The buffers this set owns, by binding, and what it needs to create them.
pub(super) struct Resources {
    ctx: Arc<Context>,
    slots: Vec<Option<Buffer>>,
    /// Device buffers created so far (by this set and the components it counts for).
    pub(super) allocations: u64,
    /// The storage-buffer binding limit in force.
    pub(super) binding_range: u64,
    /// Whether the host reads the outputs in place (see the module docs).
    pub(super) read_in_place: bool,
}

impl Resources {
    pub(super) fn new(ctx: &Arc<Context>) -> Self {
        Resources {
            ctx: ctx.clone(),
            slots: (0..BINDING_COUNT).map(|_| None).collect(),
            allocations: 0,
            binding_range: ctx.info.max_storage_buffer_range,
            read_in_place: ctx.info.unified_memory,
        }
    }

    /// The limit on one buffer of binding `b`: one binding's range, or the largest allocation
    /// for buffers the addressed variant reaches by address.
    pub(super) fn limit(&self, b: u32) -> (u64, &'static str) {
        if pipeline::is_addressed(b) {
            (self.ctx.info.max_allocation, "largest allocation")
        } else {
            (self.binding_range, "storage buffer limit")
        }
    }

    /// Makes binding `b` hold a buffer of at least `size` bytes placed as `placement`.
    pub(super) fn ensure(
        &mut self,
        b: u32,
        name: &'static str,
        size: u64,
        placement: Placement,
    ) -> Result<()> {
        let mut slot = self.slots[b as usize].take();
        let result = self.ensure_lent(&mut slot, b, name, size, placement);
        self.slots[b as usize] = slot;
        result
    }

    /// [`Resources::ensure`] for a buffer a component owns and lends to binding `b`
    /// ([`BindingTable::with`]): the same limit, usage, placement and growth rule, counted
    /// with this set's allocations.
    pub(super) fn ensure_lent(
        &mut self,
        slot: &mut Option<Buffer>,
        b: u32,
        name: &'static str,
        size: u64,
        placement: Placement,
    ) -> Result<()> {
        let (limit, what) = self.limit(b);
        if size > limit {
            return Err(Error::InvalidScene(format!(
                "buffer {name} needs {size} bytes, more than the device's {what} of {limit} \
                 bytes; reduce the triangle count or the resolution"
            )));
        }
        let location = match placement {
            Placement::Output if self.read_in_place => MemoryLocation::GpuToCpu,
            _ => MemoryLocation::GpuOnly,
        };
        // A buffer larger than one binding is not kept for a frame that needs no more than
        // one: it would put the frame on the addressed variant (slower on lavapipe) only
        // because an earlier scene was larger.
        let range = self.binding_range;
        grow(
            &self.ctx,
            slot,
            name,
            size,
            usage(b),
            location,
            |old| old.size > range && size <= range,
            &mut self.allocations,
        )?;
        Ok(())
    }

    /// The buffer of binding `b`, created by [`Resources::ensure`].
    pub(super) fn get(&self, b: u32) -> &Buffer {
        self.slots[b as usize]
            .as_ref()
            .expect("buffer created by ensure")
    }

    /// The host mapping of binding `b`'s buffer.
    pub(super) fn get_mut(&mut self, b: u32) -> &mut Buffer {
        self.slots[b as usize]
            .as_mut()
            .expect("buffer created by ensure")
    }

    /// Bytes of device memory in this set's buffers.
    pub(super) fn bytes(&self) -> u64 {
        self.slots.iter().flatten().map(|b| b.size).sum()
    }

    /// Raster triangles the raster buffer holds now (0 before the first frame).
    pub(super) fn raster_capacity(&self) -> u32 {
        let bytes = self.slots[BIND_RASTER as usize]
            .as_ref()
            .map_or(0, |b| b.size);
        (bytes / size_of::<RasterTri>() as u64).min(u32::MAX as u64) as u32
    }

    pub(super) fn ctx(&self) -> &Arc<Context> {
        &self.ctx
    }
}

/// Every binding's buffer, gathered from its owners: for the descriptor sets and the device
/// addresses of the addressed variant.
pub(super) struct BindingTable<'a> {
    buffers: Vec<Option<&'a Buffer>>,
}

impl<'a> BindingTable<'a> {
    /// The set's own buffers.
    pub(super) fn new(resources: &'a Resources) -> Self {
        BindingTable {
            buffers: resources.slots.iter().map(Option::as_ref).collect(),
        }
    }

    /// Adds a component's buffers: (binding, buffer).
    pub(super) fn with(mut self, lent: impl IntoIterator<Item = (u32, &'a Buffer)>) -> Self {
        for (b, buffer) in lent {
            self.buffers[b as usize] = Some(buffer);
        }
        self
    }

    fn get(&self, b: u32) -> Result<&'a Buffer> {
        self.buffers[b as usize]
            .ok_or_else(|| Error::Internal(format!("binding {b} has no buffer")))
    }

    /// The device address of binding `b`'s buffer (0 where it has none: a variant that binds
    /// the buffer never reads it).
    pub(super) fn address(&self, b: u32) -> u64 {
        self.buffers[b as usize]
            .and_then(Buffer::address)
            .unwrap_or(0)
    }

    /// Whether some buffer of the [`pipeline::ADDRESSED`] set exceeds `range`: the frame then
    /// needs the addressed variant.
    pub(super) fn needs_addresses(&self, range: u64) -> bool {
        pipeline::ADDRESSED
            .iter()
            .any(|&b| self.buffers[b as usize].is_some_and(|x| x.size > range))
    }
}

/// Which buffers each variant's descriptor set points at, so that a set is written again only
/// when one of its buffers was replaced.
#[derive(Default)]
pub(super) struct Descriptors {
    /// Per variant (bound, addressed): the [`Buffer::id`] of each binding it was written with.
    written: [Vec<u64>; 2],
}

impl Descriptors {
    /// Points `set` (of the variant `addressed`) at the buffers of `table`, unless it already
    /// does.
    pub(super) fn update(
        &mut self,
        ctx: &Context,
        set: vk::DescriptorSet,
        addressed: bool,
        table: &BindingTable,
    ) -> Result<()> {
        let bindings: Vec<u32> = pipeline::bound(addressed).collect();
        let ids = bindings
            .iter()
            .map(|&b| table.get(b).map(|x| x.id))
            .collect::<Result<Vec<u64>>>()?;
        if self.written[addressed as usize] == ids {
            return Ok(());
        }
        let buffers = bindings
            .iter()
            .map(|&b| {
                let ty = if pipeline::is_uniform(b) {
                    vk::DescriptorType::UNIFORM_BUFFER
                } else {
                    vk::DescriptorType::STORAGE_BUFFER
                };
                Ok((b, table.get(b)?.raw, ty))
            })
            .collect::<Result<Vec<_>>>()?;
        // SAFETY: the set is not in use (the previous frame's fence was waited on) and every
        // buffer is alive.
        unsafe { write_descriptors(ctx, set, &buffers) };
        self.written[addressed as usize] = ids;
        Ok(())
    }
}

/// Points each (binding, buffer, type) of `set` at the whole buffer: the one descriptor
/// writing of both renderers.
///
/// # Safety
/// The set must not be in use by a pending submission, and every buffer must be alive.
pub(super) unsafe fn write_descriptors(
    ctx: &Context,
    set: vk::DescriptorSet,
    bindings: &[(u32, vk::Buffer, vk::DescriptorType)],
) {
    let infos: Vec<_> = bindings
        .iter()
        .map(|&(_, buffer, _)| {
            [vk::DescriptorBufferInfo::default()
                .buffer(buffer)
                .offset(0)
                .range(vk::WHOLE_SIZE)]
        })
        .collect();
    let writes: Vec<_> = bindings
        .iter()
        .zip(&infos)
        .map(|(&(b, _, ty), info)| {
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(b)
                .descriptor_type(ty)
                .buffer_info(info)
        })
        .collect();
    // SAFETY: forwarded to the caller.
    unsafe { ctx.device.update_descriptor_sets(&writes, &[]) };
}

/// The frame's uploads: the host writes them into one host-visible staging buffer before the
/// frame, and the frame's command buffer copies each where it belongs, at the point where it
/// is needed (a view's uniforms and objects just before that view's passes).
#[derive(Default)]
pub(super) struct Uploads {
    staged: Vec<u8>,
    buffer: Option<Buffer>,
}

impl Uploads {
    /// Starts a new frame's uploads.
    pub(super) fn clear(&mut self) {
        self.staged.clear();
    }

    /// Stages `data`; returns its (offset, bytes) in the staging buffer.
    pub(super) fn stage<T: bytemuck::Pod>(&mut self, data: &[T]) -> (u64, u64) {
        // Copy regions start at multiples of 16 bytes (any alignment would do).
        let offset = self.staged.len().next_multiple_of(16);
        self.staged.resize(offset, 0);
        self.staged.extend_from_slice(bytemuck::cast_slice(data));
        (offset as u64, (self.staged.len() - offset) as u64)
    }

    /// Writes the staged bytes into the staging buffer (grown as needed); returns it.
    pub(super) fn flush(
        &mut self,
        ctx: &Arc<Context>,
        allocations: &mut u64,
    ) -> Result<vk::Buffer> {
        let size = self.staged.len() as u64;
        grow(
            ctx,
            &mut self.buffer,
            "uploads",
            size,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
            |_| false,
            allocations,
        )?;
        let buffer = self.buffer.as_mut().expect("grown");
        buffer.write(&self.staged)?;
        Ok(buffer.raw)
    }

    pub(super) fn bytes(&self) -> u64 {
        self.buffer.as_ref().map_or(0, |b| b.size)
    }
}

/// Host-visible memory the frame's outputs and counters are copied into at its end.
#[derive(Default)]
pub(super) struct ReadBack {
    /// The counters of each pass, one [`Counters`] after another.
    pub(super) counters: Option<Buffer>,
    /// Colour, then depth and ids, of a band (only where the outputs are not read in place).
    pub(super) outputs: Option<Buffer>,
}

impl ReadBack {
    /// Makes room for the counters of `passes` passes and, unless `in_place`, `outputs` bytes.
    pub(super) fn ensure(
        &mut self,
        ctx: &Arc<Context>,
        passes: usize,
        outputs: u64,
        in_place: bool,
        allocations: &mut u64,
    ) -> Result<()> {
        let down = MemoryLocation::GpuToCpu;
        let counters = (passes.max(1) * size_of::<Counters>()) as u64;
        let usage = vk::BufferUsageFlags::TRANSFER_DST;
        grow(
            ctx,
            &mut self.counters,
            "counters read-back",
            counters,
            usage,
            down,
            |_| false,
            allocations,
        )?;
        if !in_place {
            grow(
                ctx,
                &mut self.outputs,
                "outputs read-back",
                outputs,
                usage,
                down,
                |_| false,
                allocations,
            )?;
        }
        Ok(())
    }

    /// The counters of the first `passes` passes of the last submission.
    pub(super) fn pass_counters(&mut self, passes: usize) -> Result<Vec<Counters>> {
        self.counters.as_mut().expect("ensured").read(passes)
    }

    pub(super) fn bytes(&self) -> u64 {
        [&self.counters, &self.outputs]
            .iter()
            .filter_map(|b| b.as_ref())
            .map(|b| b.size)
            .sum()
    }
}

/// Appends the band just rendered (`pixels` pixels of `samples` samples) to `out` and
/// `rgba`, the depth and ids only where `outputs` asks for them, from `readback` or in place
/// from `res`; counts the bytes read.
pub(super) fn read_band(
    res: &mut Resources,
    readback: &mut ReadBack,
    out: &mut Frame,
    rgba: &mut Vec<u8>,
    (pixels, samples): (usize, usize),
    outputs: crate::frame::Outputs,
) -> Result<()> {
    let depth_len = pixels * samples * 8;
    let with_depth = outputs.depth || outputs.triangle;
    let color_len = pixels * 4;
    out.stats.read_back_bytes += (color_len + if with_depth { depth_len } else { 0 }) as u64;
    // Decoded straight from the mapped memory (8-byte aligned: mappings are), one output
    // at a time so that each loop is a plain, vectorisable map.
    let decode = |bytes: &[u8], out: &mut Frame| -> Result<()> {
        let keys: &[u64] = bytemuck::try_cast_slice(bytes)
            .map_err(|e| Error::Internal(format!("the depth buffer's mapping: {e}")))?;
        // A pixel's samples are together, as in the frame.
        if outputs.triangle {
            out.triangle.extend(keys.iter().map(|&k| k as u32));
        }
        if outputs.depth {
            out.depth
                .extend(keys.iter().map(|&k| crate::raster::depth_of_key(k)));
        }
        Ok(())
    };
    if res.read_in_place {
        if with_depth {
            decode(res.get_mut(BIND_DEPTH).bytes(depth_len)?, out)?;
        }
        rgba.extend_from_slice(res.get_mut(BIND_COLOR).bytes(color_len)?);
    } else {
        let depth_at = color_len.next_multiple_of(8);
        let buffer = readback.outputs.as_mut().expect("ensured");
        let bytes = buffer.bytes(if with_depth {
            depth_at + depth_len
        } else {
            color_len
        })?;
        if with_depth {
            decode(&bytes[depth_at..], out)?;
        }
        rgba.extend_from_slice(&bytes[..color_len]);
    }
    Ok(())
}
