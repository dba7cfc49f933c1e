//! Pixel-by-pixel agreement between two frames, judged with the CPU reference.

use crate::abi::NO_TRIANGLE;
use crate::raster::DEPTH_TIE_EPSILON;
use crate::reference::Reference;
use crate::{Error, Frame, Result};
use image::{Rgba, RgbaImage};
use std::path::Path;

/// How far a frame is from the reference frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Agreement {
    /// Pixels covered in one frame and not in the other (with several samples per pixel:
    /// pixels whose sample masks differ).
    pub coverage_px: u64,
    /// Pixels covered in both whose visible triangle (at some sample) differs by more than a
    /// depth tie.
    pub visibility_px: u64,
    /// Pixels whose visible triangle differs (at some sample), where the two surfaces'
    /// reference depths are within [`DEPTH_TIE_EPSILON`]: real ties, reported, not errors.
    pub tie_px: u64,
    /// Pixels whose colour differs by more than 1/255 where a shadow lookup of the reference is
    /// a near tie ([`Reference::shadow_tie_in_pixel`]): reported, not errors, and left out of the
    /// colour figures.
    pub shadow_tie_px: u64,
    /// Pixels whose samples differ only where a cut-out's alpha test is a near tie
    /// ([`Reference::alpha_tie_at`]): reported, not errors.
    pub alpha_tie_px: u64,
    /// Largest colour difference, in 1/255 steps, over pixels where the triangles agree.
    pub max_abs: u8,
    /// Root mean square colour difference, in 1/255 steps, over the same pixels and channels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB from `rmse` (infinite when identical).
    pub psnr: f64,
    /// Pixels compared for colour.
    pub colour_px: u64,
}

impl Agreement {
    /// Whether the frames agree within the project's bounds: identical coverage, visibility
    /// equal up to ties, and colour within `max_colour` steps of 1/255.
    pub fn within(&self, max_colour: u8) -> bool {
        self.coverage_px == 0 && self.visibility_px == 0 && self.max_abs <= max_colour
    }
}

impl std::fmt::Display for Agreement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "coverage {} px, visibility {} px, ties {} px, colour max {}/255 rmse {:.4} psnr {:.1} dB",
            self.coverage_px, self.visibility_px, self.tie_px, self.max_abs, self.rmse, self.psnr
        )?;
        if self.shadow_tie_px > 0 {
            write!(f, ", shadow ties {} px", self.shadow_tie_px)?;
        }
        if self.alpha_tie_px > 0 {
            write!(f, ", alpha ties {} px", self.alpha_tie_px)?;
        }
        Ok(())
    }
}

/// Classification of one pixel.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Pixel {
    Same(u8),
    Tie,
    ShadowTie,
    AlphaTie,
    Visibility,
    Coverage,
}

/// A pixel of several samples is a coverage difference when any sample's coverage differs (the
/// sample masks differ), else a visibility difference when a sample shows another triangle
/// beyond a depth tie at that sample, else a tie when a sample differs only by a tie; samples
/// where either side shows a cut-out whose alpha test is a near tie are left out of both, and
/// a pixel with such a sample is an alpha tie.  Only where every sample agrees is the resolved
/// colour compared.
fn classify(reference: &Reference, want: &Frame, got: &Frame, x: u32, y: u32) -> Pixel {
    let n = want.samples.max(1) as usize;
    let i = (y * want.color.width() + x) as usize * n;
    let (a, b) = (&want.triangle[i..i + n], &got.triangle[i..i + n]);
    let alpha_tie = |s: usize, a: u32, b: u32| {
        [a, b]
            .iter()
            .any(|&t| t != NO_TRIANGLE && reference.alpha_tie_at(t, x, y, s))
    };
    let mut alpha = [false; crate::abi::MAX_SAMPLES as usize];
    for (s, (&a, &b)) in a.iter().zip(b).enumerate() {
        if a != b && alpha_tie(s, a, b) {
            alpha[s] = true;
        }
    }
    if a.iter()
        .zip(b)
        .zip(&alpha[..n])
        .any(|((a, b), &t)| !t && (*a == NO_TRIANGLE) != (*b == NO_TRIANGLE))
    {
        return Pixel::Coverage;
    }
    let mut tie = false;
    for (s, (&a, &b)) in a.iter().zip(b).enumerate() {
        if a != b && !alpha[s] {
            let da = reference.sample_depth_at(a, x, y, s);
            let db = reference.sample_depth_at(b, x, y, s);
            match (da, db) {
                (Some(da), Some(db)) if (da - db).abs() <= DEPTH_TIE_EPSILON => tie = true,
                _ => return Pixel::Visibility,
            }
        }
    }
    if tie {
        return Pixel::Tie;
    }
    if alpha[..n].contains(&true) {
        return Pixel::AlphaTie;
    }
    let (pa, pb) = (want.color.get_pixel(x, y), got.color.get_pixel(x, y));
    let d = (0..4).map(|c| pa[c].abs_diff(pb[c])).max().unwrap_or(0);
    if d > 1 && reference.shadow_tie_in_pixel(x, y, a) {
        return Pixel::ShadowTie;
    }
    Pixel::Same(d)
}

/// Compares `got` against `want` (normally the reference's own frame), pixel by pixel.
pub fn compare(reference: &Reference, want: &Frame, got: &Frame) -> Result<Agreement> {
    let (w, h) = want.color.dimensions();
    if got.color.dimensions() != (w, h) {
        return Err(Error::InvalidScene(format!(
            "frames differ in size: {:?} vs {:?}",
            (w, h),
            got.color.dimensions()
        )));
    }
    let entries = (w as usize * h as usize) * want.samples.max(1) as usize;
    if got.samples != want.samples
        || want.triangle.len() != entries
        || got.triangle.len() != entries
    {
        return Err(Error::InvalidScene(format!(
            "frames differ in samples or lack triangle ids: {} and {} samples, {} and {} ids",
            want.samples,
            got.samples,
            want.triangle.len(),
            got.triangle.len()
        )));
    }
    let mut r = Agreement::default();
    let mut sq = 0f64;
    for y in 0..h {
        for x in 0..w {
            match classify(reference, want, got, x, y) {
                Pixel::Coverage => r.coverage_px += 1,
                Pixel::Visibility => r.visibility_px += 1,
                Pixel::Tie => r.tie_px += 1,
                Pixel::ShadowTie => r.shadow_tie_px += 1,
                Pixel::AlphaTie => r.alpha_tie_px += 1,
                Pixel::Same(d) => {
                    r.max_abs = r.max_abs.max(d);
                    r.colour_px += 1;
                    let (pa, pb) = (want.color.get_pixel(x, y), got.color.get_pixel(x, y));
                    for c in 0..3 {
                        let e = pa[c] as f64 - pb[c] as f64;
                        sq += e * e;
                    }
                }
            }
        }
    }
    r.rmse = if r.colour_px > 0 {
        (sq / (3 * r.colour_px) as f64).sqrt()
    } else {
        0.0
    };
    r.psnr = if r.rmse > 0.0 {
        20.0 * (255.0 / r.rmse).log10()
    } else {
        f64::INFINITY
    };
    Ok(r)
}

/// Writes `want.png`, `got.png` and `diff.png` into `dir`.  In the diff, magenta marks a
/// coverage difference, red a visibility difference, yellow a depth tie, cyan a shadow tie, orange an alpha tie, and grey levels the
/// colour difference (scaled x32) over a dimmed copy of `want`.
pub fn write_images(dir: &Path, reference: &Reference, want: &Frame, got: &Frame) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let (w, h) = want.color.dimensions();
    let mut diff = RgbaImage::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let p = match classify(reference, want, got, x, y) {
                Pixel::Coverage => Rgba([255, 0, 255, 255]),
                Pixel::Visibility => Rgba([255, 0, 0, 255]),
                Pixel::Tie => Rgba([255, 255, 0, 255]),
                Pixel::ShadowTie => Rgba([0, 255, 255, 255]),
                Pixel::AlphaTie => Rgba([255, 128, 0, 255]),
                Pixel::Same(0) => {
                    let c = want.color.get_pixel(x, y);
                    Rgba([c[0] / 4, c[1] / 4, c[2] / 4, 255])
                }
                Pixel::Same(d) => {
                    let v = (d as u32 * 32).min(255) as u8;
                    Rgba([v, v, v, 255])
                }
            };
            diff.put_pixel(x, y, p);
        }
    }
    for (name, img) in [
        ("want.png", &want.color),
        ("got.png", &got.color),
        ("diff.png", &diff),
    ] {
        let path = dir.join(name);
        img.save(&path).map_err(|e| Error::io(path, e))?;
    }
    Ok(())
}
