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
    /// Scanline spans per tile and the 64-bit atomic depth test, after the clear of the
    /// depth buffer.
    Fill,
    /// Perspective-correct interpolation and the illumination equation, once per visible pixel,
    /// after the clear of the colour buffer to the background.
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
    /// Bytes of device memory in the renderer's buffers after the frame (compute path only):
    /// what the frame needed, or more when buffers of an earlier, larger frame are kept.
    pub device_bytes: u64,
    /// Queue submissions the frame waited for (compute path only): one per band of the frame,
    /// the shadow maps it renders included, plus one per upload of geometry or texels that
    /// changed since the last frame.
    pub submissions: u64,
    /// Shadow maps (a spot or directional light's map, a point light's cube face) the frame
    /// rendered (compute path only); 0 when every map was reused from an earlier frame.
    pub shadow_maps: u64,
    /// Bytes the host read back from the device (compute path only): the outputs asked for
    /// and each pass's counters; shadow maps never reach the host.
    pub read_back_bytes: u64,
    /// GPU time of the frame's shadow passes in ms, from timestamps (compute path only), in
    /// neither `stage_ms` nor `gpu_ms`; `None` without shadow passes or timestamps.
    #[serde(skip)]
    pub shadow_ms: Option<f64>,
    /// Per-stage GPU times (compute path only; not part of the JSON counters).
    #[serde(skip)]
    pub stage_ms: Option<StageTimes>,
    /// GPU time of the whole frame in ms, from timestamps, for both GPU renderers (the compute
    /// path's is the sum of its stages); `None` for the CPU reference or without timestamps.
    #[serde(skip)]
    pub gpu_ms: Option<f64>,
}

/// Which buffers a render returns besides the colour image.  Reading the depth and triangle-id
/// buffers back costs host time that grows with the pixels (12 bytes a pixel against colour's
/// 4), so a caller that wants only the image asks for [`Outputs::COLOR`].
///
/// ```no_run
/// use fiatlux::{gpu::GpuRenderer, Outputs};
/// let scene = fiatlux::scene::Scene::default_scene();
/// let mut gpu = GpuRenderer::new()?;
/// let frame = gpu.render_with(&scene, 1920, 1080, Outputs::COLOR)?;
/// assert!(frame.depth.is_empty() && frame.triangle.is_empty());
/// # Ok::<(), fiatlux::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Outputs {
    /// Fill [`Frame::depth`].
    pub depth: bool,
    /// Fill [`Frame::triangle`].
    pub triangle: bool,
}

impl Outputs {
    /// Colour, depth and triangle ids: what `render` returns.
    pub const ALL: Outputs = Outputs {
        depth: true,
        triangle: true,
    };
    /// The colour image only; [`Frame::depth`] and [`Frame::triangle`] stay empty.
    pub const COLOR: Outputs = Outputs {
        depth: false,
        triangle: false,
    };
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs::ALL
    }
}

/// One rendered image with its visibility buffers.
///
/// The visibility buffers hold one entry per *sample*: [`Frame::samples`] per pixel, pixel by
/// pixel in row-major order, so sample `s` of pixel (x, y) is at `(y * width + x) * samples +
/// s`.  With one sample per pixel (the default) that is one entry per pixel; the comparisons
/// below then count pixels, and with several they count samples.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The shaded image (resolved: the mean of each pixel's samples).
    pub color: RgbaImage,
    /// Samples per pixel of the visibility buffers.
    pub samples: u32,
    /// Depth z/w of the visible surface per sample; `f32::INFINITY` where nothing is drawn.
    /// Empty when the render was not asked for it ([`Outputs`]).
    pub depth: Vec<f32>,
    /// Id of the visible triangle per sample; [`crate::NO_TRIANGLE`] where none.  Empty when
    /// the render was not asked for it ([`Outputs`]).
    pub triangle: Vec<u32>,
    /// Counts and timings.
    pub stats: FrameStats,
}

/// Pixel counts of one frame and comparisons of two frames of the same size.
impl Frame {
    /// Samples (pixels, with one sample per pixel) that show a triangle (not
    /// [`crate::NO_TRIANGLE`]).
    ///
    /// ```
    /// let frame = fiatlux::reference::render(&fiatlux::scene::Scene::default_scene(), 32, 24)?;
    /// let n = frame.covered_pixels();
    /// assert!(n > 0 && n < 32 * 24, "the default scene shows its background too");
    /// # Ok::<(), fiatlux::Error>(())
    /// ```
    pub fn covered_pixels(&self) -> usize {
        self.triangle
            .iter()
            .filter(|&&t| t != crate::abi::NO_TRIANGLE)
            .count()
    }

    /// Samples whose visible triangle differs from `other`'s, a sample covered in one frame and
    /// not in the other included.
    ///
    /// ```
    /// let a = fiatlux::reference::render(&fiatlux::scene::Scene::default_scene(), 32, 24)?;
    /// let mut b = a.clone();
    /// b.triangle[0] = 7;
    /// assert_eq!(a.differing_ids(&b), 1);
    /// # Ok::<(), fiatlux::Error>(())
    /// ```
    pub fn differing_ids(&self, other: &Frame) -> usize {
        self.triangle
            .iter()
            .zip(&other.triangle)
            .filter(|(a, b)| a != b)
            .count()
    }

    /// Samples covered in one frame and not in the other: with several samples per pixel, a
    /// comparison of the sample masks.
    ///
    /// ```
    /// let a = fiatlux::reference::render(&fiatlux::scene::Scene::default_scene(), 32, 24)?;
    /// let mut b = a.clone();
    /// assert_eq!(a.coverage_differences(&b), 0);
    /// b.triangle.fill(fiatlux::NO_TRIANGLE);
    /// assert_eq!(a.coverage_differences(&b), a.covered_pixels());
    /// # Ok::<(), fiatlux::Error>(())
    /// ```
    pub fn coverage_differences(&self, other: &Frame) -> usize {
        let covered = |t: &u32| *t != crate::NO_TRIANGLE;
        self.triangle
            .iter()
            .zip(&other.triangle)
            .filter(|(a, b)| covered(a) != covered(b))
            .count()
    }

    /// Pixels where some channel (alpha included) differs from `other`'s by more than
    /// `steps` / 255; 0 counts every change.
    ///
    /// ```
    /// let a = fiatlux::reference::render(&fiatlux::scene::Scene::default_scene(), 32, 24)?;
    /// let mut b = a.clone();
    /// b.color.get_pixel_mut(1, 0).0[2] ^= 0x10;
    /// assert_eq!(a.colour_differences(&b, 0), 1);
    /// assert_eq!(a.colour_differences(&b, 0x10), 0);
    /// # Ok::<(), fiatlux::Error>(())
    /// ```
    pub fn colour_differences(&self, other: &Frame, steps: u8) -> usize {
        self.color
            .pixels()
            .zip(other.color.pixels())
            .filter(|(p, q)| p.0.iter().zip(q.0).any(|(a, b)| a.abs_diff(b) > steps))
            .count()
    }

    /// Pixels whose colour or visible triangles (any sample's) differ from `other`'s; frames of
    /// different sizes or sample counts differ at every pixel of the larger.
    ///
    /// ```
    /// let a = fiatlux::reference::render(&fiatlux::scene::Scene::default_scene(), 32, 24)?;
    /// let mut b = a.clone();
    /// assert_eq!(a.differing_pixels(&b), 0);
    /// b.triangle[0] = 7;
    /// b.color.get_pixel_mut(1, 0).0[2] ^= 1;
    /// assert_eq!(a.differing_pixels(&b), 2);
    /// # Ok::<(), fiatlux::Error>(())
    /// ```
    pub fn differing_pixels(&self, other: &Frame) -> usize {
        let n = self.samples.max(1) as usize;
        if self.color.dimensions() != other.color.dimensions()
            || self.triangle.len() != other.triangle.len()
            || self.samples != other.samples
        {
            let pixels = |f: &Frame| f.triangle.len() / f.samples.max(1) as usize;
            return pixels(self).max(pixels(other)).max(1);
        }
        self.color
            .pixels()
            .zip(other.color.pixels())
            .zip(self.triangle.chunks(n).zip(other.triangle.chunks(n)))
            .filter(|((p, q), (s, t))| p != q || s != t)
            .count()
    }

    /// Whether the two frames are the same output bit for bit: size, colour, triangle ids and
    /// depth bits (a NaN depth equals itself, +0 and -0 differ).
    ///
    /// ```
    /// let scene = fiatlux::scene::Scene::default_scene();
    /// let a = fiatlux::reference::render(&scene, 32, 24)?;
    /// assert!(a.identical(&fiatlux::reference::render(&scene, 32, 24)?));
    /// let mut b = a.clone();
    /// b.depth[0] = -b.depth[0];
    /// assert!(!a.identical(&b));
    /// # Ok::<(), fiatlux::Error>(())
    /// ```
    pub fn identical(&self, other: &Frame) -> bool {
        self.color.dimensions() == other.color.dimensions()
            && self.samples == other.samples
            && self.color.as_raw() == other.color.as_raw()
            && self.triangle == other.triangle
            && self.depth.len() == other.depth.len()
            && self
                .depth
                .iter()
                .zip(&other.depth)
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }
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
