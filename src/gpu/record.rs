//! Command recording: the five stages of one pass over one chunk, and the transfers between
//! passes, as functions of what to record and the buffers to record it on.  Nothing here
//! decides anything: the frame's plan ([`super::plan`]) and the renderer's orchestration
//! ([`super::GpuRenderer`]) choose the passes, this module writes them down.

use super::context::Context;
use super::pipeline::{Lit, Pipelines};
use super::recorder::Recorder;
use super::scene_data::Chunk;
use super::skips::Skips;
use crate::abi::*;
use crate::frame::Stage;
use ash::vk;

/// Timestamps written per pass: before vertex, then after each of the five stages.
pub(super) const STAMPS_PER_PASS: u32 = Stage::ALL.len() as u32 + 1;

/// What one pass over a chunk does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Pass {
    /// Every stage: a frame in one chunk.
    All,
    /// Vertex, setup, binning and fill: the chunk's visibility (and a shadow map's).
    Visibility,
    /// Vertex, setup, binning's tile count and shade of the pixels the chunk won.
    Shade,
}

/// One pass of the stages over one chunk of one view.
pub(super) struct PassDesc<'a> {
    pub(super) chunk: &'a Chunk,
    pub(super) pass: Pass,
    /// The view's first pass of the band: clears depth before fill and colour before shade.
    pub(super) clear: bool,
    pub(super) multisample: bool,
    /// Tiles of the band.
    pub(super) tiles: u32,
    /// The background as the shader's packUnorm4x8 would write it.
    pub(super) background: u32,
    /// The lighting stages of the view's specialization.
    pub(super) lit: Lit,
}

/// The per-frame buffers a pass clears and reads its counters from.
#[derive(Clone, Copy)]
pub(super) struct PassBuffers {
    pub(super) counters: vk::Buffer,
    pub(super) tile_count: vk::Buffer,
    pub(super) depth: vk::Buffer,
    pub(super) color: vk::Buffer,
}

/// A command buffer being recorded with one variant of the pipelines.
pub(super) struct Recording<'a> {
    pub(super) ctx: &'a Context,
    pub(super) rec: &'a Recorder,
    pub(super) p: &'a Pipelines,
    pub(super) skips: Skips,
}

impl Recording<'_> {
    fn cmd(&self) -> vk::CommandBuffer {
        self.rec.cmd
    }

    /// Every earlier shader write and transfer before every later shader access, transfer
    /// and indirect read.
    ///
    /// # Safety
    /// The command buffer must be recording.
    pub(super) unsafe fn barrier(&self) {
        // SAFETY: forwarded to the caller.
        unsafe {
            self.ctx.memory_barrier(
                self.cmd(),
                (
                    vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER,
                    vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE,
                ),
                (
                    vk::PipelineStageFlags::COMPUTE_SHADER
                        | vk::PipelineStageFlags::DRAW_INDIRECT
                        | vk::PipelineStageFlags::TRANSFER,
                    vk::AccessFlags::SHADER_READ
                        | vk::AccessFlags::SHADER_WRITE
                        | vk::AccessFlags::UNIFORM_READ
                        | vk::AccessFlags::INDIRECT_COMMAND_READ
                        | vk::AccessFlags::TRANSFER_READ
                        | vk::AccessFlags::TRANSFER_WRITE,
                ),
            )
        }
    }

    /// Every earlier write before the host reads.
    ///
    /// # Safety
    /// The command buffer must be recording.
    pub(super) unsafe fn host_barrier(&self) {
        // SAFETY: forwarded to the caller.
        unsafe {
            self.ctx.memory_barrier(
                self.cmd(),
                (
                    vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER,
                    vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE,
                ),
                (vk::PipelineStageFlags::HOST, vk::AccessFlags::HOST_READ),
            )
        }
    }

    /// Copies `size` bytes from `src` at `from` to `dst` at `to` (nothing for 0 bytes).
    ///
    /// # Safety
    /// The command buffer must be recording and both buffers alive until it has run.
    pub(super) unsafe fn copy(
        &self,
        src: vk::Buffer,
        from: u64,
        dst: vk::Buffer,
        to: u64,
        size: u64,
    ) {
        if size == 0 {
            return;
        }
        let region = vk::BufferCopy::default()
            .src_offset(from)
            .dst_offset(to)
            .size(size);
        // SAFETY: forwarded to the caller.
        unsafe {
            self.ctx
                .device
                .cmd_copy_buffer(self.cmd(), src, dst, &[region])
        }
    }

    /// Fills `size` bytes of `dst` from `offset` with the word `value`.
    ///
    /// # Safety
    /// The command buffer must be recording; `offset` and `size` are multiples of 4.
    pub(super) unsafe fn fill(&self, dst: vk::Buffer, offset: u64, size: u64, value: u32) {
        if size == 0 {
            return;
        }
        // SAFETY: forwarded to the caller.
        unsafe {
            self.ctx
                .device
                .cmd_fill_buffer(self.cmd(), dst, offset, size, value)
        }
    }

    fn push(&self, push: StagePush) {
        // SAFETY: recording (every caller is an unsafe fn with that contract); the layout has
        // a push-constant range of one StagePush.
        unsafe {
            self.ctx.device.cmd_push_constants(
                self.cmd(),
                self.p.layout,
                vk::ShaderStageFlags::COMPUTE,
                0,
                bytemuck::bytes_of(&push),
            )
        }
    }

    fn bind(&self, pipeline: vk::Pipeline) {
        let device = &self.ctx.device;
        // SAFETY: as in `push`; the set was written for this variant's layout.
        unsafe {
            device.cmd_bind_pipeline(self.cmd(), vk::PipelineBindPoint::COMPUTE, pipeline);
            device.cmd_bind_descriptor_sets(
                self.cmd(),
                vk::PipelineBindPoint::COMPUTE,
                self.p.layout,
                0,
                &[self.p.set],
                &[],
            );
        }
    }

    /// Dispatches `groups` workgroups, folding more than MAX_GROUPS_X into a second axis.
    fn dispatch_groups(&self, groups: u32) {
        let y = groups.div_ceil(MAX_GROUPS_X).max(1);
        let x = if y > 1 { MAX_GROUPS_X } else { groups };
        if x > 0 {
            // SAFETY: as in `push`.
            unsafe { self.ctx.device.cmd_dispatch(self.cmd(), x, y, 1) };
        }
    }

    /// Copies the band's shadow-view depth into the map's texels from `first` on (`count`
    /// texels), on the device (`shadow_resolve.comp`).
    ///
    /// # Safety
    /// The command buffer must be recording, after the view's fill and a barrier.
    pub(super) unsafe fn resolve_shadow(&self, first: u32, count: u32) {
        self.bind(self.p.shadow_resolve);
        self.push(StagePush {
            first,
            count,
            ..Default::default()
        });
        self.dispatch_groups(count.div_ceil(WG_SIZE));
    }

    /// Records `d` with timestamps `stamp0` .. `stamp0 + STAMPS_PER_PASS`.
    ///
    /// # Safety
    /// The command buffer must be recording with the timestamps reset; every buffer of the
    /// variant's descriptor set and of `b` alive until it has run.
    pub(super) unsafe fn pass(&self, d: &PassDesc, b: PassBuffers, stamp0: u32) {
        let device = &self.ctx.device;
        let cmd = self.cmd();
        let p = self.p;
        let chunk = d.chunk;
        // SAFETY (this block): recording, forwarded to the caller.
        unsafe {
            self.fill(b.counters, 0, vk::WHOLE_SIZE, 0);
            self.fill(b.tile_count, 0, vk::WHOLE_SIZE, 0);
            // The shading pass of a chunked frame needs the chunk's non-empty tiles only: its
            // visibility is already in the depth buffer.
            let visibility = d.pass != Pass::Shade;
            if visibility && d.clear {
                // All ones: the largest (depth, id) key, "no triangle".  Once per band: chunks
                // after the first add to it.  Before setup, whose micro-triangle path writes
                // depth too.
                self.fill(b.depth, 0, vk::WHOLE_SIZE, u32::MAX);
            }
            self.barrier();
            // Timestamp 0 opens the pass; timestamp k + 1 closes stage k.
            let stamp_at = |i: u32| {
                self.rec
                    .stamp(vk::PipelineStageFlags::BOTTOM_OF_PIPE, stamp0 + i);
                // lavapipe takes a timestamp when its rasterizer threads reach the query, and
                // only a flush (which every pipeline barrier is there) hands it to them: without
                // this barrier, once a render pass has run on the device, each stamp would be
                // taken after the next stage's dispatch.
                self.barrier();
            };
            let stamp = |done: Stage| stamp_at(done.index() as u32 + 1);
            // Fill reads the chunk's planes and shade the chunk's pixels: both from the chunk's
            // first triangle id.
            let chunk_push = |mode: u32| StagePush {
                mode,
                first: chunk.first_triangle,
                count: chunk.span,
                triangle_base: chunk.first_triangle,
                ..Default::default()
            };
            let bind = |pipe: vk::Pipeline, mode: Option<u32>| {
                self.bind(pipe);
                if let Some(mode) = mode {
                    self.push(chunk_push(mode));
                }
            };
            let args =
                |field: usize| (std::mem::offset_of!(Counters, args_raster) + field * 16) as u64;
            let indirect = |mode: u32| {
                bind(p.indirect, Some(mode));
                device.cmd_dispatch(cmd, 1, 1, 1);
                self.barrier();
            };
            let lit = d.lit;

            // Vertex and setup run over the chunk's segments (see StagePush).
            stamp_at(0);
            bind(lit.vertex, None);
            for seg in &chunk.segments {
                let ranges = [
                    (seg.vertex_slot, seg.vertex_source, seg.vertices),
                    (seg.high_slot, seg.high_source, seg.high_vertices),
                ];
                for (first, source, count) in ranges.into_iter().filter(|r| r.2 > 0) {
                    self.push(StagePush {
                        first,
                        count,
                        source,
                        object: seg.object,
                        ..Default::default()
                    });
                    self.dispatch_groups(count.div_ceil(WG_SIZE));
                }
            }
            self.barrier();
            stamp(Stage::Vertex);
            bind(lit.setup, None);
            for seg in &chunk.segments {
                self.push(StagePush {
                    first: seg.first_triangle,
                    count: seg.triangles,
                    source: seg.triangle_source,
                    object: seg.object,
                    vertex_delta: seg.vertex_delta(),
                    vertex_split: seg.vertex_split(),
                    vertex_delta_high: seg.high_delta(),
                    triangle_base: chunk.first_triangle,
                    mode: if visibility { 0 } else { SETUP_TILES_ONLY },
                    ..Default::default()
                });
                self.dispatch_groups(seg.triangles.div_ceil(WG_SIZE));
            }
            self.barrier();
            // The triangles that cross the near or far plane or the guard band, from every
            // segment of the chunk, in a pipeline of their own.
            indirect(INDIRECT_CLIP);
            bind(lit.setup_clip, Some(0));
            device.cmd_dispatch_indirect(cmd, b.counters, args(5));
            self.barrier();
            stamp(Stage::Setup);

            indirect(INDIRECT_RASTER);
            bind(p.binning, Some(BINNING_COUNT));
            device.cmd_dispatch_indirect(cmd, b.counters, args(0));
            self.barrier();
            indirect(INDIRECT_LARGE);
            bind(p.binning_large, Some(BINNING_COUNT));
            device.cmd_dispatch_indirect(cmd, b.counters, args(1));
            self.barrier();
            bind(p.binning_scan, None);
            device.cmd_dispatch(cmd, 1, 1, 1);
            self.barrier();
            if visibility {
                indirect(INDIRECT_FILL);
                bind(p.binning, Some(BINNING_SCATTER));
                device.cmd_dispatch_indirect(cmd, b.counters, args(0));
                self.barrier();
                bind(p.binning_large, Some(BINNING_SCATTER));
                device.cmd_dispatch_indirect(cmd, b.counters, args(1));
                self.barrier();
            }
            stamp(Stage::Binning);

            if visibility {
                let fill = if d.multisample { p.fill_multi } else { p.fill };
                bind(fill, Some(FILL_BINS));
                device.cmd_dispatch_indirect(cmd, b.counters, args(2));
                self.barrier();
                if self.skips.small_triangles {
                    indirect(INDIRECT_SMALL);
                    bind(fill, Some(FILL_SMALL));
                    device.cmd_dispatch_indirect(cmd, b.counters, args(4));
                    self.barrier();
                }
            }
            stamp(Stage::Fill);

            if d.pass != Pass::Visibility {
                // Shade only visits non-empty tiles: everything else is background.  Once per
                // band: later chunks shade their own pixels over it.
                if d.clear {
                    self.fill(b.color, 0, vk::WHOLE_SIZE, d.background);
                    self.barrier();
                }
                if self.skips.empty_tiles {
                    indirect(INDIRECT_SHADE);
                    bind(lit.shade, None);
                    self.push(chunk_push(0));
                    device.cmd_dispatch_indirect(cmd, b.counters, args(3));
                } else {
                    bind(lit.shade, None);
                    self.push(chunk_push(0));
                    self.dispatch_groups(d.tiles);
                }
                self.barrier();
            }
            stamp(Stage::Shade);
        }
    }
}
