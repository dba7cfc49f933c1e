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
    /// Input triangles culled because they face away (one-sided materials).
    pub culled_backface: u64,
    /// Input triangles outside the view frustum (or a clip plane): nothing of them on screen.
    pub culled_frustum: u64,
    /// Input triangles culled for zero area, or for covering no pixel centre, or for
    /// non-finite clip coordinates.
    pub culled_degenerate: u64,
    /// Input triangles that needed clipping (near, far or guard band).
    pub clipped: u64,
    /// Objects culled whole by their bounding sphere (GPU only), once per frame even when it
    /// is rendered in bands; their triangles count in `culled_frustum` (per band, like the
    /// other counters).
    pub meshes_culled: u64,
    /// (triangle, tile) bin entries (GPU only).
    pub bin_entries: u64,
    /// Tiles with at least one bin entry (GPU only).
    pub tiles_nonempty: u64,
    /// Pixels shaded: exactly the covered pixels, each once.
    pub pixels_shaded: u64,
    /// Per-stage GPU times (GPU only).
    pub stage_ms: Option<StageTimes>,
}

/// One rendered image with its visibility buffers.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The shaded image.
    pub color: RgbaImage,
    /// Depth z/w of the visible surface per pixel, row-major; `f32::INFINITY` where nothing
    /// is drawn.
    pub depth: Vec<f32>,
    /// Id of the visible triangle per pixel, row-major; [`crate::abi::NO_TRIANGLE`] where none.
    pub triangle: Vec<u32>,
    /// Counts and timings.
    pub stats: FrameStats,
}
