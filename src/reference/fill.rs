//! Fill stage of the reference: coverage (contract step 6), depth by ray casting and
//! visibility (step 7).
//!
//! Coverage is decided on the snapped integer vertices with exact i64 arithmetic, so it is
//! bit-identical to the GPU's.  Depth is deliberately computed a different way from the GPU:
//! instead of a plane equation in screen space, a camera ray through the pixel centre is
//! intersected with the triangle's plane in world space, in f64.  Two unrelated methods that
//! agree give far more confidence than one method run twice.

use super::setup::FanTri;
use crate::abi::{SUBPIXEL_HALF, SUBPIXEL_ONE};
use crate::scene::Scene;
use glam::{DMat4, DVec3, DVec4};

const ONE: i64 = SUBPIXEL_ONE as i64;
const HALF: i64 = SUBPIXEL_HALF as i64;

/// The sample points of a pixel (contract step 6): sub-pixel offsets from its top-left
/// corner, and their bounds ([`crate::raster::sample_box`]).
#[derive(Clone, Debug)]
pub(super) struct Pattern {
    /// Offsets (x, y) of the samples, in sub-pixel steps.
    pub offsets: Vec<[i64; 2]>,
    /// (min x, min y, max x, max y) of the offsets.
    pub bounds: [i64; 4],
}

impl Pattern {
    /// The standard pattern of `samples` samples (one of [`crate::raster::SAMPLE_COUNTS`]; the
    /// scene was validated).
    pub(super) fn new(samples: u32) -> Self {
        let step = crate::raster::SAMPLE_STEP as i64;
        let positions = crate::raster::sample_positions(samples).unwrap_or(&[[8, 8]]);
        Pattern {
            offsets: positions
                .iter()
                .map(|p| [p[0] as i64 * step, p[1] as i64 * step])
                .collect(),
            bounds: crate::raster::sample_box(samples).map(|b| b as i64),
        }
    }

    /// Samples per pixel.
    pub(super) fn len(&self) -> usize {
        self.offsets.len()
    }

    /// Sample `s` of pixel (x, y) in sub-pixel units.
    pub(super) fn point(&self, s: usize, x: u32, y: u32) -> [i64; 2] {
        let o = self.offsets[s];
        [ONE * x as i64 + o[0], ONE * y as i64 + o[1]]
    }

    /// Sample `s` of pixel (x, y) in pixels from the image's top-left corner (exact: the
    /// offsets are multiples of 1/16).
    pub(super) fn image_point(&self, s: usize, x: u32, y: u32) -> (f64, f64) {
        let p = self.point(s, x, y);
        (p[0] as f64 / ONE as f64, p[1] as f64 / ONE as f64)
    }
}

/// The pixels that can hold a sample of `pattern` inside the integer bounding box of `t`,
/// clamped to the viewport, as inclusive ranges `(x0, x1, y0, y1)`; `None` when there are
/// none.  With one sample: the pixels whose centres lie inside the box.
pub(super) fn pixel_box(
    t: &FanTri,
    width: u32,
    height: u32,
    pattern: &Pattern,
) -> Option<(u32, u32, u32, u32)> {
    let xs = t.v.map(|p| p[0] as i64);
    let ys = t.v.map(|p| p[1] as i64);
    let b = pattern.bounds;
    let range = |lo: i64, hi: i64, size: u32, omin: i64, omax: i64| {
        // Smallest i with ONE i + omax >= lo, largest with ONE i + omin <= hi.
        let first = (lo - omax + ONE - 1).div_euclid(ONE).max(0);
        let last = (hi - omin).div_euclid(ONE).min(size as i64 - 1);
        (first <= last).then_some((first as u32, last as u32))
    };
    let (x0, x1) = range(*xs.iter().min()?, *xs.iter().max()?, width, b[0], b[2])?;
    let (y0, y1) = range(*ys.iter().min()?, *ys.iter().max()?, height, b[1], b[3])?;
    Some((x0, x1, y0, y1))
}

/// Whether the pixel centre `p` is covered by the edge from `a` to `b` of a triangle whose
/// third vertex is `c`: strictly on `c`'s side of the edge's line, or exactly on the line of
/// a top or left edge.
fn edge_covers(a: [i64; 2], b: [i64; 2], c: [i64; 2], p: [i64; 2]) -> bool {
    // Cross product of (b - a) and (q - a): its sign tells which side of the line q is on.
    let side = |q: [i64; 2]| (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]);
    let (sp, sc) = (side(p), side(c));
    if sp != 0 {
        // Strictly off the line: covered when on the same side as the third vertex.
        return (sp > 0) == (sc > 0);
    }
    let dy = b[1] - a[1];
    if dy == 0 {
        // Horizontal: a top edge when the third vertex is below it (y grows downwards).
        c[1] > a[1]
    } else {
        // Not horizontal: a left edge when the interior, i.e. the third vertex, lies to its
        // right.  The edge's line crosses the height of c at
        //     x_line = a.x + (b.x - a.x) (c.y - a.y) / dy,
        // and c is to the right when c.x > x_line.  Multiplying by dy (and flipping the
        // comparison when dy < 0) keeps it exact in integers.
        let lhs = (c[0] - a[0]) * dy;
        let rhs = (b[0] - a[0]) * (c[1] - a[1]);
        if dy > 0 {
            lhs > rhs
        } else {
            lhs < rhs
        }
    }
}

/// Contract step 6: whether `t` covers the centre of pixel (x, y).
pub(super) fn covers(t: &FanTri, x: u32, y: u32) -> bool {
    covers_point(t, [ONE * x as i64 + HALF, ONE * y as i64 + HALF])
}

/// Contract step 6: whether `t` covers the point `p` (sub-pixel units).
pub(super) fn covers_point(t: &FanTri, p: [i64; 2]) -> bool {
    let v = t.v.map(|p| [p[0] as i64, p[1] as i64]);
    edge_covers(v[0], v[1], v[2], p)
        && edge_covers(v[1], v[2], v[0], p)
        && edge_covers(v[2], v[0], v[1], p)
}

/// Where a camera ray meets the plane of a triangle.
#[derive(Clone, Copy, Debug)]
pub(super) struct Hit {
    /// Depth z/w of the hit point.
    pub depth: f64,
    /// Barycentric coordinates of the hit point (not clamped: a covered pixel centre may
    /// lie a hair outside the exact triangle, because coverage uses snapped vertices).
    pub bary: [f64; 3],
}

/// The camera in f64, for ray casting.
pub(super) struct Rays {
    /// The camera position, where every ray starts; `None` for an orthographic view (a
    /// camera's or a shadow map's), whose rays are parallel.
    eye: Option<DVec3>,
    /// projection * view, f64.
    view_proj: DMat4,
    /// Its inverse: NDC -> world.
    inverse: DMat4,
    width: f64,
    height: f64,
}

impl Rays {
    /// The camera of `scene` at the given resolution, or the orthographic view `ortho` (a
    /// shadow map's).  The f32 camera matrices are the ones both backends start from; the
    /// product and the inverse are formed in f64.
    pub(super) fn new(scene: &Scene, width: u32, height: u32, ortho: Option<glam::Mat4>) -> Self {
        let cam = &scene.camera;
        let (view_proj, eye) = match ortho {
            Some(m) => (m.as_dmat4(), None),
            None => {
                let proj = cam.projection(width as f32 / height as f32).as_dmat4();
                let eye = cam.ortho_half_height.is_none().then(|| cam.eye.as_dvec3());
                (proj * cam.view().as_dmat4(), eye)
            }
        };
        Rays {
            eye,
            view_proj,
            inverse: view_proj.inverse(),
            width: width as f64,
            height: height as f64,
        }
    }

    /// The world-space ray through the image point (sx, sy): its point on the near plane
    /// and the direction from the eye through it.  (Not towards the far plane's point: with
    /// far/near beyond ~1e8 the f32 projection puts the far plane at w = 0.)
    /// The image point (sx, sy) is in pixels from the top-left corner: pixel (x, y) has its
    /// centre at (x + 0.5, y + 0.5).
    pub(super) fn ray_at(&self, sx: f64, sy: f64) -> (DVec3, DVec3) {
        let nx = sx / self.width * 2.0 - 1.0;
        let ny = sy / self.height * 2.0 - 1.0;
        let unproject = |z: f64| {
            let h = self.inverse * DVec4::new(nx, ny, z, 1.0);
            h.truncate() / h.w
        };
        let near = unproject(0.0);
        match self.eye {
            Some(eye) => (near, near - eye),
            None => (near, unproject(1.0) - near),
        }
    }

    /// Depth z/w of a world-space point.
    pub(super) fn depth(&self, p: DVec3) -> f64 {
        let c = self.view_proj * p.extend(1.0);
        c.z / c.w
    }

    /// Intersects the ray through pixel (x, y) with the plane of triangle `p`
    /// (Moller-Trumbore, without its inside-the-triangle tests).  `None` when the ray is
    /// parallel to the plane (or the triangle is degenerate) or the result is not finite.
    pub(super) fn cast(&self, p: &[DVec3; 3], x: u32, y: u32) -> Option<Hit> {
        self.cast_at(p, x as f64 + 0.5, y as f64 + 0.5)
    }

    /// [`Rays::cast`] for the ray through the image point (sx, sy) (see [`Rays::ray_at`]).
    pub(super) fn cast_at(&self, p: &[DVec3; 3], sx: f64, sy: f64) -> Option<Hit> {
        let (orig, dir) = self.ray_at(sx, sy);
        let e1 = p[1] - p[0];
        let e2 = p[2] - p[0];
        let pvec = dir.cross(e2);
        let det = e1.dot(pvec);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let tvec = orig - p[0];
        let u = tvec.dot(pvec) / det;
        let qvec = tvec.cross(e1);
        let v = dir.dot(qvec) / det;
        let t = e2.dot(qvec) / det;
        let depth = self.depth(orig + dir * t);
        let bary = [1.0 - u - v, u, v];
        (depth.is_finite() && bary.iter().all(|b| b.is_finite())).then_some(Hit { depth, bary })
    }
}

/// The visible surface of every sample: pixel by pixel, row-major, the pattern's samples of
/// each pixel in order.
#[derive(Debug, PartialEq)]
pub(super) struct Visibility {
    /// Depth of the visible surface; `f64::INFINITY` where nothing is drawn.
    pub depth: Vec<f64>,
    /// Id of the visible input triangle; `NO_TRIANGLE` where nothing is drawn.
    pub tri: Vec<u32>,
    /// Whether the visible fan piece is a kept back face (two-sided material).
    pub back: Vec<bool>,
    /// With [`Target::alpha_ties`]: whether a triangle covering the sample has an alpha test
    /// there that is a near tie; empty otherwise.
    pub alpha_tie: Vec<bool>,
}

/// Number of worker threads for per-pixel work on an image `rows` high.
pub(super) fn threads(rows: u32) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    cores.min(rows as usize).max(1)
}

/// Rows per band when `rows` rows are split over `threads` bands.
pub(super) fn band_rows(rows: u32, threads: usize) -> usize {
    (rows as usize).div_ceil(threads.max(1)).max(1)
}

/// What every fill of one frame shares: the camera rays, the size and the sample pattern.
pub(super) struct Target<'a> {
    pub rays: &'a Rays,
    pub width: u32,
    pub height: u32,
    pub pattern: &'a Pattern,
    /// With cut-outs in the scene: whether input triangle `t` keeps a covered sample where its
    /// barycentrics are `b` (its alpha test, `crate::raster` step 6).
    pub keeps: Option<&'a (dyn Fn(u32, [f64; 3]) -> bool + Sync)>,
    /// Where given: whether input triangle `t`'s alpha test at barycentrics `b` is a near tie;
    /// every sample where a covering triangle's is gets [`Visibility::alpha_tie`] (shadow maps
    /// record them so that their lookups can report the tie).
    pub alpha_ties: Option<&'a (dyn Fn(u32, [f64; 3]) -> bool + Sync)>,
}

/// Runs coverage and visibility for all fan triangles.  `world(t)` gives the world-space
/// vertices of input triangle `t`.
pub(super) fn run(
    fans: &[FanTri],
    world: &(impl Fn(u32) -> [DVec3; 3] + Sync),
    target: &Target<'_>,
) -> Visibility {
    run_banded(fans, world, target, threads(target.height))
}

/// [`run`] with the image split into `threads` horizontal bands, one thread each.
///
/// Each band walks every fan triangle in order, restricted to its own rows, so each pixel
/// sees exactly the same sequence of candidates as in a single pass: the result does not
/// depend on the number of bands (checked in the tests).  The bands only buy wall-clock
/// time for the large images of the tests.
pub(super) fn run_banded(
    fans: &[FanTri],
    world: &(impl Fn(u32) -> [DVec3; 3] + Sync),
    target: &Target<'_>,
    threads: usize,
) -> Visibility {
    let (width, height) = (target.width, target.height);
    let n = width as usize * height as usize * target.pattern.len();
    let mut vis = Visibility {
        depth: vec![f64::INFINITY; n],
        tri: vec![crate::abi::NO_TRIANGLE; n],
        back: vec![false; n],
        alpha_tie: vec![false; if target.alpha_ties.is_some() { n } else { 0 }],
    };
    let rows = band_rows(height, threads);
    let chunk = rows * width as usize * target.pattern.len();
    std::thread::scope(|scope| {
        let mut ties = vis.alpha_tie.chunks_mut(chunk);
        let bands = vis
            .depth
            .chunks_mut(chunk)
            .zip(vis.tri.chunks_mut(chunk))
            .zip(vis.back.chunks_mut(chunk));
        for (b, ((depth, tri), back)) in bands.enumerate() {
            let first_row = (b * rows) as u32;
            let alpha_tie = ties.next().unwrap_or_default();
            scope.spawn(move || {
                let band = Band {
                    first_row,
                    depth,
                    tri,
                    back,
                    alpha_tie,
                };
                fill_band(fans, world, target, band);
            });
        }
    });
    vis
}

/// The rows `first_row..first_row + depth.len() / (width * samples)` of the visibility
/// buffers.
struct Band<'a> {
    first_row: u32,
    depth: &'a mut [f64],
    tri: &'a mut [u32],
    back: &'a mut [bool],
    /// Empty without [`Target::alpha_ties`].
    alpha_tie: &'a mut [bool],
}

/// Coverage and visibility of all `fans` within one band of rows.
fn fill_band(
    fans: &[FanTri],
    world: &impl Fn(u32) -> [DVec3; 3],
    target: &Target<'_>,
    band: Band<'_>,
) {
    let (width, pattern) = (target.width, target.pattern);
    let n = pattern.len();
    let band_end = band.first_row + (band.depth.len() / (width as usize * n)) as u32;
    for fan in fans {
        let Some((x0, x1, y0, y1)) = pixel_box(fan, width, target.height, pattern) else {
            continue;
        };
        let (y0, y1) = (y0.max(band.first_row), y1.min(band_end - 1));
        if y0 > y1 {
            continue;
        }
        let p = world(fan.tri);
        for y in y0..=y1 {
            for x in x0..=x1 {
                for s in 0..n {
                    if !covers_point(fan, pattern.point(s, x, y)) {
                        continue;
                    }
                    // A sample whose ray misses the plane has no depth to compare; it can only
                    // happen for a triangle seen exactly edge-on, which snapping almost surely
                    // culls already.  Such a sample is left to the other triangles.
                    let (sx, sy) = pattern.image_point(s, x, y);
                    let Some(hit) = target.rays.cast_at(&p, sx, sy) else {
                        continue;
                    };
                    let i = ((y - band.first_row) as usize * width as usize + x as usize) * n + s;
                    if target.alpha_ties.is_some_and(|tie| tie(fan.tri, hit.bary)) {
                        band.alpha_tie[i] = true;
                    }
                    if target.keeps.is_some_and(|keeps| !keeps(fan.tri, hit.bary)) {
                        continue;
                    }
                    let (d, id) = (band.depth[i], band.tri[i]);
                    // Smallest depth wins; exactly equal depths go to the smaller id.
                    if hit.depth < d || (hit.depth == d && fan.tri < id) {
                        band.depth[i] = hit.depth;
                        band.tri[i] = fan.tri;
                        band.back[i] = fan.back;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fan triangle from pixel-unit coordinates (multiplied by 256).
    fn tri(v: [[f64; 2]; 3]) -> FanTri {
        FanTri {
            tri: 0,
            v: v.map(|p| p.map(|c| (c * 256.0).round() as i32)),
            back: false,
        }
    }

    /// Hit count per pixel of a list of triangles over a w x h viewport.
    fn hits(tris: &[FanTri], w: u32, h: u32) -> Vec<u32> {
        let mut count = vec![0; (w * h) as usize];
        for t in tris {
            if let Some((x0, x1, y0, y1)) = pixel_box(t, w, h, &Pattern::new(1)) {
                for y in y0..=y1 {
                    for x in x0..=x1 {
                        if covers(t, x, y) {
                            count[(y * w + x) as usize] += 1;
                        }
                    }
                }
            }
        }
        count
    }

    /// Coverage must not depend on where the vertex list starts or on its orientation.
    fn orders(v: [[f64; 2]; 3]) -> Vec<[[f64; 2]; 3]> {
        let [a, b, c] = v;
        vec![
            [a, b, c],
            [b, c, a],
            [c, a, b],
            [a, c, b],
            [c, b, a],
            [b, a, c],
        ]
    }

    #[test]
    fn top_left_rule_on_square_with_vertices_on_pixel_centres() {
        // Square with corners on the centres of pixels (2,2) and (6,6): left and top edges
        // are included, right and bottom excluded, so exactly x, y in 2..6 is covered.
        let c = |x: f64, y: f64| [x + 0.5, y + 0.5];
        let (tl, tr, br, bl) = (c(2.0, 2.0), c(6.0, 2.0), c(6.0, 6.0), c(2.0, 6.0));
        let splits = [[[tl, tr, br], [tl, br, bl]], [[tl, tr, bl], [tr, br, bl]]];
        for split in splits {
            for o0 in orders(split[0]) {
                for o1 in orders(split[1]) {
                    let count = hits(&[tri(o0), tri(o1)], 10, 10);
                    for y in 0..10 {
                        for x in 0..10 {
                            let expect = (2..6).contains(&x) && (2..6).contains(&y);
                            assert_eq!(count[y * 10 + x], expect as u32, "pixel ({x},{y})");
                        }
                    }
                }
            }
        }
    }

    /// Independent point-in-convex-polygon test in f64: `Some(true)` strictly inside,
    /// `Some(false)` strictly outside, `None` on the boundary (where the top-left rule
    /// decides and the polygon alone does not).
    fn in_convex(q: &[[f64; 2]], p: [f64; 2]) -> Option<bool> {
        let sides: Vec<f64> = (0..q.len())
            .map(|i| {
                let (a, b) = (q[i], q[(i + 1) % q.len()]);
                (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
            })
            .collect();
        if sides.iter().all(|&s| s > 0.0) || sides.iter().all(|&s| s < 0.0) {
            Some(true)
        } else if sides.iter().any(|&s| s > 0.0) && sides.iter().any(|&s| s < 0.0) {
            Some(false)
        } else {
            None
        }
    }

    #[test]
    fn shared_edges_cover_each_pixel_once() {
        // Two quads: one whose diagonals both pass through pixel centres, one at odd
        // sub-pixel positions.  Each is split along either diagonal, in every vertex order.
        let quads = [
            [[1.5, 1.5], [14.5, 2.5], [13.5, 13.5], [2.5, 10.5]],
            [
                [1.3, 1.7],
                [13.5, 3.5],
                [15.0 + 3.0 / 256.0, 14.25],
                [2.75, 11.5],
            ],
        ];
        for q in quads {
            let mut coverage: Option<Vec<u32>> = None;
            for split in [[[0, 1, 2], [0, 2, 3]], [[0, 1, 3], [1, 2, 3]]] {
                let [s0, s1] = split.map(|ix| ix.map(|i| q[i]));
                for o0 in orders(s0) {
                    for o1 in orders(s1) {
                        let count = hits(&[tri(o0), tri(o1)], 17, 17);
                        for y in 0..17 {
                            for x in 0..17 {
                                let c = count[y * 17 + x];
                                let centre = [x as f64 + 0.5, y as f64 + 0.5];
                                match in_convex(&q, centre) {
                                    Some(true) => assert_eq!(c, 1, "pixel ({x},{y})"),
                                    Some(false) => assert_eq!(c, 0, "pixel ({x},{y})"),
                                    None => assert!(c <= 1, "pixel ({x},{y})"),
                                }
                            }
                        }
                        // The union does not depend on the split or the order.
                        match &coverage {
                            None => coverage = Some(count),
                            Some(c) => assert_eq!(c, &count),
                        }
                    }
                }
            }
            // And it covers about the quad's area in pixels (shoelace formula).
            let area: f64 = (0..4)
                .map(|i| {
                    let (a, b) = (q[i], q[(i + 1) % 4]);
                    a[0] * b[1] - a[1] * b[0]
                })
                .sum::<f64>()
                .abs()
                / 2.0;
            let covered: u32 = coverage.unwrap().iter().sum();
            assert!(
                (covered as f64 - area).abs() < 0.15 * area,
                "{covered} vs {area}"
            );
        }
    }

    #[test]
    fn pixel_box_clamps_and_rounds_towards_centres() {
        let t = tri([[0.5, 0.5], [2.49, 0.5], [0.5, 3.6]]);
        let one = Pattern::new(1);
        assert_eq!(pixel_box(&t, 10, 10, &one), Some((0, 1, 0, 3)));
        let big = tri([[-100.0, -100.0], [100.0, -100.0], [0.0, 100.0]]);
        assert_eq!(pixel_box(&big, 10, 8, &one), Some((0, 9, 0, 7)));
        let off = tri([[20.0, 0.0], [30.0, 0.0], [25.0, 5.0]]);
        assert_eq!(pixel_box(&off, 10, 10, &one), None);
    }
}
