//! Density: nothing dropped, however many triangles land on one tile, pixel or bin buffer.

use crate::common::{Bounds, Screen};
use crate::{covered_and_seconds, diff, flat_material, gpu, say, say_timed};
use fiatlux::abi::{NO_TRIANGLE, TILE_SIZE};
use fiatlux::scene::procedural::SplitMix64;
use fiatlux::scene::Mesh;
use std::f64::consts::TAU;
use std::time::Instant;

/// 10^6 sub-pixel triangles in one 16x16 tile (the whole viewport), about 3900 over each
/// pixel centre.  Vertices are shared from a pool of 60 per pixel (3e6 separate vertices would
/// not fit one storage buffer binding).  Per pixel one triangle, at a random id, lies in front
/// of all others (depth 0.05 against >= 0.2), so the winner is known by construction; the
/// rest are random triples of the pool around the centre, drawn in random order.  Nothing may
/// be dropped: same drawn count as the reference, at most one bin entry per drawn triangle
/// (the viewport is one tile), and the ids identical to the construction and the reference.
#[test]
fn density_million_subpixel_triangles_in_one_tile() {
    let t = Instant::now();
    let (w, h) = (TILE_SIZE, TILE_SIZE);
    let scr = Screen::new(w, h);
    let count = 1_000_000usize;
    let pixels = (w * h) as usize;
    let (pool, front) = (60usize, 3usize);
    let mut rng = SplitMix64::new(1_000_000);
    let mut positions = Vec::with_capacity(pixels * pool);
    // Each triangle, with the pixel it is the front one for.
    let mut tris: Vec<([u32; 3], Option<usize>)> = Vec::with_capacity(count);
    for p in 0..pixels {
        let (cx, cy) = ((p as u32 % w) as f64 + 0.5, (p as u32 / w) as f64 + 0.5);
        let base = positions.len() as u32;
        let mut px = Vec::with_capacity(pool);
        let a0 = rng.range(0.0, TAU);
        for k in 0..pool {
            let (r, a, depth) = if k < front {
                (0.4, a0 + TAU * k as f64 / 3.0, 0.05)
            } else {
                (
                    rng.range(0.05, 0.45),
                    rng.range(0.0, TAU),
                    rng.range(0.2, 0.95),
                )
            };
            let q = (cx + r * a.cos(), cy + r * a.sin());
            px.push(q);
            positions.push(scr.approx(q.0, q.1, Screen::z_for_depth(depth)));
        }
        tris.push(([base, base + 1, base + 2], Some(p)));
        let wanted = count / pixels + (p < count % pixels) as usize;
        let mut made = 1;
        while made < wanted {
            let mut v = [0usize; 3];
            for k in &mut v {
                *k = front + rng.below(pool - front);
            }
            if v[0] == v[1] || v[1] == v[2] || v[0] == v[2] {
                continue;
            }
            // Keep triples whose (unrounded) triangle holds the pixel centre.
            let side =
                |a: (f64, f64), b: (f64, f64)| (b.0 - a.0) * (cy - a.1) - (b.1 - a.1) * (cx - a.0);
            let s = [
                side(px[v[0]], px[v[1]]),
                side(px[v[1]], px[v[2]]),
                side(px[v[2]], px[v[0]]),
            ];
            if !(s.iter().all(|&x| x > 0.0) || s.iter().all(|&x| x < 0.0)) {
                continue;
            }
            tris.push((v.map(|k| base + k as u32), None));
            made += 1;
        }
    }
    assert_eq!(tris.len(), count);
    for i in (1..count).rev() {
        tris.swap(i, rng.below(i + 1));
    }
    let mut designated = vec![NO_TRIANGLE; pixels];
    for (id, (_, d)) in tris.iter().enumerate() {
        if let Some(p) = d {
            designated[*p] = id as u32;
        }
    }
    let mesh = Screen::facing(positions, tris.iter().map(|(t, _)| *t).collect());
    let s = scr.scene_with(mesh, flat_material());
    let built = t.elapsed().as_secs_f64();
    let mut gpu = gpu();
    let r = diff(&mut gpu, "million_in_one_tile", &s, w, h, Bounds::EXACT_IDS);
    let wrong = r
        .got
        .triangle
        .iter()
        .zip(&designated)
        .filter(|(g, d)| g != d)
        .count();
    let (drawn, cpu_drawn, bins) = (
        r.got.stats.triangles_drawn,
        r.want.stats.triangles_drawn,
        r.got.stats.bin_entries,
    );
    say(
        "density 1e6 sub-pixel triangles in one tile",
        format!(
            "{count} triangles at {w}x{h}: GPU drew {drawn} (CPU {cpu_drawn}), {bins} bin \
             entries, {} px covered, {wrong} px differ from the front-by-construction, ids \
             identical to the CPU; build {built:.1} s, CPU {:.1} s, GPU {:.1} s",
            r.got.covered_pixels(),
            r.cpu_s,
            r.gpu_s
        ),
    );
    assert_eq!(wrong, 0);
    assert_eq!(
        drawn, cpu_drawn,
        "the GPU drew a different number of triangles"
    );
    // The viewport is one tile: at most one bin entry per drawn triangle (a drawn triangle
    // whose snapped shape misses the centre may get none).
    assert!(
        bins <= drawn,
        "{bins} bin entries for {drawn} triangles in one tile"
    );
}

/// 2000 overlapping, interpenetrating triangles of about screen size.
#[test]
fn density_overlapping_screen_size_triangles() {
    let t = Instant::now();
    let (w, h) = (320, 240);
    let scr = Screen::new(w, h);
    let mut rng = SplitMix64::new(2000);
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for i in 0..2000u32 {
        for _ in 0..3 {
            let z = rng.range(-0.6, 0.4) as f32;
            positions.push(scr.approx(rng.range(-200.0, 520.0), rng.range(-200.0, 440.0), z));
        }
        triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    let mesh = Mesh::from_triangles(positions, triangles).unwrap();
    let s = scr.scene_with(mesh, flat_material());
    let mut gpu = gpu();
    // Bins must fit one storage buffer binding; a refusal with a clear message is acceptable
    // (and recorded), a wrong image is not.
    match gpu.render(&s, w, h) {
        Err(e) => {
            say(
                "density 2000 screen-size triangles",
                format!("GPU refused: {e}"),
            );
            assert!(
                e.to_string().contains("storage buffer"),
                "unclear error: {e}"
            );
        }
        Ok(_) => {
            let r = diff(&mut gpu, "overlapping_2000", &s, w, h, Bounds::USUAL);
            say_timed(
                "density 2000 screen-size triangles",
                t,
                format!(
                    "{w}x{h}: {} drawn, {} bin entries, {}",
                    r.got.stats.triangles_drawn,
                    r.got.stats.bin_entries,
                    covered_and_seconds(&r, 1)
                ),
            );
        }
    }
}

/// More (triangle, tile) pairs than one storage buffer binding holds (128 MiB, 16.8 M entries
/// on lavapipe): 34,000 copies of one sliver along a whole 8192 px row (512 tiles each),
/// stacked at distinct depths.  A horizontal sliver touches every tile of its bounding box, so
/// binning does no wasted work, and spans two pixel rows, so fill would be cheap if the GPU
/// accepted it.  The answer is known without the reference: the coverage of one copy, every
/// pixel owned by the nearest copy.  Either that, or an error that says why.
#[test]
fn density_bins_beyond_one_binding() {
    let t = Instant::now();
    let (w, h) = (8192, 16);
    let scr = Screen::new(w, h);
    let copies = 34_000u32;
    // Unrounded positions on exact sub-pixel steps: every copy snaps to the same vertices.
    let pts = [(0.25, 8.5), (8191.75, 8.5), (8191.75, 9.5)];
    let snapped: Vec<(i32, i32)> = pts
        .iter()
        .map(|&(x, y)| scr.snapped(scr.at(x, y, 0.0)))
        .collect();
    let mut order: Vec<u32> = (0..copies).collect();
    let mut rng = SplitMix64::new(3000);
    for i in (1..order.len()).rev() {
        order.swap(i, rng.below(i + 1));
    }
    let mut positions = Vec::with_capacity(3 * copies as usize);
    let mut triangles = Vec::with_capacity(copies as usize);
    let mut nearest_copy = (u32::MAX, 0u32);
    for c in 0..copies {
        let level = order[c as usize];
        let z = Screen::z_for_depth(0.05 + 0.9 * level as f64 / copies as f64);
        for (k, &(x, y)) in pts.iter().enumerate() {
            let p = scr.at(x, y, z);
            assert_eq!(
                scr.snapped(p),
                snapped[k],
                "copy {c} does not snap like the others"
            );
            positions.push(p);
        }
        triangles.push([3 * c, 3 * c + 1, 3 * c + 2]);
        if level < nearest_copy.0 {
            nearest_copy = (level, c);
        }
    }
    let single = {
        let m = Screen::facing(positions[..3].to_vec(), vec![[0, 1, 2]]);
        fiatlux::reference::render(&scr.scene_with(m, flat_material()), w, h).unwrap()
    };
    let mesh = Screen::facing(positions, triangles);
    let s = scr.scene_with(mesh, flat_material());
    let built = t.elapsed().as_secs_f64();
    let mut gpu = gpu();
    let t = Instant::now();
    let result = gpu.render(&s, w, h);
    let elapsed = t.elapsed().as_secs_f64();
    let case = "density bins beyond one binding";
    match result {
        Err(e) => {
            say(
                case,
                format!(
                    "{copies} stacked row-long slivers at {w}x{h} (build {built:.1} s): GPU \
                     refused with a clear error after {elapsed:.1} s: {e}"
                ),
            );
            assert!(
                e.to_string().contains("storage buffer"),
                "unclear error: {e}"
            );
        }
        Ok(f) => {
            let mut wrong = 0;
            for (g, c) in f.triangle.iter().zip(&single.triangle) {
                let want = if *c == NO_TRIANGLE {
                    NO_TRIANGLE
                } else {
                    nearest_copy.1
                };
                wrong += (*g != want) as usize;
            }
            say(
                case,
                format!(
                    "{copies} stacked row-long slivers at {w}x{h}: rendered, {} bin entries, \
                     {} px covered, {wrong} px wrong; {elapsed:.1} s",
                    f.stats.bin_entries,
                    single.covered_pixels()
                ),
            );
            assert_eq!(wrong, 0);
        }
    }
}
