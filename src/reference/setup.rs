//! Setup stage of the reference: contract steps 2-5 (plane distances, clipping, snapping,
//! fan triangulation, signed area and culling), in f32 exactly as the contract spells them.
//!
//! Everything here decides *which* pixels a triangle covers, so nothing is allowed to be
//! "more accurate" than the contract: the same f32 operations in the same order, with no
//! fused multiply-add, give the same snapped integer vertices as the GPU.

use super::vertex::Vertices;
use crate::abi::SUBPIXEL_ONE;
use crate::raster::{ndc_scale, sample_box};
use crate::scene::Scene;

/// One input triangle of the scene, the unit that triangle ids number.
#[derive(Clone, Copy, Debug)]
pub(super) struct InputTri {
    /// Global indices of its vertices into [`Vertices`].
    pub v: [usize; 3],
    /// Index of its material in the scene.
    pub material: usize,
}

/// A snapped triangle that survived setup: one piece of the fan of a clipped triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FanTri {
    /// Id of the input triangle it came from.
    pub tri: u32,
    /// Snapped vertices `(X, Y)` in sub-pixel units (8 fractional bits, y down).
    pub v: [[i32; 2]; 3],
    /// Back-facing (signed area > 0) and kept because the material is two-sided.
    pub back: bool,
}

/// What setup did with one input triangle (the categories of the frame counters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Outcome {
    /// At least one fan triangle survived.
    Drawn,
    /// Culled as back-facing (one-sided material).
    Backface,
    /// Outside a clip plane, or entirely beyond one side of the view frustum.
    Frustum,
    /// Non-finite, zero area, or no pixel centre covered.
    Degenerate,
}

/// Input triangles per outcome, and how many needed clipping.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Counts {
    pub backface: u64,
    pub frustum: u64,
    pub degenerate: u64,
    pub clipped: u64,
}

/// Output of the setup stage.
pub(super) struct Setup {
    /// Outcome counts over all input triangles.
    pub counts: Counts,
    /// The input triangles in id order.
    pub tris: Vec<InputTri>,
    /// Surviving fan triangles, grouped by input triangle in id order.
    pub fans: Vec<FanTri>,
    /// `fans[first[t]..first[t + 1]]` are the pieces of input triangle `t` (len = tris + 1).
    pub first: Vec<usize>,
}

/// Number of clipping planes, in contract order: near, far, left, right, top, bottom.
const PLANES: usize = 6;

/// Signed distance of clip-space vertex `v` to plane `plane` (contract step 2); inside is
/// `>= 0`.  `gx`, `gy` are the guard-band bounds in NDC.
fn distance(plane: usize, v: [f32; 4], gx: f32, gy: f32) -> f32 {
    let [x, y, z, w] = v;
    match plane {
        0 => z,
        1 => w - z,
        2 => gx * w + x,
        3 => gx * w - x,
        4 => gy * w + y,
        5 => gy * w - y,
        _ => unreachable!("there are {PLANES} planes"),
    }
}

/// The point where edge (a, b) crosses a plane, `a` inside (distance `da >= 0`) and `b`
/// outside (`db < 0`).  Always interpolating from the inside end makes the result independent
/// of the direction in which the edge is walked, so neighbours sharing the edge agree.
fn intersect(a: [f32; 4], da: f32, b: [f32; 4], db: f32) -> [f32; 4] {
    let t = da / (da - db);
    let mut v = [0.0f32; 4];
    for (k, out) in v.iter_mut().enumerate() {
        *out = a[k] + t * (b[k] - a[k]);
    }
    v
}

/// Sutherland-Hodgman against the six planes in contract order (step 3).  Returns the
/// clipped polygon; fewer than 3 vertices means nothing is left.
pub(super) fn clip_polygon(tri: [[f32; 4]; 3], gx: f32, gy: f32) -> Vec<[f32; 4]> {
    let mut poly: Vec<[f32; 4]> = tri.to_vec();
    for plane in 0..PLANES {
        if poly.len() < 3 {
            // A convex polygon clipped by a plane keeps 0 or at least 3 vertices, so this
            // only ends the work early; it cannot change the result.
            break;
        }
        // Distances are recomputed from the (possibly new) coordinates for each plane.
        let d: Vec<f32> = poly.iter().map(|&v| distance(plane, v, gx, gy)).collect();
        let mut out = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let j = (i + 1) % poly.len();
            let (cur_in, next_in) = (d[i] >= 0.0, d[j] >= 0.0);
            if cur_in {
                out.push(poly[i]);
            }
            if cur_in && !next_in {
                out.push(intersect(poly[i], d[i], poly[j], d[j]));
            } else if !cur_in && next_in {
                out.push(intersect(poly[j], d[j], poly[i], d[i]));
            }
        }
        poly = out;
    }
    poly
}

/// Contract step 4: NDC -> sub-pixel coordinates, rounding half to even (GLSL roundEven).
pub(super) fn snap(v: [f32; 4], sx: f32, sy: f32) -> [i32; 2] {
    let [x, y, _, w] = v;
    let fx = ((x / w + 1.0) * sx).round_ties_even();
    let fy = ((y / w + 1.0) * sy).round_ties_even();
    // The guard band keeps |fx|, |fy| under 2^24, so the conversion is exact.
    [fx as i32, fy as i32]
}

/// Signed area (twice the area, in sub-pixel units squared) of contract step 5.
pub(super) fn signed_area(v: &[[i32; 2]; 3]) -> i64 {
    let [x0, y0] = [v[0][0] as i64, v[0][1] as i64];
    let [x1, y1] = [v[1][0] as i64, v[1][1] as i64];
    let [x2, y2] = [v[2][0] as i64, v[2][1] as i64];
    (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)
}

/// Clips, snaps, triangulates and culls one input triangle, appending its surviving fan
/// triangles to `out`.  Returns nothing: a triangle that is dropped simply adds no pieces.
pub(super) fn setup_triangle(
    id: u32,
    clip: [[f32; 4]; 3],
    two_sided: bool,
    width: u32,
    height: u32,
    sample_box: [i32; 4],
    out: &mut Vec<FanTri>,
) -> (Outcome, bool) {
    // Step 1's rule: any non-finite clip coordinate drops the triangle.
    if clip.iter().flatten().any(|c| !c.is_finite()) {
        return (Outcome::Degenerate, false);
    }
    let [sx, sy, gx, gy] = ndc_scale(width, height);
    let inside = |plane: usize, v: [f32; 4]| distance(plane, v, gx, gy) >= 0.0;
    // Trivial reject: all three vertices outside one plane.
    if (0..PLANES).any(|p| clip.iter().all(|&v| !inside(p, v))) {
        return (Outcome::Frustum, false);
    }
    // Entirely beyond one side of the view frustum: it covers no pixel.  Only the counters
    // see the difference from the no-pixel-centre cull below.
    let beyond = |k: usize, sign: f32| clip.iter().all(|v| sign * v[k] > v[3]);
    if beyond(0, 1.0) || beyond(0, -1.0) || beyond(1, 1.0) || beyond(1, -1.0) {
        return (Outcome::Frustum, false);
    }
    // Trivial accept: every vertex inside every plane, kept as it is.  (Sutherland-Hodgman
    // would return the same three vertices, but the contract states it as its own case.)
    let all_inside = (0..PLANES).all(|p| clip.iter().all(|&v| inside(p, v)));
    let poly = if all_inside {
        clip.to_vec()
    } else {
        clip_polygon(clip, gx, gy)
    };
    if poly.len() < 3 {
        return (Outcome::Frustum, !all_inside);
    }
    let snapped: Vec<[i32; 2]> = poly.iter().map(|&v| snap(v, sx, sy)).collect();
    // Step 5: the fan (p0, p_i, p_i+1).
    let mut outcome = Outcome::Degenerate;
    for i in 1..snapped.len() - 1 {
        let v = [snapped[0], snapped[i], snapped[i + 1]];
        let area = signed_area(&v);
        if area > 0 && !two_sided {
            outcome = Outcome::Backface;
            continue;
        }
        if area == 0 || !holds_sample(&v, width, height, sample_box) {
            continue;
        }
        out.push(FanTri {
            tri: id,
            v,
            back: area > 0,
        });
    }
    let drawn = out.last().is_some_and(|f| f.tri == id);
    (if drawn { Outcome::Drawn } else { outcome }, !all_inside)
}

/// Whether the triangle's bounding box can hold a sample point of a pixel of the viewport
/// (with one sample, a pixel centre): if not, it covers nothing and is culled (this only
/// changes the count of drawn triangles).  `sample_box` is [`crate::raster::sample_box`].
fn holds_sample(v: &[[i32; 2]; 3], width: u32, height: u32, sample_box: [i32; 4]) -> bool {
    let one = SUBPIXEL_ONE as i64;
    let axis = |k: usize, size: u32| {
        let lo = v.iter().map(|p| p[k] as i64).min().unwrap();
        let hi = v.iter().map(|p| p[k] as i64).max().unwrap();
        let (omin, omax) = (sample_box[k] as i64, sample_box[k + 2] as i64);
        // Pixels c with a sample offset in [omin, omax] that can land in [lo, hi]:
        // c*one + omax >= lo and c*one + omin <= hi, clamped to 0..size.
        let first = (lo - omax).div_euclid(one) + i64::from((lo - omax).rem_euclid(one) != 0);
        let last = (hi - omin).div_euclid(one);
        first.max(0) <= last.min(size as i64 - 1)
    };
    axis(0, width) && axis(1, height)
}

/// Runs the setup stage on every input triangle.
pub(super) fn run(scene: &Scene, vertices: &Vertices, width: u32, height: u32) -> Setup {
    let n = scene.triangle_count();
    let sample_box = sample_box(scene.antialias.samples);
    let mut s = Setup {
        counts: Counts::default(),
        tris: Vec::with_capacity(n),
        fans: Vec::with_capacity(n),
        first: Vec::with_capacity(n + 1),
    };
    for (o, object) in scene.objects.iter().enumerate() {
        let base = vertices.base[o];
        let two_sided = scene.materials[object.material].two_sided;
        for t in &object.mesh.triangles {
            let v = t.map(|i| base + i as usize);
            // Scene::validate caps the triangle count below NO_TRIANGLE / 2, so ids fit a u32.
            let id = s.tris.len() as u32;
            s.tris.push(InputTri {
                v,
                material: object.material,
            });
            s.first.push(s.fans.len());
            let clip = v.map(|i| vertices.clip[i]);
            let (outcome, clipped) =
                setup_triangle(id, clip, two_sided, width, height, sample_box, &mut s.fans);
            let c = &mut s.counts;
            c.clipped += clipped as u64;
            match outcome {
                Outcome::Drawn => {}
                Outcome::Backface => c.backface += 1,
                Outcome::Frustum => c.frustum += 1,
                Outcome::Degenerate => c.degenerate += 1,
            }
        }
    }
    s.first.push(s.fans.len());
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snapping_rounds_half_to_even() {
        // 64x64: sx = sy = 8192.  x/w = 0.5/8192 gives X = 8192.5 -> 8192 (even).
        let [sx, sy, ..] = ndc_scale(64, 64);
        assert_eq!(
            snap([0.5 / 8192.0, 1.5 / 8192.0, 0.0, 1.0], sx, sy),
            [8192, 8194]
        );
        assert_eq!(snap([-1.0, 1.0, 0.0, 1.0], sx, sy), [0, 16384]);
    }

    #[test]
    fn clipping_interpolates_from_the_inside_end() {
        // The same edge walked in both directions must give bit-identical points.
        let a = [0.3f32, -0.7, 0.2, 1.0];
        let b = [0.1f32, 0.4, -0.9, 1.3];
        let (gx, gy) = (2.0, 2.0);
        let p = clip_polygon([a, b, [0.0, 0.0, 0.5, 1.0]], gx, gy);
        let q = clip_polygon([b, a, [0.0, 0.0, 0.5, 1.0]], gx, gy);
        let on_near = |poly: &[[f32; 4]]| {
            let mut v: Vec<[u32; 4]> = poly
                .iter()
                .filter(|v| v[2] < 0.05)
                .map(|v| v.map(f32::to_bits))
                .collect();
            v.sort();
            v
        };
        assert!(!on_near(&p).is_empty());
        assert_eq!(on_near(&p), on_near(&q));
        assert!(p.iter().all(|v| v[2] >= 0.0));
    }

    #[test]
    fn non_finite_and_outside_triangles_are_dropped() {
        let mut out = Vec::new();
        let ok = [
            [0.0, 0.0, 0.5, 1.0],
            [0.5, 0.0, 0.5, 1.0],
            [0.0, 0.5, 0.5, 1.0],
        ];
        let mut bad = ok;
        bad[1][0] = f32::NAN;
        setup_triangle(0, bad, true, 64, 64, sample_box(1), &mut out);
        assert!(out.is_empty());
        // Entirely behind the near plane.
        let behind = ok.map(|[x, y, _, w]| [x, y, -0.5, w]);
        setup_triangle(0, behind, true, 64, 64, sample_box(1), &mut out);
        assert!(out.is_empty());
        setup_triangle(7, ok, true, 64, 64, sample_box(1), &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].tri, 7);
    }
}
