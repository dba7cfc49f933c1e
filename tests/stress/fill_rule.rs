//! The fill rule: vertices and edges exactly on pixel centres are decided by the top-left
//! rule, identically on both backends.

use crate::common::{Bounds, Screen};
use crate::{diff, flat_material, TimedCase};
use fiatlux::scene::procedural::SplitMix64;
use fiatlux::scene::Material;
use glam::Vec3;

/// Triangles with vertices and edges exactly on pixel centres, horizontal and vertical edges,
/// and boxes one sub-pixel step beside the centres: the triangle-id buffers of the two backends
/// must be identical bit for bit, and the shapes whose coverage the top-left rule fixes must
/// cover exactly those pixels.
#[test]
fn fill_rule_on_pixel_centres() {
    let mut case = TimedCase::start("fill rule on pixel centres");
    let (cols, rows, cell) = (12u32, 8u32, 8u32);
    let (w, h) = (cols * cell, rows * cell);
    let scr = Screen::new(w, h);
    // Each cell: triangles in cell-local pixel coordinates, and the expected (pixel count,
    // first covered column and row) where the rule fixes them.
    type Tri = [(f64, f64); 3];
    let c = |i: f64, j: f64| (i + 0.5, j + 0.5);
    type Cell = (String, Vec<Tri>, Option<(usize, u32, u32)>);
    let mut cells: Vec<Cell> = vec![
        (
            "square 4x4".into(),
            vec![
                [c(0., 0.), c(4., 0.), c(4., 4.)],
                [c(0., 0.), c(4., 4.), c(0., 4.)],
            ],
            Some((16, 0, 0)),
        ),
        // Legs on the top and left edges are in, the hypotenuse (right) is out: i + j <= 3.
        (
            "top-left half".into(),
            vec![[c(0., 0.), c(4., 0.), c(0., 4.)]],
            Some((10, 0, 0)),
        ),
        // The complement: its hypotenuse is a left edge, so in; right and bottom legs out.
        (
            "bottom-right half".into(),
            vec![[c(4., 0.), c(4., 4.), c(0., 4.)]],
            Some((6, 1, 1)),
        ),
    ];
    let corners = [c(0., 0.), c(6., 0.), c(6., 6.), c(0., 6.)];
    for k in 0..4 {
        let tri = [corners[k], corners[(k + 1) % 4], corners[(k + 3) % 4]];
        cells.push((format!("right corner {k}"), vec![tri], None));
        cells.push((
            format!("right corner {k} cw"),
            vec![[tri[0], tri[2], tri[1]]],
            None,
        ));
    }
    for (name, tri) in [
        ("slopes 1/2", [c(0., 0.), c(6., 3.), c(0., 6.)]),
        ("slopes 2", [c(0., 0.), c(3., 6.), c(6., 0.)]),
        ("slope 1", [c(0., 0.), c(6., 6.), c(0., 6.)]),
        ("slope -1", [c(0., 6.), c(6., 0.), c(6., 6.)]),
    ] {
        cells.push((name.into(), vec![tri], None));
    }
    // A 4x4 box moved by -1, 0, +1 sub-pixel steps: still 16 pixels, shifted by one pixel
    // exactly when its left (top) edge passes the centres.
    let step = 1.0 / 256.0;
    for dx in [-1.0, 0.0, 1.0] {
        for dy in [-1.0, 0.0, 1.0] {
            let (ox, oy) = (0.5 + dx * step, 0.5 + dy * step);
            let p = [
                (ox, oy),
                (ox + 4.0, oy),
                (ox + 4.0, oy + 4.0),
                (ox, oy + 4.0),
            ];
            cells.push((
                format!("box offset ({dx}, {dy})/256"),
                vec![[p[0], p[1], p[2]], [p[0], p[2], p[3]]],
                Some((16, (dx > 0.0) as u32, (dy > 0.0) as u32)),
            ));
        }
    }
    let mut rng = SplitMix64::new(2024);
    while cells.len() < (cols * rows) as usize {
        let v: Vec<(f64, f64)> = (0..3)
            .map(|_| c(rng.below(8) as f64, rng.below(8) as f64))
            .collect();
        let area = (v[1].0 - v[0].0) * (v[2].1 - v[0].1) - (v[1].1 - v[0].1) * (v[2].0 - v[0].0);
        if area != 0.0 {
            cells.push(("random lattice".into(), vec![[v[0], v[1], v[2]]], None));
        }
    }
    // One mesh, each cell's triangles with their own vertices, shifted into the cell.
    let mut pts = Vec::new();
    let mut tris = Vec::new();
    let mut ranges = Vec::new();
    for (i, (_, ts, _)) in cells.iter().enumerate() {
        let (ox, oy) = (
            ((i as u32 % cols) * cell) as f64,
            ((i as u32 / cols) * cell) as f64,
        );
        let first = tris.len() as u32;
        for tri in ts {
            let base = pts.len() as u32;
            pts.extend(tri.iter().map(|&(x, y)| (x + ox, y + oy)));
            tris.push([base, base + 1, base + 2]);
        }
        ranges.push(first..tris.len() as u32);
    }
    let mesh = scr.mesh(&pts, &tris, 0.0);
    let mut total_px = [0usize; 2];
    let mut checked = 0;
    for (side, material) in [
        ("two-sided", flat_material()),
        ("one-sided", Material::plastic(Vec3::new(0.3, 0.7, 0.4))),
    ]
    .into_iter()
    .enumerate()
    .map(|(i, (n, m))| ((i, n), m))
    {
        let s = scr.scene_with(mesh.clone(), material);
        let r = diff(
            &mut case.gpu,
            &format!("fill_rule_{}", side.1),
            &s,
            w,
            h,
            Bounds::EXACT_IDS,
        );
        total_px[side.0] = r.got.covered_pixels();
        if side.0 != 0 {
            continue;
        }
        for (i, (name, _, expect)) in cells.iter().enumerate() {
            let Some((count, col, row)) = *expect else {
                continue;
            };
            let (ox, oy) = ((i as u32 % cols) * cell, (i as u32 / cols) * cell);
            let mut n = 0;
            let (mut minx, mut miny) = (u32::MAX, u32::MAX);
            for y in 0..h {
                for x in 0..w {
                    if ranges[i].contains(&r.got.triangle[(y * w + x) as usize]) {
                        n += 1;
                        minx = minx.min(x - ox);
                        miny = miny.min(y - oy);
                    }
                }
            }
            assert_eq!((n, minx, miny), (count, col, row), "cell {i} ({name})");
            checked += 1;
        }
    }
    case.say(format!(
        "{} cells / {} triangles at {w}x{h} (vertices on centres, axis edges, boxes +-1/256 \
         px): ids identical bit for bit, two-sided {} px, one-sided {} px; {checked} shapes \
         match the top-left rule's pixel counts",
        cells.len(),
        tris.len(),
        total_px[0],
        total_px[1]
    ));
}
