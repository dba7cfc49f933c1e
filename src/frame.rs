//! What a render returns.

use image::RgbaImage;

/// GPU time per pipeline stage, in milliseconds (from timestamp queries).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageTimes {
    /// vertex stage.
    pub vertex: f64,
    /// setup stage.
    pub setup: f64,
    /// binning stage (count, scan, scatter).
    pub binning: f64,
    /// fill stage.
    pub fill: f64,
    /// shade stage.
    pub shade: f64,
}

impl StageTimes {
    /// Sum of all stages.
    pub fn total(&self) -> f64 {
        self.vertex + self.setup + self.binning + self.fill + self.shade
    }
}

/// Counts gathered while rendering one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Triangles in the scene.
    pub triangles_in: u64,
    /// Triangles that reached the rasterizer after clipping and culling (clipped polygons
    /// count once per fan triangle).
    pub triangles_drawn: u64,
    /// (triangle, tile) bin entries (GPU only).
    pub bin_entries: u64,
    /// Per-stage GPU times (GPU only).
    pub stage_ms: Option<StageTimes>,
}

/// One rendered image with its visibility buffers.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The shaded image.
    pub color: RgbaImage,
    /// Depth z/w of the visible surface per pixel, row-major; 1.0... where nothing is drawn
    /// the value is `f32::INFINITY`.
    pub depth: Vec<f32>,
    /// Id of the visible triangle per pixel, row-major; [`crate::abi::NO_TRIANGLE`] where none.
    pub triangle: Vec<u32>,
    /// Counts and timings.
    pub stats: FrameStats,
}
