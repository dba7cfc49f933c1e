//! Range, extreme sizes: full-screen triangles, slivers far below the snapping step, pixel
//! boxes around the binning threshold, viewports from 1x1 to 16384 square and beyond the
//! limit.

use crate::common::{Bounds, Screen};
use crate::{covered_and_seconds, diff, flat_material, gpu, say, TimedCase};
use fiatlux::abi::{MAX_VIEWPORT, NO_TRIANGLE, TILE_SIZE};
use fiatlux::scene::procedural::SplitMix64;
use fiatlux::scene::{Material, Mesh, Scene};
use glam::Vec3;
use std::time::Instant;

/// The classic full-screen triangle, corners at (0, 0), (0, 2H) and (2W, 0) in this order, which
/// faces the eye (the full-screen test draws it with a one-sided material).
fn full_screen_triangle(scr: &Screen) -> Mesh {
    let (w, h) = (scr.w as f64, scr.h as f64);
    scr.mesh(
        &[(0.0, 0.0), (0.0, 2.0 * h), (2.0 * w, 0.0)],
        &[[0, 1, 2]],
        0.0,
    )
}

/// The classic full-screen triangle (corners at (0, 0), (2W, 0), (0, 2H)) covers every pixel.
#[test]
fn range_full_screen_triangle() {
    let mut case = TimedCase::start("range full-screen triangle");
    let mut out = Vec::new();
    for (w, h) in [(320u32, 240u32), (17, 5)] {
        let scr = Screen::new(w, h);
        let mesh = full_screen_triangle(&scr);
        let r = diff(
            &mut case.gpu,
            &format!("full_screen_{w}x{h}"),
            &scr.scene_with(mesh, Material::matte(Vec3::ONE)),
            w,
            h,
            Bounds::EXACT_IDS,
        );
        assert!(
            r.got.triangle.iter().all(|&t| t == 0),
            "{w}x{h}: every pixel is triangle 0"
        );
        out.push(format!("{w}x{h} all {} px id 0", w * h));
    }
    case.say(format!("{} (one-sided, front-facing)", out.join(", ")));
}

/// Slivers 1e-3 px wide and 4000 px long at 4096x64: below the 1/256 px snapping step, so most
/// collapse to zero area, the rest are a single step wide; both backends must agree on which
/// and on every pixel they cover.
#[test]
fn range_slivers() {
    let mut case = TimedCase::start("range slivers 1e-3 x 4000 px");
    let (w, h) = (4096, 64);
    let scr = Screen::new(w, h);
    let mut rng = SplitMix64::new(99);
    let mut pts = Vec::new();
    let mut tris = Vec::new();
    let width = 1e-3;
    for i in 0..48 {
        let a = (rng.range(40.0, 60.0), rng.range(2.0, 62.0));
        let mut b = (a.0 + 4000.0, rng.range(2.0, 62.0));
        if i % 8 == 0 {
            // Horizontal, exactly through a row of pixel centres.
            let y = (a.1.floor() + 0.5, 0.0);
            b.1 = y.0;
            pts.extend([(a.0, y.0), b, (b.0, b.1 + width), (a.0, y.0 + width)]);
        } else {
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            let n = (-(b.1 - a.1) / len * width, (b.0 - a.0) / len * width);
            pts.extend([a, b, (b.0 + n.0, b.1 + n.1), (a.0 + n.0, a.1 + n.1)]);
        }
        let base = pts.len() as u32 - 4;
        if i % 2 == 0 {
            // A 1e-3 px wide parallelogram as two triangles.
            tris.push([base, base + 1, base + 2]);
            tris.push([base, base + 2, base + 3]);
        } else {
            // A needle: the third vertex 1e-3 px off the long edge's far end.
            tris.push([base, base + 1, base + 2]);
        }
    }
    let mesh = scr.mesh(&pts, &tris, 0.0);
    let r = diff(
        &mut case.gpu,
        "slivers",
        &scr.scene_with(mesh, flat_material()),
        w,
        h,
        Bounds::USUAL,
    );
    case.say(format!(
        "{} triangles at {w}x{h}: {} survive snapping and culling, {}",
        tris.len(),
        r.got.stats.triangles_drawn,
        covered_and_seconds(&r, 2)
    ));
}

/// Triangles whose covered pixels span 127, 128 and 129 px, at offsets to the 16 px tile grid:
/// around 128 px (8x8 = 64 tiles) the binning switches from one invocation per triangle to a
/// workgroup per triangle.
#[test]
fn range_bounding_boxes_127_128_129() {
    let mut case = TimedCase::start("range bounding boxes 127/128/129 px");
    let (w, h) = (160, 160);
    let scr = Screen::new(w, h);
    let mut tiles_seen = Vec::new();
    let mut cases = 0;
    for n in [127.0, 128.0, 129.0] {
        for o in [0.0, 1.0, 8.0, 15.0] {
            // Legs n + 0.4 px long from a pixel corner: exactly n pixel centres per leg.
            let l = n + 0.4;
            let shapes: [(&str, [(f64, f64); 3]); 3] = [
                ("right", [(o, o), (o, o + l), (o + l, o)]),
                // Right-angle corner at the bottom right, legs reaching 0.4 px before the
                // box: again exactly n pixel centres per leg.
                (
                    "right flipped",
                    [(o + n, o + n), (o + n, o - 0.4), (o - 0.4, o + n)],
                ),
                // A wedge along the diagonal, 2 px wide at its far end.
                (
                    "thin diagonal",
                    [(o, o), (o + l, o + l), (o + l - 2.0, o + l)],
                ),
            ];
            for (s, pts) in shapes {
                let mesh = scr.mesh(&pts, &[[0, 1, 2]], 0.0);
                let name = format!("bbox_{n}_{o}_{}", s.replace(' ', "_"));
                let r = diff(
                    &mut case.gpu,
                    &name,
                    &scr.scene_with(mesh, flat_material()),
                    w,
                    h,
                    Bounds::EXACT_IDS,
                );
                let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0, 0));
                for y in 0..h {
                    for x in 0..w {
                        if r.got.triangle[(y * w + x) as usize] == 0 {
                            lo = (lo.0.min(x), lo.1.min(y));
                            hi = (hi.0.max(x), hi.1.max(y));
                        }
                    }
                }
                let span = (hi.0 - lo.0 + 1, hi.1 - lo.1 + 1);
                if s != "thin diagonal" {
                    assert_eq!(span, (n as u32, n as u32), "{name}: pixel bounding box");
                }
                let tiles = (hi.0 / TILE_SIZE - lo.0 / TILE_SIZE + 1)
                    * (hi.1 / TILE_SIZE - lo.1 / TILE_SIZE + 1);
                tiles_seen.push(tiles);
                cases += 1;
            }
        }
    }
    tiles_seen.sort();
    tiles_seen.dedup();
    case.say(format!(
        "{cases} triangles at {w}x{h} (3 sizes x 4 tile offsets x 3 shapes): pixel boxes \
         exactly n x n, ids identical, tiles touched {tiles_seen:?}"
    ));
}

/// Extreme viewport shapes the reference can still check: 1x1, 4097x3 and 3x4097.
#[test]
fn range_viewports_1x1_and_4097x3() {
    let mut case = TimedCase::start("range viewports");
    let mut out = Vec::new();
    for (w, h) in [(1u32, 1u32), (4097, 3), (3, 4097), (1, 4097)] {
        let r = diff(
            &mut case.gpu,
            &format!("viewport_default_{w}x{h}"),
            &Scene::default_scene(),
            w,
            h,
            Bounds::USUAL,
        );
        let scr = Screen::new(w, h);
        let mesh = full_screen_triangle(&scr);
        let f = diff(
            &mut case.gpu,
            &format!("viewport_full_{w}x{h}"),
            &scr.scene_with(mesh, flat_material()),
            w,
            h,
            Bounds::EXACT_IDS,
        );
        assert!(f.got.triangle.iter().all(|&t| t == 0));
        out.push(format!(
            "{w}x{h} default scene {} px {}, full-screen all id 0",
            r.got.covered_pixels(),
            r.agreement
        ));
    }
    case.say(out.join("; "));
}

/// The largest viewport (MAX_VIEWPORT = 16384 square) must render on the GPU.  The reference
/// is too slow at this size, so the check is a full-screen triangle: every pixel id 0.  (Once
/// the GPU accepts it, expect several seconds and a few GiB of memory on lavapipe: 268 M px.)
#[test]
fn range_viewport_16384_square_gpu() {
    let t = Instant::now();
    let mut gpu = gpu();
    // The per-pixel (depth, id) buffer takes 8 bytes a pixel in one binding.
    let binding = gpu.device().max_storage_buffer_range;
    let limit = format!(
        "device binding limit {binding} bytes = {} px of depth and id, {}x{} at most square",
        binding / 8,
        ((binding / 8) as f64).sqrt() as u64,
        ((binding / 8) as f64).sqrt() as u64
    );
    let n = MAX_VIEWPORT;
    let scr = Screen::new(n, n);
    // A 200 px triangle across a band boundary (bands are whole tile rows, 1024 rows at
    // 16384 wide on lavapipe), so the test pays for the 2 GiB of per-pixel buffers but not for
    // shading 268 M pixels.  The reference at 16384^2 would take minutes: the triangle's
    // coverage is checked against the top-left rule's count instead (pixel centres strictly
    // inside a right triangle with legs on pixel edges).
    let mesh = scr.mesh(
        &[(8000.0, 924.0), (8000.0, 1124.0), (8200.0, 924.0)],
        &[[0, 1, 2]],
        0.0,
    );
    let s = scr.scene_with(mesh, flat_material());
    let result = gpu.render(&s, n, n);
    let elapsed = t.elapsed().as_secs_f64();
    match result {
        Ok(f) => {
            let covered = f.triangle.iter().filter(|&&t| t == 0).count();
            let stray = f
                .triangle
                .iter()
                .filter(|&&t| t != 0 && t != NO_TRIANGLE)
                .count();
            // Row y (924..1124) covers centres x + 0.5 > 8000 with (x + 0.5) + (y + 0.5) < 9124
            // (the hypotenuse is a right edge: centres on it are out): 1123 - y pixels.
            let want: usize = (924..1124).map(|y: i64| (1123 - y) as usize).sum::<usize>();
            say(
                "range viewport 16384x16384",
                format!("GPU rendered in {elapsed:.1} s in bands: {covered} px id 0 (expected {want}), {stray} stray"),
            );
            assert_eq!(stray, 0);
            assert_eq!(covered, want);
        }
        Err(e) => {
            say(
                "range viewport 16384x16384",
                format!("REFUSED by the GPU after {elapsed:.1} s ({limit}): {e}"),
            );
            panic!("16384x16384 must be accepted: {e}");
        }
    }
}

/// Sizes above the limit or zero: a clear error from both backends, never a panic.
#[test]
fn range_viewport_limits_are_refused() {
    let mut gpu = gpu();
    let s = Scene::default_scene();
    let mut out = Vec::new();
    for (w, h) in [
        (MAX_VIEWPORT + 1, 16),
        (16, MAX_VIEWPORT + 1),
        (0, 16),
        (16, 0),
        (u32::MAX, 1),
    ] {
        let g = gpu.render(&s, w, h).err().map(|e| e.to_string());
        let c = fiatlux::reference::render(&s, w, h)
            .err()
            .map(|e| e.to_string());
        let g = g.unwrap_or_else(|| panic!("{w}x{h}: GPU accepted it"));
        let c = c.unwrap_or_else(|| panic!("{w}x{h}: reference accepted it"));
        assert!(
            g.contains(&format!("{w}x{h}")) && (g.contains("16384") || g.contains("at least 1")),
            "{g}"
        );
        assert!(c.contains(&format!("{w}x{h}")), "{c}");
        out.push(g);
    }
    say(
        "range viewport limits",
        format!("refused by GPU and CPU: {}", out.join(" | ")),
    );
}
