//! What the benchmark reports per run ([`Record`], with its error figures against the CPU
//! reference and against the analytic sphere), and the statistics over a run's frames.

use super::median;
use fiatlux::{compare, FrameStats, StageTimes};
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
    /// Samples per pixel of the frame.
    pub samples: u32,
    /// Pixels whose coverage differs from the exact disc of the true sphere at the pixel
    /// centre (with several samples a pixel counts as covered when half its samples are).
    pub silhouette_px: u64,
    /// The area-weighted silhouette error, in pixels: the sum over every pixel of |the
    /// fraction of its area inside the exact disc - the fraction of its samples covered|.
    pub area_error_px: f64,
    /// Pixels the disc's boundary crosses (neither wholly inside nor outside it).
    pub boundary_px: u64,
    /// The mean area-weighted error over those pixels (0 to 1).
    pub area_error_boundary_mean: f64,
    /// Pixels the true sphere covers.
    pub disc_px: u64,
    /// Largest colour difference (1/255 steps) from the true sphere shaded in f64, over the
    /// pixels both cover (with several samples: every sample of the pixel).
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
    /// Samples per pixel ([`fiatlux::scene::Antialias`]).
    pub samples: u32,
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
    /// Each stage's median time per unit of the work it is bound by (compute path only).
    pub unit_ns: Option<UnitCosts>,
}

/// Each stage's cost per unit of its work, in ns, from the median stage times and the
/// counters of the frame: a stage whose cost per unit stays flat across scenes is bound by
/// that unit.  A unit the frame has none of gives `None`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct UnitCosts {
    /// Vertex stage per input triangle.
    pub vertex_per_triangle: Option<f64>,
    /// Setup stage per input triangle.
    pub setup_per_triangle: Option<f64>,
    /// Binning stage per input triangle.
    pub binning_per_triangle: Option<f64>,
    /// Fill stage per (triangle, tile) bin entry.
    pub fill_per_bin_entry: Option<f64>,
    /// Fill stage per covered pixel (the pixels shaded: each visible pixel once).
    pub fill_per_pixel: Option<f64>,
    /// Shade stage per shaded pixel.
    pub shade_per_pixel: Option<f64>,
    /// Shade stage per shaded pixel and light (per shaded pixel when there are no lights).
    pub shade_per_pixel_light: Option<f64>,
}

impl UnitCosts {
    /// The costs of stage times `t` over the counters `c` of a frame with `lights` lights.
    pub fn of(t: &StageTimes, c: &FrameStats, lights: u32) -> UnitCosts {
        use fiatlux::Stage;
        let per = |stage: Stage, units: u64| (units > 0).then(|| t[stage] * 1e6 / units as f64);
        let px = c.pixels_shaded;
        UnitCosts {
            vertex_per_triangle: per(Stage::Vertex, c.triangles_in),
            setup_per_triangle: per(Stage::Setup, c.triangles_in),
            binning_per_triangle: per(Stage::Binning, c.triangles_in),
            fill_per_bin_entry: per(Stage::Fill, c.bin_entries),
            fill_per_pixel: per(Stage::Fill, px),
            shade_per_pixel: per(Stage::Shade, px),
            shade_per_pixel_light: per(Stage::Shade, px.saturating_mul(lights.max(1) as u64)),
        }
    }
}

/// The median of each stage over `stages`; `None` when there are none.
pub(super) fn stage_medians(stages: &[StageTimes]) -> Option<StageTimes> {
    let m = |f: &dyn Fn(&StageTimes) -> f64| {
        median(&stages.iter().map(f).collect::<Vec<_>>()).unwrap_or(0.0)
    };
    (!stages.is_empty()).then(|| StageTimes::from_fn(|stage| m(&|s| s[stage])))
}
