//! What each renderer records its frames into: one command buffer, its fence, a timestamp
//! query pool, and the bound on the wait.  Both the compute path and the native baseline use
//! this one type, so submission, timeouts and timestamp read-back are written once.

use super::context::{vk_err, Context};
use crate::Result;
use ash::vk;
use std::sync::Arc;
use std::time::Duration;

/// Environment variable: fence timeout in seconds (default 120).
pub const TIMEOUT_ENV: &str = "FIATLUX_GPU_TIMEOUT_S";

/// The fence timeout: [`TIMEOUT_ENV`] in whole seconds, else 120 s (a frame of tens of
/// millions of triangles on a CPU device takes seconds; a lost device must not hang forever).
pub fn timeout_from_env() -> Duration {
    let secs = std::env::var(TIMEOUT_ENV)
        .ok()
        .and_then(|s| s.trim().parse::<u64>().ok())
        .unwrap_or(120);
    Duration::from_secs(secs)
}

/// A command buffer, its fence and `stamps` timestamp queries; destroyed on drop.
///
/// The owner must make sure the device no longer uses them before dropping (both renderers wait
/// for the device in their own `Drop`, which runs before their fields are dropped).
pub(crate) struct Recorder {
    ctx: Arc<Context>,
    /// The command buffer; recorded between [`Recorder::begin`] and [`Recorder::submit`].
    pub(crate) cmd: vk::CommandBuffer,
    fence: vk::Fence,
    queries: vk::QueryPool,
    stamps: u32,
    timeout: Duration,
    /// Submissions so far.
    submissions: std::cell::Cell<u64>,
}

impl Recorder {
    /// Allocates the command buffer, fence and query pool.  On failure, whatever was created
    /// is destroyed again (the partially filled `Recorder` is dropped).
    pub(crate) fn new(ctx: &Arc<Context>, stamps: u32) -> Result<Self> {
        let mut r = Recorder {
            ctx: ctx.clone(),
            cmd: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
            queries: vk::QueryPool::null(),
            stamps,
            timeout: timeout_from_env(),
            submissions: Default::default(),
        };
        let device = &ctx.device;
        // SAFETY: plain object creation on a valid device; each handle is stored as soon as it
        // exists, so Drop destroys it whatever fails next.
        unsafe {
            r.cmd = device
                .allocate_command_buffers(
                    &vk::CommandBufferAllocateInfo::default()
                        .command_pool(ctx.command_pool)
                        .level(vk::CommandBufferLevel::PRIMARY)
                        .command_buffer_count(1),
                )
                .map_err(vk_err("allocating the command buffer"))?[0];
            r.fence = device
                .create_fence(&vk::FenceCreateInfo::default(), None)
                .map_err(vk_err("creating the fence"))?;
            r.queries = query_pool(device, stamps)?;
        }
        Ok(r)
    }

    /// Makes room for at least `stamps` timestamps per submission (a frame of several passes
    /// stamps each of them).
    ///
    /// # Safety
    /// The query pool must not be in use: the previous submission was waited for.
    pub(crate) unsafe fn ensure_stamps(&mut self, stamps: u32) -> Result<()> {
        if stamps <= self.stamps {
            return Ok(());
        }
        let device = &self.ctx.device;
        // SAFETY: the pool is idle (forwarded to the caller); the new one replaces it at once.
        unsafe {
            let pool = query_pool(device, stamps)?;
            device.destroy_query_pool(self.queries, None);
            self.queries = pool;
        }
        self.stamps = stamps;
        Ok(())
    }

    /// Submissions made so far.
    pub(crate) fn submissions(&self) -> u64 {
        self.submissions.get()
    }

    /// Begins recording for one submission; `what` names the work in errors.
    ///
    /// # Safety
    /// The command buffer must not be in use: the previous submission was waited for.
    pub(crate) unsafe fn begin(&self, what: &str) -> Result<()> {
        // SAFETY: forwarded to the caller.
        unsafe { self.ctx.begin_one_time(self.cmd, what) }
    }

    /// Records the reset of every timestamp query (before the first [`Recorder::stamp`]).
    ///
    /// # Safety
    /// The command buffer must be recording, outside a render pass.
    pub(crate) unsafe fn reset_stamps(&self) {
        // SAFETY: forwarded to the caller; the pool has `stamps` queries.
        unsafe {
            self.ctx
                .device
                .cmd_reset_query_pool(self.cmd, self.queries, 0, self.stamps)
        }
    }

    /// Records timestamp `index` once the `stage` work before it is done.
    ///
    /// # Safety
    /// The command buffer must be recording and the queries reset in it; `index < stamps`.
    pub(crate) unsafe fn stamp(&self, stage: vk::PipelineStageFlags, index: u32) {
        debug_assert!(index < self.stamps);
        // SAFETY: forwarded to the caller.
        unsafe {
            self.ctx
                .device
                .cmd_write_timestamp(self.cmd, stage, self.queries, index)
        }
    }

    /// Ends recording, submits, and waits for the fence at most the timeout
    /// ([`TIMEOUT_ENV`]); then checks the validation layer's messages.
    ///
    /// # Safety
    /// The command buffer must be recording, and every object it uses alive until this
    /// returns.
    pub(crate) unsafe fn submit(&self, what: &str) -> Result<()> {
        // SAFETY: forwarded to the caller; the fence is unsignalled (reset after each wait).
        unsafe {
            self.ctx
                .device
                .end_command_buffer(self.cmd)
                .map_err(vk_err(format!("ending {what}")))?;
            self.submissions.set(self.submissions.get() + 1);
            self.ctx
                .submit_and_wait(self.cmd, self.fence, self.timeout, what)?;
        }
        self.ctx.check_validation()
    }

    /// The time between consecutive timestamps of the last submission, in ms (`stamps - 1`
    /// values); `None` when the device has no timestamps or the results are unavailable.
    pub(crate) fn intervals_ms(&self) -> Option<Vec<f64>> {
        self.stamps_ms(self.stamps)
    }

    /// The time between consecutive timestamps of the first `count` of the last submission,
    /// in ms; `None` when the device has no timestamps or the results are unavailable.
    pub(crate) fn stamps_ms(&self, count: u32) -> Option<Vec<f64>> {
        if !self.ctx.info.timestamps || count > self.stamps {
            return None;
        }
        let mut ts = vec![0u64; count as usize];
        // SAFETY: the queries were written by the submission whose fence was waited on.
        unsafe {
            self.ctx
                .device
                .get_query_pool_results(self.queries, 0, &mut ts, vk::QueryResultFlags::TYPE_64)
                .ok()?;
        }
        let ns = self.ctx.info.timestamp_period_ns;
        Some(
            ts.windows(2)
                .map(|w| w[1].saturating_sub(w[0]) as f64 * ns * 1e-6)
                .collect(),
        )
    }
}

/// A pool of `stamps` timestamp queries.
///
/// # Safety
/// `device` must be valid.
unsafe fn query_pool(device: &ash::Device, stamps: u32) -> Result<vk::QueryPool> {
    let info = vk::QueryPoolCreateInfo::default()
        .query_type(vk::QueryType::TIMESTAMP)
        .query_count(stamps);
    // SAFETY: forwarded to the caller; the create info is a local alive across the call.
    unsafe { device.create_query_pool(&info, None) }
        .map_err(vk_err("creating the timestamp query pool"))
}

impl Drop for Recorder {
    fn drop(&mut self) {
        let device = &self.ctx.device;
        // SAFETY: the owner waited for the device (type docs); null handles are ignored by the
        // destroy functions, and the command buffer is freed only if it was allocated.
        unsafe {
            device.destroy_query_pool(self.queries, None);
            device.destroy_fence(self.fence, None);
            if self.cmd != vk::CommandBuffer::null() {
                device.free_command_buffers(self.ctx.command_pool, &[self.cmd]);
            }
        }
    }
}
