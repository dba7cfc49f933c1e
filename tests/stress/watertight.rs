//! Watertightness: closed meshes leave no hole inside their silhouette, and triangles that
//! share an edge cover every pixel along it exactly once, whatever the vertex order.

use crate::common::{lit, Bounds, Screen};
use crate::{diff, flat_material, partition, TimedCase};
use fiatlux::abi::NO_TRIANGLE;
use fiatlux::scene::{procedural, Camera, Material};
use glam::{Mat4, Vec3};
use std::f64::consts::TAU;

/// Closed meshes with a one-sided material: every pixel inside the silhouette is covered by
/// exactly the front layer, so an uncovered pixel enclosed by covered ones is a crack.
#[test]
fn watertight_closed_meshes() {
    let mut case = TimedCase::start("watertight closed meshes");
    let meshes = [
        ("icosphere", procedural::icosphere(1.5, 4)),
        ("torus", procedural::torus(1.3, 0.5, 96, 48)),
        ("uv_sphere", procedural::uv_sphere(1.5, 96, 48)),
    ];
    let axis = Vec3::new(1.0, 0.6, 0.2).normalize();
    let (mut renders, mut holes, mut regions, mut px) = (0, 0, 0, 0);
    let mut per_mesh = Vec::new();
    for (name, mesh) in &meshes {
        let mut mesh_holes = 0;
        // An odd size too, so that pixel centres fall differently on the (symmetric) meshes.
        let views = [0.3f32, 1.1, 2.4, 4.0].map(|a| (a, 320, 240));
        let views = views.iter().chain(&[(0.7f32, 643, 479), (5.1, 643, 479)]);
        for (k, &(angle, w, h)) in views.enumerate() {
            let mut s = lit(Camera::default());
            let m = s.add_material(Material::plastic(Vec3::new(0.8, 0.3, 0.2)));
            s.add_object(mesh.clone(), Mat4::from_axis_angle(axis, angle), m);
            let r = diff(
                &mut case.gpu,
                &format!("watertight_{name}_{k}"),
                &s,
                w,
                h,
                Bounds::USUAL,
            );
            let (hp, reg) = enclosed_gaps(&r.got.triangle, w, h, 16);
            let (hp_cpu, _) = enclosed_gaps(&r.want.triangle, w, h, 16);
            assert_eq!(hp, hp_cpu);
            mesh_holes += hp;
            holes += hp;
            regions += reg;
            px += r.got.covered_pixels();
            renders += 1;
        }
        per_mesh.push(format!(
            "{name} {} tris {mesh_holes} holes",
            mesh.triangles.len()
        ));
    }
    case.say(format!(
        "{renders} views at 320x240 and 643x479 ({}), {px} px covered, {holes} hole px, \
         {regions} large enclosed gaps (torus hole), GPU == CPU",
        per_mesh.join(", ")
    ));
    assert_eq!(
        holes, 0,
        "pixels inside a closed mesh's silhouette were left uncovered"
    );
}

/// Two triangles sharing an edge whose ends sit a hair (2^-14 px) beside pixel centres: every
/// pixel of the pair is covered by exactly one of them, whatever the vertex order.
#[test]
fn watertight_shared_edge_pairs() {
    let mut case = TimedCase::start("watertight shared edge");
    let (w, h) = (8, 8);
    let scr = Screen::new(w, h);
    let (a, b) = (0.49993896484375, 6.50006103515625);
    // The values ask for positions 2^-14 px off pixel centres; snapping to 1/256 px puts them
    // exactly on the centres, so the shared edges and the outline run through pixel centres
    // and the top-left rule decides them.  Report the nearest achievable unrounded value.
    let square = [(a, a), (b, a), (b, b), (a, b)];
    let skewed = [
        (a, 1.50006103515625),
        (b, a),
        (5.49993896484375, b),
        (1.50006103515625, 5.49993896484375),
    ];
    let achieved = scr.pixel_of(scr.at(a, a, 0.0));
    let achieved_b = scr.pixel_of(scr.at(b, b, 0.0));
    assert_eq!(scr.snapped(scr.at(a, a, 0.0)), (128, 128));
    assert_eq!(
        scr.snapped(scr.at(b, b, 0.0)),
        (6 * 256 + 128, 6 * 256 + 128)
    );
    let mut configs = 0;
    let mut unions = Vec::new();
    for (qname, quad) in [("square", square), ("skewed", skewed)] {
        for diagonal in 0..2u32 {
            for reversed in [false, true] {
                for rotation in 0..3 {
                    let d = diagonal;
                    let mut tris = vec![[d, d + 1, (d + 2) % 4], [d, (d + 2) % 4, (d + 3) % 4]];
                    for t in &mut tris {
                        if reversed {
                            t.swap(1, 2);
                        }
                        t.rotate_left(rotation);
                    }
                    let scene_of = |tris: &[[u32; 3]]| {
                        scr.scene_with(scr.mesh(&quad, tris, 0.0), flat_material())
                    };
                    let name = format!("shared_edge_{qname}_{diagonal}_{reversed}_{rotation}");
                    let p = partition(
                        &mut case.gpu,
                        &name,
                        &scene_of,
                        &[vec![tris[0]], vec![tris[1]]],
                        w,
                        h,
                        Bounds::EXACT_IDS,
                    );
                    p.assert_tiles(&name);
                    if qname == "square" {
                        // Centres 0.5 ..= 5.5 on both axes: the top and left edges are in, the
                        // bottom and right ones (through the centres at 6.5) are out.
                        assert_eq!(p.covered, 36, "{name}");
                    }
                    unions.push(p.covered);
                    configs += 1;
                }
            }
        }
    }
    unions.sort();
    unions.dedup();
    case.say(format!(
        "{configs} pairs (2 quads x 2 diagonals x 2 windings x 3 rotations) at {w}x{h}, \
         vertices asked at 0.49993896484375 / 6.50006103515625 px, unrounded {:.9} / {:.9} \
         px, snapped to 0.5 / 6.5: 0 px overlap, 0 px missing, union sizes {unions:?} \
         (square 36 = 6x6 as the top-left rule says)",
        achieved.0, achieved_b.0
    ));
}

/// A fan of 1000 slivers around a pixel centre: every pixel covered exactly once.  Adjacent
/// triangles go to different parts (even / odd), so only the shared centre vertex can be
/// claimed twice within a part; that pixel is checked by removing its owner.
#[test]
fn watertight_fan_of_1000_triangles() {
    let mut case = TimedCase::start("watertight fan 1000");
    let (w, h) = (64, 64);
    let scr = Screen::new(w, h);
    let n = 1000u32;
    let (cx, cy, radius) = (32.5, 32.5, 30.0);
    let mut pts = vec![(cx, cy)];
    for k in 0..n {
        let a = TAU * k as f64 / n as f64;
        pts.push((cx + radius * a.cos(), cy + radius * a.sin()));
    }
    let mesh = scr.mesh(&pts, &[], 0.0);
    assert_eq!(
        scr.snapped(mesh.positions[0]),
        (32 * 256 + 128, 32 * 256 + 128)
    );
    let centre_px = (32 * w + 32) as usize;
    let mut figures = Vec::new();
    for reversed in [false, true] {
        let tris: Vec<[u32; 3]> = (0..n)
            .map(|k| {
                let t = [0, 1 + k, 1 + (k + 1) % n];
                if reversed {
                    [t[0], t[2], t[1]]
                } else {
                    t
                }
            })
            .collect();
        let scene_of = |tris: &[[u32; 3]]| {
            let mut m = mesh.clone();
            m.triangles = tris.to_vec();
            scr.scene_with(m, flat_material())
        };
        let even: Vec<_> = tris.iter().copied().step_by(2).collect();
        let odd: Vec<_> = tris.iter().copied().skip(1).step_by(2).collect();
        let name = format!("fan_{}", if reversed { "cw" } else { "ccw" });
        let p = partition(
            &mut case.gpu,
            &name,
            &scene_of,
            &[even, odd],
            w,
            h,
            Bounds::EXACT_IDS,
        );
        // No holes: every pixel centre well inside the rim polygon is covered.
        let mut inside = 0;
        let mut holes = 0;
        for y in 0..h {
            for x in 0..w {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                if (dx * dx + dy * dy).sqrt() < radius - 0.1 {
                    inside += 1;
                    holes += (p.whole.triangle[(y * w + x) as usize] == NO_TRIANGLE) as usize;
                }
            }
        }
        // The centre pixel: exactly one owner.
        let owner = p.whole.triangle[centre_px];
        assert_ne!(
            owner, NO_TRIANGLE,
            "{name}: the fan's centre pixel is not covered"
        );
        let rest: Vec<_> = tris
            .iter()
            .enumerate()
            .filter(|&(i, _)| i as u32 != owner)
            .map(|(_, t)| *t)
            .collect();
        let without = diff(
            &mut case.gpu,
            &format!("{name}_without_owner"),
            &scene_of(&rest),
            w,
            h,
            Bounds::EXACT_IDS,
        );
        let again = without.got.triangle[centre_px];
        let distinct = {
            let mut ids: Vec<u32> = p
                .whole
                .triangle
                .iter()
                .copied()
                .filter(|&t| t != NO_TRIANGLE)
                .collect();
            ids.sort();
            ids.dedup();
            ids.len()
        };
        assert_eq!(
            (p.overlap, p.missing, p.extra, holes),
            (0, 0, 0, 0),
            "{name}: parts {:?}, whole {}",
            p.part_px,
            p.covered
        );
        assert_eq!(
            again, NO_TRIANGLE,
            "{name}: the centre pixel is also claimed by triangle {again} besides {owner}"
        );
        figures.push(format!(
            "{name}: {} px = {} even + {} odd, 0 overlap, 0 holes in {inside} px inside, centre \
             owned by triangle {owner} only, {distinct} triangles own pixels",
            p.covered, p.part_px[0], p.part_px[1]
        ));
    }
    case.say(format!("{} at {w}x{h}", figures.join("; ")));
}

/// Uncovered pixels that the background cannot reach from the image border (4-connected):
/// returns (pixels in enclosed regions of at most `small` pixels, i.e. holes, and the number of
/// larger enclosed regions, which are real gaps in the shape such as a torus's hole).
fn enclosed_gaps(ids: &[u32], w: u32, h: u32, small: usize) -> (usize, usize) {
    let (w, h) = (w as usize, h as usize);
    let mut seen = vec![false; w * h];
    let (mut hole_px, mut regions) = (0, 0);
    for start in 0..w * h {
        if seen[start] || ids[start] != NO_TRIANGLE {
            continue;
        }
        let mut stack = vec![start];
        seen[start] = true;
        let (mut size, mut border) = (0, false);
        while let Some(i) = stack.pop() {
            size += 1;
            let (x, y) = (i % w, i / w);
            border |= x == 0 || y == 0 || x == w - 1 || y == h - 1;
            let mut push = |j: usize| {
                if !seen[j] && ids[j] == NO_TRIANGLE {
                    seen[j] = true;
                    stack.push(j);
                }
            };
            if x > 0 {
                push(i - 1);
            }
            if x + 1 < w {
                push(i + 1);
            }
            if y > 0 {
                push(i - w);
            }
            if y + 1 < h {
                push(i + w);
            }
        }
        if !border {
            if size <= small {
                hole_px += size;
            } else {
                regions += 1;
            }
        }
    }
    (hole_px, regions)
}

/// The fan of 1000 slivers and a skewed quad's two halves at 4 and 16 samples per pixel:
/// every sample covered by exactly one part, none missing, none extra.
#[test]
fn watertight_per_sample() {
    let mut case = TimedCase::start("watertight per sample");
    let (w, h) = (48, 48);
    let scr = Screen::new(w, h);
    let n = 1000u32;
    let (cx, cy, radius) = (24.5, 24.5, 22.0);
    let mut pts = vec![(cx, cy)];
    for k in 0..n {
        let a = TAU * k as f64 / n as f64;
        pts.push((cx + radius * a.cos(), cy + radius * a.sin()));
    }
    let fan = scr.mesh(&pts, &[], 0.0);
    let tris: Vec<[u32; 3]> = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
    let even: Vec<_> = tris.iter().copied().step_by(2).collect();
    let odd: Vec<_> = tris.iter().copied().skip(1).step_by(2).collect();
    let quad = scr.mesh(
        &[(3.3, 2.7), (40.1, 5.5), (44.9, 41.2), (6.6, 37.75)],
        &[],
        0.0,
    );
    let halves = [vec![[0, 1, 2]], vec![[0, 2, 3]]];
    let mut figures = Vec::new();
    for samples in [4, 16] {
        for (name, mesh, parts) in [
            ("fan", &fan, vec![even.clone(), odd.clone()]),
            ("quad", &quad, halves.to_vec()),
        ] {
            let scene_of = |tris: &[[u32; 3]]| {
                let mut m = mesh.clone();
                m.triangles = tris.to_vec();
                let mut s = scr.scene_with(m, flat_material());
                s.antialias.samples = samples;
                s
            };
            let case_name = format!("watertight_{name}_{samples}");
            let p = partition(
                &mut case.gpu,
                &case_name,
                &scene_of,
                &parts,
                w,
                h,
                Bounds::EXACT_IDS,
            );
            p.assert_tiles(&case_name);
            figures.push(format!(
                "{name} at {samples}: {} samples covered",
                p.covered
            ));
        }
    }
    case.say(format!(
        "{}; 0 overlapping, 0 missing, 0 extra, GPU == CPU",
        figures.join(", ")
    ));
}
