//! The rasterization contract both backends implement, and the host-side tiling maths.
//!
//! Coverage must agree between the GPU path and the CPU reference bit for bit, so the steps
//! that decide it are specified here operation by operation, in IEEE-754 binary32 arithmetic
//! with no fused multiply-add (the shaders mark these values `precise`):
//!
//! 1. **Clip position.** For object matrix `M = projection * view * model` (computed once on the
//!    host in f32 by [`object_clip_matrix`], column-major `M[col][row]`) and object-space vertex
//!    `(x, y, z)`: `c[k] = ((M[0][k]*x + M[1][k]*y) + M[2][k]*z) + M[3][k]` for k = 0..3.
//!    A triangle with any non-finite clip coordinate is dropped.
//! 2. **Plane distances**, in this order: near `z`; far `w - z`; left `gx*w + x`; right
//!    `gx*w - x`; top `gy*w + y`; bottom `gy*w - y`, where `gx, gy` are the guard-band bounds of
//!    [`ndc_scale`].  A vertex is inside a plane when its distance is `>= 0`.
//! 3. **Clipping.** A triangle with all three vertices outside one plane is rejected.  One with
//!    every vertex inside every plane is kept as it is.  Otherwise it is clipped by
//!    Sutherland-Hodgman against each plane in the order above: walking the polygon edges
//!    (cur, next), cur is kept when inside; where the edge crosses the plane the new vertex is
//!    computed *from the inside end `a` toward the outside end `b`*, so that two triangles
//!    sharing an edge produce the same point: `t = da / (da - db)`, `v[k] = a[k] + t*(b[k] - a[k])`.
//!    Distances are recomputed from coordinates for each plane.  Fewer than 3 vertices: rejected.
//! 4. **Snapping.** Each polygon vertex maps to sub-pixel coordinates (8 bits, y down)
//!    `X = roundEven((x / w + 1) * sx)`, `Y = roundEven((y / w + 1) * sy)`, with `sx = width*128`,
//!    `sy = height*128` (exact in f32), as i32.
//! 5. **Triangles** are the fan `(p0, p_i, p_i+1)` of the clipped polygon.  Each has the signed
//!    area `A = (X1-X0)(Y2-Y0) - (Y1-Y0)(X2-X0)` (i64).  `A == 0`: culled.  `A < 0` is
//!    front-facing (counter-clockwise as the viewer sees it, the OBJ convention); `A > 0` is
//!    back-facing and culled when the object's material is one-sided.  A triangle whose
//!    bounding box holds no pixel centre of the viewport covers nothing and is culled too.
//! 6. **Coverage.** A frame has `n` samples per pixel ([`SAMPLE_COUNTS`]); sample `s` of pixel
//!    (x, y) lies at `(256x + 16 px_s, 256y + 16 py_s)`, where `(px_s, py_s)` is Vulkan's
//!    standard position in sixteenths of a pixel ([`sample_positions`]): with one sample, the
//!    pixel centre `(256x + 128, 256y + 128)`.  A sample is covered when it is strictly inside
//!    each edge, or exactly on an edge that is a *top* edge (horizontal, with the third vertex
//!    below it) or a *left* edge (not horizontal, with the triangle's interior to its right), as
//!    in Vulkan's rasterization rules.  The "no pixel centre" cull of step 5 reads "no sample
//!    point": the box of pixels a triangle can touch is bounded by [`sample_box`].
//!
//!    **Cut-outs.** A covered sample of a triangle whose material is a cut-out
//!    ([`crate::scene::Cutout`]) is kept only where its alpha test passes.  With `b` the
//!    barycentrics of the *input* triangle at the sample point (as step 8 rebuilds them),
//!    `uv = b0 uv0 + b1 uv1 + b2 uv2`, transformed by the alpha map's scale and offset and
//!    wrapped by its modes, picks the texel `(floor(u W), floor((1 - v) H))` of level 0 (W x H,
//!    indices wrapped like the coordinates): the nearest texel, whose alpha `a` (0..=255) keeps
//!    the sample when `a >= T`, with the integer `T = alpha_threshold(alpha, cutoff)` fixed on
//!    the host.  Without the map, texture coordinates or per-pixel shading (where no map
//!    applies), `a = 255`.  Both renderers compare the same integers; only the texel index comes
//!    from f32 barycentrics on the GPU and f64 ones in the reference, so a sample within
//!    [`ALPHA_TIE_UV`] of a texel boundary whose two sides decide differently is an *alpha tie*,
//!    reported like a depth tie.  Shadow maps run the same test.
//! 7. **Visibility**, per sample.  Of the triangles covering a sample, the one with the smallest
//!    depth z/w at the sample wins; equal depths go to the smaller triangle id.  Triangle ids
//!    number the scene's triangles object by object, in order.
//! 8. **Shading** (f32 on the GPU, f64 in the reference): perspective-correct interpolation of
//!    the world position and of the world normal, then the Phong equation of
//!    [`crate::reference`]'s docs.  Back faces of two-sided materials use the negated normal.
//!    The barycentrics are those of the *input* triangle at the shaded point, however it was
//!    clipped.  The GPU rebuilds them at each shaded point from the triangle's three clip
//!    positions (b_i proportional to the 2D homogeneous determinant of the point's ray and the
//!    other two vertices: no division by w, so triangles through the near plane need no special
//!    case); the reference casts a ray against the triangle in f64.  Both are the exact
//!    barycentrics, so the reference needs no rule of its own: the two agree to f32 rounding.
//!    Depth for visibility (step 7) is not rebuilt: it comes from the plane setup fits through
//!    the (clipped) triangle, anchored at the centre of each raster triangle's pixel box.
//!    With several samples, a pixel's covered samples are shaded in groups.  Taking the lowest
//!    sample not yet grouped, with triangle `T`, its group is every ungrouped sample showing
//!    `T` and, when surfaces are merged ([`crate::scene::Antialias::merge_surfaces`]) and `T`
//!    is not flat-shaded, every ungrouped sample showing one of the first two other triangles
//!    (in sample order among the ungrouped samples) that shares a vertex with `T`.  The
//!    group is shaded once, with `T`: at the pixel centre when it holds all the pixel's samples,
//!    else at the centroid of its samples (inside `T` when the group is `T`'s alone, so no
//!    attribute is extrapolated beyond it).  With per-sample shading every sample is its own
//!    group, shaded at its own position.  The pixel's colour is the mean of its samples'
//!    colours (each clamped to [0, 1]; uncovered samples take the background): a box filter.

use crate::abi::{GUARD_BAND_PX, MAX_SAMPLES, SAMPLE_GRID, SUBPIXEL_HALF, SUBPIXEL_ONE, TILE_SIZE};
use crate::scene::Scene;
use glam::Mat4;

/// Largest difference in depth (z/w) between two surfaces for which the backends may pick
/// different winners: the GPU evaluates depth in f32 from a plane equation, the reference in
/// f64 by ray casting, and f32 carries ~6e-8 relative error per operation.
pub const DEPTH_TIE_EPSILON: f64 = 1e-5;

/// How far, in texture coordinates relative to `1 + |uv|`, the GPU's f32 texture coordinates may
/// stray from the reference's f64 ones at a sample: the barycentrics carry a few f32 roundings
/// of products of clip coordinates (~1e-7 relative each), and uv sums three of them weighted.
/// A cut-out sample whose alpha test changes within this distance is an alpha tie.
pub const ALPHA_TIE_UV: f64 = 4e-6;

/// The smallest texel alpha (0..=255) a sample of a cut-out with constant `alpha` and threshold
/// `cutoff` keeps: the least `a` with `alpha * a / 255 >= cutoff`, or 256 when none is (the
/// surface is absent).  Both renderers compare texel alphas against it as integers.
///
/// ```
/// use fiatlux::raster::alpha_threshold;
/// assert_eq!(alpha_threshold(1.0, 0.5), 128); // 127/255 < 0.5 <= 128/255
/// assert_eq!(alpha_threshold(1.0, 0.0), 0);   // everything kept
/// assert_eq!(alpha_threshold(0.25, 0.5), 256); // nothing kept
/// ```
pub fn alpha_threshold(alpha: f32, cutoff: f32) -> u32 {
    let (alpha, cutoff) = (alpha as f64, cutoff as f64);
    (0..=255u32)
        .find(|&a| alpha * (a as f64 / 255.0) >= cutoff)
        .unwrap_or(256)
}

/// The threshold of `material`'s cut-out ([`alpha_threshold`]), 0 (keep every sample) when it
/// has none.
pub fn material_alpha_threshold(material: &crate::scene::Material) -> u32 {
    material
        .cutout
        .map_or(0, |c| alpha_threshold(c.alpha, c.cutoff))
}

/// The clip matrix `projection * view * model` of one object, in f32.
pub fn object_clip_matrix(scene: &Scene, object: usize, width: u32, height: u32) -> Mat4 {
    scene.view_projection(width, height) * scene.objects[object].transform
}

/// `(sx, sy, gx, gy)`: NDC -> sub-pixel scale per axis and the guard band as NDC bounds.
///
/// `gx = GUARD_BAND_PX / (width / 2)`: a clipped vertex lies at most GUARD_BAND_PX pixels from
/// the viewport centre, which keeps every sub-pixel coordinate under 2^24 (see abi.rs).
pub fn ndc_scale(width: u32, height: u32) -> [f32; 4] {
    let (w, h) = (width as f32, height as f32);
    [
        w * SUBPIXEL_HALF as f32,
        h * SUBPIXEL_HALF as f32,
        GUARD_BAND_PX / (w * 0.5),
        GUARD_BAND_PX / (h * 0.5),
    ]
}

/// The sample counts a frame may have: the powers of two up to [`MAX_SAMPLES`].
pub const SAMPLE_COUNTS: [u32; 5] = [1, 2, 4, 8, 16];

/// Vulkan's standard sample positions (the `standardSampleLocations` table of the
/// specification), in 1/16 pixel from the pixel's top-left corner, x then y.
const POSITIONS_1: [[u8; 2]; 1] = [[8, 8]];
const POSITIONS_2: [[u8; 2]; 2] = [[12, 12], [4, 4]];
const POSITIONS_4: [[u8; 2]; 4] = [[6, 2], [14, 6], [2, 10], [10, 14]];
const POSITIONS_8: [[u8; 2]; 8] = [
    [9, 5],
    [7, 11],
    [13, 9],
    [5, 3],
    [3, 13],
    [1, 7],
    [11, 15],
    [15, 1],
];
const POSITIONS_16: [[u8; 2]; 16] = [
    [9, 9],
    [7, 5],
    [5, 10],
    [12, 7],
    [3, 6],
    [10, 13],
    [13, 11],
    [11, 3],
    [6, 14],
    [8, 1],
    [4, 2],
    [2, 12],
    [0, 8],
    [15, 4],
    [14, 15],
    [1, 0],
];

/// The sample positions of a frame of `samples` samples per pixel, in 1/[`SAMPLE_GRID`] pixel
/// from the pixel's top-left corner; `None` for a count not in [`SAMPLE_COUNTS`].
///
/// ```
/// let four = fiatlux::raster::sample_positions(4).unwrap();
/// assert_eq!(four[0], [6, 2]); // (0.375, 0.125) px
/// assert_eq!(fiatlux::raster::sample_positions(1).unwrap(), &[[8, 8]]); // the centre
/// assert!(fiatlux::raster::sample_positions(3).is_none());
/// ```
pub fn sample_positions(samples: u32) -> Option<&'static [[u8; 2]]> {
    Some(match samples {
        1 => &POSITIONS_1,
        2 => &POSITIONS_2,
        4 => &POSITIONS_4,
        8 => &POSITIONS_8,
        16 => &POSITIONS_16,
        _ => return None,
    })
}

/// Sub-pixel steps per 1/[`SAMPLE_GRID`] pixel.
pub const SAMPLE_STEP: i32 = SUBPIXEL_ONE / SAMPLE_GRID as i32;

/// The checks of a sample count and a resolution are the renderers' limits, in
/// [`crate::limits`]; re-exported here for the callers that name them in this module.
pub use crate::limits::{check_resolution, check_samples};

/// The smallest and largest sample offsets within a pixel, in sub-pixel steps:
/// `(min x, min y, max x, max y)`.  A triangle can cover a sample of pixel x only when
/// `256x + min x <= its largest X` and `256x + max x >= its smallest X` (and so for y).
pub fn sample_box(samples: u32) -> [i32; 4] {
    let p = sample_positions(samples).unwrap_or(&POSITIONS_1);
    let axis = |k: usize| {
        let lo = p.iter().map(|q| q[k]).min().unwrap_or(8) as i32;
        let hi = p.iter().map(|q| q[k]).max().unwrap_or(8) as i32;
        (lo * SAMPLE_STEP, hi * SAMPLE_STEP)
    };
    let ((x0, x1), (y0, y1)) = (axis(0), axis(1));
    [x0, y0, x1, y1]
}

/// The positions of `samples` packed for the shaders (FrameUniforms.sample_positions).
pub(crate) fn packed_sample_positions(samples: u32) -> [u32; 4] {
    let mut words = [0u32; 4];
    for (s, p) in sample_positions(samples)
        .unwrap_or(&POSITIONS_1)
        .iter()
        .enumerate()
    {
        words[s / 4] |= (p[0] as u32 | (p[1] as u32) << 4) << (8 * (s % 4));
    }
    words
}

const _: () = assert!(POSITIONS_16.len() == MAX_SAMPLES as usize);

/// Number of tiles (columns, rows) covering the viewport.
pub(crate) fn tile_grid(width: u32, height: u32) -> (u32, u32) {
    (width.div_ceil(TILE_SIZE), height.div_ceil(TILE_SIZE))
}

/// Converts a colour channel in [0, 1] (clamped) to a byte, rounding to nearest.
pub fn to_unorm8(c: f64) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// The depth of a visibility key (depth bits << 32 | triangle id, fill's atomic minimum):
/// infinity where no triangle was drawn (id [`crate::abi::NO_TRIANGLE`]).  The host's one decoder of the
/// keys; `shaders/shadow_resolve.comp` is the device's.
pub fn depth_of_key(key: u64) -> f32 {
    if key as u32 == crate::abi::NO_TRIANGLE {
        f32::INFINITY
    } else {
        f32::from_bits((key >> 32) as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_patterns_are_distinct_points_inside_the_pixel() {
        for n in SAMPLE_COUNTS {
            let p = sample_positions(n).unwrap();
            assert_eq!(p.len(), n as usize);
            assert!(p.iter().all(|q| q[0] < 16 && q[1] < 16));
            let mut sorted = p.to_vec();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), p.len(), "{n} samples: a position repeats");
        }
        assert!(check_samples(4).is_ok());
        assert!(check_samples(0).is_err() && check_samples(32).is_err());
    }

    #[test]
    fn sample_box_and_packing_describe_the_positions() {
        assert_eq!(sample_box(1), [128; 4]);
        // 16 samples reach the pixel's top and left edges (offset 0) and 15/16 of it.
        assert_eq!(sample_box(16), [0, 0, 240, 240]);
        for n in SAMPLE_COUNTS {
            let words = packed_sample_positions(n);
            for (s, p) in sample_positions(n).unwrap().iter().enumerate() {
                let byte = (words[s / 4] >> (8 * (s % 4))) & 0xFF;
                assert_eq!([byte & 15, byte >> 4], [p[0] as u32, p[1] as u32]);
            }
        }
    }
}
