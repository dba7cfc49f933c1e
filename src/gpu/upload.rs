//! Large uploads through staging ([`sync_geometry`], [`upload_staged`]): the stored geometry and the texels reach their device-local
//! buffers by one copy from a host-visible staging buffer, in a submission of their own, and the
//! staging memory is freed at once.  (The small per-frame data goes with the frame's own
//! submission instead, see [`super::resources::Uploads`].)

use super::buffer::Buffer;
use super::context::Context;
use super::plan::Placement;
use super::recorder::Recorder;
use super::resources::Resources;
use super::scene_data::Geometry;
use crate::abi::*;
use crate::scene::Scene;
use crate::Result;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Copies each part's bytes to the start of its buffer through one staging buffer, and waits;
/// `what` names the upload in errors.  Empty parts copy nothing.
pub(super) fn upload_staged(
    ctx: &Arc<Context>,
    recorder: &Recorder,
    parts: &[(&[u8], vk::Buffer)],
    allocations: &mut u64,
    what: &str,
) -> Result<()> {
    let mut offsets = Vec::with_capacity(parts.len());
    let mut total = 0usize;
    for (bytes, _) in parts {
        offsets.push(total);
        // Copy regions start at multiples of 16 bytes (any alignment would do).
        total += bytes.len().next_multiple_of(16);
    }
    if total == 0 {
        return Ok(());
    }
    let mut staging = Buffer::new(
        ctx,
        "upload staging",
        total as u64,
        vk::BufferUsageFlags::TRANSFER_SRC,
        MemoryLocation::CpuToGpu,
    )?;
    *allocations += 1;
    for ((bytes, _), &offset) in parts.iter().zip(&offsets) {
        staging.write_at(offset, bytes)?;
    }
    let cmd = recorder.cmd;
    // SAFETY: the command buffer and fence are idle (every submission waits for its fence);
    // the staging and target buffers stay alive until the wait in `submit` returns.
    unsafe {
        recorder.begin(what)?;
        for ((bytes, dst), &offset) in parts.iter().zip(&offsets) {
            if bytes.is_empty() {
                continue;
            }
            let region = vk::BufferCopy::default()
                .src_offset(offset as u64)
                .dst_offset(0)
                .size(bytes.len() as u64);
            ctx.device
                .cmd_copy_buffer(cmd, staging.raw, *dst, &[region]);
        }
        ctx.memory_barrier(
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
        recorder.submit(what)?;
    }
    Ok(())
}

/// Uploads the scene's geometry through staging unless the buffers already hold it.
pub(super) fn sync_geometry(
    res: &mut Resources,
    recorder: &Recorder,
    stored: &mut Option<Geometry>,
    scene: &Scene,
    cache: bool,
) -> Result<()> {
    if cache && stored.as_ref().is_some_and(|g| g.matches(scene)) {
        return Ok(());
    }
    *stored = None;
    let (geometry, vertices, indices, edges) = Geometry::build(scene);
    let parts: [(u32, &'static str, &[u8]); 3] = [
        (BIND_VERTICES, "vertices", bytemuck::cast_slice(&vertices)),
        (BIND_INDICES, "indices", bytemuck::cast_slice(&indices)),
        (BIND_EDGES, "polygon edges", bytemuck::cast_slice(&edges)),
    ];
    for (b, name, bytes) in &parts {
        res.ensure(*b, name, bytes.len() as u64, Placement::Device)?;
    }
    let copies: Vec<(&[u8], ash::vk::Buffer)> = parts
        .iter()
        .map(|(b, _, bytes)| (*bytes, res.get(*b).raw))
        .collect();
    let ctx = res.ctx().clone();
    upload_staged(
        &ctx,
        recorder,
        &copies,
        &mut res.allocations,
        "the geometry upload",
    )?;
    *stored = Some(geometry);
    Ok(())
}
