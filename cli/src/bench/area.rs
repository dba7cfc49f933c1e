//! The sweep's silhouette error against the true image: how much of each pixel's area the
//! exact disc of the analytic sphere covers, against the fraction of the pixel's samples the
//! mesh covers.

use fiatlux::abi::NO_TRIANGLE;
use fiatlux::scene::Scene;
use fiatlux::Frame;
use glam::DVec3;

/// Strips of the integration across a pixel: the disc's chord is exact in y, the integral in
/// x a midpoint sum over this many strips.  Its error is at most about a strip's width times
/// the chord's change across it where the circle is steep (1/256² of a pixel and less
/// elsewhere), far below the 1/16 a pixel of 16 samples resolves.
const STRIPS: u32 = 256;

/// A disc in pixel coordinates (x right, y down, pixel (x, y) spans [x, x+1] x [y, y+1]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Disc {
    /// Centre x.
    pub cx: f64,
    /// Centre y.
    pub cy: f64,
    /// Radius.
    pub r: f64,
}

impl Disc {
    /// The exact image of a sphere of `radius` at `center` that the camera of `scene` looks
    /// at (its target): a sphere on the optical axis projects to a circle about the image
    /// centre, of radius tan(asin(r / d)) in units of the image plane at distance 1.
    pub(crate) fn of_sphere(scene: &Scene, center: DVec3, radius: f64, w: u32, h: u32) -> Disc {
        let cam = &scene.camera;
        let d = (cam.eye.as_dvec3() - center).length();
        let rho = (radius / d).clamp(-1.0, 1.0).asin().tan();
        let px_per_unit = h as f64 / 2.0 / (cam.fov_y as f64 / 2.0).tan();
        Disc {
            cx: w as f64 / 2.0,
            cy: h as f64 / 2.0,
            r: rho * px_per_unit,
        }
    }

    /// The half-length of the disc's chord at x, or 0 beyond it.
    fn half_chord(&self, x: f64) -> f64 {
        let dx = (x - self.cx).abs();
        if dx >= self.r {
            return 0.0;
        }
        // (r - dx)(r + dx), not r² - dx²: no cancellation for large discs.
        ((self.r - dx) * (self.r + dx)).sqrt()
    }

    /// The fraction of pixel (x, y)'s area inside the disc, in [0, 1].
    ///
    /// Pixels wholly inside or outside are 1 or 0 at once; the others are integrated strip
    /// by strip ([`STRIPS`]), each strip's overlap with the chord exact.
    pub(crate) fn area_in_pixel(&self, x: u32, y: u32) -> f64 {
        let (x0, y0) = (x as f64, y as f64);
        let (x1, y1) = (x0 + 1.0, y0 + 1.0);
        // Nearest and farthest points of the pixel from the centre.
        let near = DVec3::new(
            self.cx.clamp(x0, x1) - self.cx,
            self.cy.clamp(y0, y1) - self.cy,
            0.0,
        )
        .length();
        let far_x = (x0 - self.cx).abs().max((x1 - self.cx).abs());
        let far_y = (y0 - self.cy).abs().max((y1 - self.cy).abs());
        if near >= self.r {
            return 0.0;
        }
        if far_x * far_x + far_y * far_y <= self.r * self.r {
            return 1.0;
        }
        let step = 1.0 / STRIPS as f64;
        let mut sum = 0.0;
        for k in 0..STRIPS {
            let x = x0 + (k as f64 + 0.5) * step;
            let s = self.half_chord(x);
            let lo = (self.cy - s).max(y0);
            let hi = (self.cy + s).min(y1);
            sum += (hi - lo).max(0.0);
        }
        (sum * step).clamp(0.0, 1.0)
    }
}

/// The area-weighted coverage error of a frame against a disc.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct AreaError {
    /// Sum over every pixel of |area fraction inside the disc - fraction of samples covered|,
    /// in pixels.
    pub sum_px: f64,
    /// Pixels the disc's boundary crosses (area fraction strictly between 0 and 1).
    pub boundary_px: u64,
    /// The mean of the per-pixel error over those pixels.
    pub boundary_mean: f64,
}

/// The area-weighted coverage error of `frame` (its per-sample triangle ids, any sample
/// count) against `disc`.
pub(crate) fn area_error(frame: &Frame, disc: &Disc) -> AreaError {
    let (w, h) = frame.color.dimensions();
    let n = frame.samples.max(1) as usize;
    let mut e = AreaError::default();
    let mut boundary_sum = 0.0;
    for (i, samples) in frame.triangle.chunks(n).enumerate().take((w * h) as usize) {
        let (x, y) = (i as u32 % w, i as u32 / w);
        let truth = disc.area_in_pixel(x, y);
        let covered = samples.iter().filter(|&&t| t != NO_TRIANGLE).count() as f64 / n as f64;
        let d = (truth - covered).abs();
        e.sum_px += d;
        if truth > 0.0 && truth < 1.0 {
            e.boundary_px += 1;
            boundary_sum += d;
        }
    }
    e.boundary_mean = if e.boundary_px > 0 {
        boundary_sum / e.boundary_px as f64
    } else {
        0.0
    };
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixels_inside_outside_and_halved() {
        let d = Disc {
            cx: 50.0,
            cy: 40.0,
            r: 10.0,
        };
        assert_eq!(d.area_in_pixel(50, 40), 1.0); // fully inside
        assert_eq!(d.area_in_pixel(44, 36), 1.0);
        assert_eq!(d.area_in_pixel(0, 0), 0.0); // outside
        assert_eq!(d.area_in_pixel(61, 40), 0.0);
        // A disc so large that its edge is a straight line across the pixel: a vertical
        // half-plane through the pixel's centre covers half of it, so do a horizontal and a
        // diagonal one.
        let big = 1e6;
        let half = |cx: f64, cy: f64| Disc { cx, cy, r: big }.area_in_pixel(3, 7);
        for f in [
            half(3.5 - big, 7.5),
            half(3.5 + big, 7.5),
            half(3.5, 7.5 - big),
            half(3.5 - big / 2f64.sqrt(), 7.5 - big / 2f64.sqrt()),
        ] {
            assert!((f - 0.5).abs() < 1e-5, "{f}");
        }
        // The disc of radius 1 about the pixel's corner: the pixel holds a quarter of it.
        let q = Disc {
            cx: 3.0,
            cy: 7.0,
            r: 1.0,
        }
        .area_in_pixel(3, 7);
        assert!((q - std::f64::consts::FRAC_PI_4).abs() < 1e-4, "{q}");
        // The areas of all pixels add up to the disc's.
        let total: f64 = (30..70)
            .flat_map(|x| (20..60).map(move |y| (x, y)))
            .map(|(x, y)| d.area_in_pixel(x, y))
            .sum();
        let exact = std::f64::consts::PI * 100.0;
        assert!((total - exact).abs() < 1e-3, "{total} vs {exact}");
    }

    #[test]
    fn error_counts_fractions_of_samples() {
        // A 2x1 frame of 4 samples: pixel 0 half covered by the disc, 1 of 4 samples covered;
        // pixel 1 outside, 2 of 4 covered.
        let disc = Disc {
            cx: 0.5 - 1e6,
            cy: 0.5,
            r: 1e6,
        };
        let t = 7;
        let frame = Frame {
            color: image::RgbaImage::new(2, 1),
            samples: 4,
            depth: Vec::new(),
            triangle: vec![
                t,
                NO_TRIANGLE,
                NO_TRIANGLE,
                NO_TRIANGLE,
                t,
                t,
                NO_TRIANGLE,
                NO_TRIANGLE,
            ],
            stats: Default::default(),
        };
        let e = area_error(&frame, &disc);
        assert_eq!(e.boundary_px, 1);
        assert!((e.sum_px - (0.25 + 0.5)).abs() < 1e-5, "{e:?}");
        assert!((e.boundary_mean - 0.25).abs() < 1e-5, "{e:?}");
    }
}
