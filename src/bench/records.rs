//! What the benchmark reports per run ([`Record`], with its error figures against the CPU
//! reference and against the analytic sphere), and the statistics over a run's frames.

use super::median;
use crate::{compare, FrameStats, StageTimes};
use serde::Serialize;

/// Error against the CPU reference (see [`compare::Agreement`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ErrorFigures {
    /// Pixels covered by one frame and not the other.
    pub coverage_px: u64,
    /// Pixels whose visible triangle differs beyond a depth tie.
    pub visibility_px: u64,
    /// Pixels whose visible triangle differs within a depth tie.
    pub tie_px: u64,
    /// Largest colour difference (1/255 steps) where the triangle agrees.
    pub max_abs: u8,
    /// RMS colour difference (1/255 steps) where the triangle agrees.
    pub rmse: f64,
    /// PSNR in dB; `None` when the colours are identical (infinite).
    pub psnr: Option<f64>,
}

impl From<&compare::Agreement> for ErrorFigures {
    fn from(a: &compare::Agreement) -> Self {
        ErrorFigures {
            coverage_px: a.coverage_px,
            visibility_px: a.visibility_px,
            tie_px: a.tie_px,
            max_abs: a.max_abs,
            rmse: a.rmse,
            psnr: a.psnr.is_finite().then_some(a.psnr),
        }
    }
}

/// Error of one sweep level against the analytic sphere.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SweepFigures {
    /// Icosphere subdivision level.
    pub level: u32,
    /// Pixels whose coverage differs from the exact disc of the true sphere.
    pub silhouette_px: u64,
    /// Pixels the true sphere covers.
    pub disc_px: u64,
    /// Largest colour difference (1/255 steps) from the true sphere shaded in f64, over the
    /// pixels both cover.
    pub shading_max_abs: u8,
    /// RMS colour difference (1/255 steps) over the same pixels and the three channels.
    pub shading_rmse: f64,
}

/// One benchmark run: a scene with one backend.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Record {
    /// Scene name.
    pub scene: String,
    /// "gpu", "cpu" or "native".
    pub backend: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Shading model of the scene's materials ("phong", ..., "mixed").
    pub shading: String,
    /// Number of lights.
    pub lights: u32,
    /// Triangles in the scene.
    pub triangles: u64,
    /// Triangles that reached the rasterizer (compute path and reference; `None` for native,
    /// which does not count them).
    pub triangles_drawn: Option<u64>,
    /// Timed frames.
    pub frames: u32,
    /// Median frame time in ms (GPU timestamps for gpu and native, wall time for cpu).
    pub ms_median: f64,
    /// Fastest frame.
    pub ms_min: f64,
    /// Slowest frame.
    pub ms_max: f64,
    /// Median wall time of the whole render call, in ms.
    pub wall_ms_median: f64,
    /// Every timed frame's time, in order (gpu and native frames alternate, so their ratio
    /// can be taken pair by pair).
    pub frame_ms: Vec<f64>,
    /// Pipeline creation plus the warm-up render that compiles the shaders, in ms, once per
    /// backend and process (`None` for cpu).
    pub compile_ms: Option<f64>,
    /// Median per-stage GPU times (compute path only).
    pub stage_ms: Option<StageTimes>,
    /// Error against the CPU reference (`None` for the reference itself and in the sweep).
    pub error: Option<ErrorFigures>,
    /// Native only: pixels whose coverage differs from the compute path's.
    pub native_coverage_diff_px: Option<u64>,
    /// Native only: pixels whose visible triangle differs from the compute path's (coverage
    /// differences, and depth near-ties resolved the other way, and what a coverage difference
    /// uncovers behind it).
    pub native_triangle_diff_px: Option<u64>,
    /// Sweep runs only: error against the analytic sphere.
    pub sweep: Option<SweepFigures>,
    /// The frame's counters (compute path and reference).
    pub counters: Option<FrameStats>,
}

/// The median of each stage over `stages`; `None` when there are none.
pub(super) fn stage_medians(stages: &[StageTimes]) -> Option<StageTimes> {
    let m = |f: &dyn Fn(&StageTimes) -> f64| {
        median(&stages.iter().map(f).collect::<Vec<_>>()).unwrap_or(0.0)
    };
    (!stages.is_empty()).then(|| StageTimes::from_fn(|stage| m(&|s| s[stage])))
}
