//! What a render returns: the image, its visibility buffers, counters and per-stage times.

use image::RgbaImage;
use serde::Serialize;

/// One stage of the pipeline.  Each has one name, used for its shader (`shaders/<name>.comp`),
/// its reference module (`src/reference/<name>.rs`), its timestamp and its benchmark column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// Model -> world -> clip; per-vertex colour for Gouraud.
    Vertex,
    /// Clipping, culling, fixed-point snapping, edge and interpolation planes.
    Setup,
    /// Every surviving triangle into every tile it touches (count, scan, scatter).
    Binning,
    /// Scanline spans per tile and the 64-bit atomic depth test.
    Fill,
    /// Perspective-correct interpolation and the illumination equation, once per visible pixel.
    Shade,
}

impl Stage {
    /// Every stage, in pipeline order.
    pub const ALL: [Stage; 5] = [
        Stage::Vertex,
        Stage::Setup,
        Stage::Binning,
        Stage::Fill,
        Stage::Shade,
    ];

    /// The stage's name, as in file names, timestamp labels and JSON.
    pub const fn name(self) -> &'static str {
        match self {
            Stage::Vertex => "vertex",
            Stage::Setup => "setup",
            Stage::Binning => "binning",
            Stage::Fill => "fill",
            Stage::Shade => "shade",
        }
    }

    /// Position in [`Stage::ALL`].
    pub const fn index(self) -> usize {
        self as usize
    }
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// GPU time per pipeline stage, in milliseconds (from timestamp queries), indexed by [`Stage`].
///
/// ```
/// use fiatlux::{Stage, StageTimes};
/// let mut t = StageTimes::default();
/// t[Stage::Fill] = 2.5;
/// t[Stage::Shade] = 4.0;
/// assert_eq!(t.total(), 6.5);
/// assert_eq!(t.dominant(), Stage::Shade);
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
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
        Stage::ALL.iter().map(|&s| self[s]).sum()
    }

    /// Builds the times from one value per stage.
    pub fn from_fn(mut f: impl FnMut(Stage) -> f64) -> Self {
        let mut t = StageTimes::default();
        for s in Stage::ALL {
            t[s] = f(s);
        }
        t
    }

    /// The stage that took longest (the first of equals, in pipeline order).
    pub fn dominant(&self) -> Stage {
        Stage::ALL.into_iter().fold(
            Stage::Vertex,
            |best, s| if self[s] > self[best] { s } else { best },
        )
    }
}

impl std::ops::Index<Stage> for StageTimes {
    type Output = f64;
    fn index(&self, s: Stage) -> &f64 {
        match s {
            Stage::Vertex => &self.vertex,
            Stage::Setup => &self.setup,
            Stage::Binning => &self.binning,
            Stage::Fill => &self.fill,
            Stage::Shade => &self.shade,
        }
    }
}

impl std::ops::IndexMut<Stage> for StageTimes {
    fn index_mut(&mut self, s: Stage) -> &mut f64 {
        match s {
            Stage::Vertex => &mut self.vertex,
            Stage::Setup => &mut self.setup,
            Stage::Binning => &mut self.binning,
            Stage::Fill => &mut self.fill,
            Stage::Shade => &mut self.shade,
        }
    }
}

/// Counts gathered while rendering one frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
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
    /// Per-stage GPU times (compute path only; not part of the JSON counters).
    #[serde(skip)]
    pub stage_ms: Option<StageTimes>,
    /// GPU time of the whole frame in ms, from timestamps, for both GPU renderers (the compute
    /// path's is the sum of its stages); `None` for the CPU reference or without timestamps.
    #[serde(skip)]
    pub gpu_ms: Option<f64>,
}

/// One rendered image with its visibility buffers.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The shaded image.
    pub color: RgbaImage,
    /// Depth z/w of the visible surface per pixel, row-major; `f32::INFINITY` where nothing
    /// is drawn.
    pub depth: Vec<f32>,
    /// Id of the visible triangle per pixel, row-major; [`crate::NO_TRIANGLE`] where none.
    pub triangle: Vec<u32>,
    /// Counts and timings.
    pub stats: FrameStats,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dominant_stage() {
        let s = StageTimes {
            vertex: 1.0,
            setup: 7.0,
            binning: 2.0,
            fill: 3.0,
            shade: 6.5,
        };
        assert_eq!(s.dominant(), Stage::Setup);
    }
}
