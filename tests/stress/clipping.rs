//! Range, far and near: vertices 1e5 px outside the screen (beyond the guard band), at and
//! behind the eye (clip w = 0 and w < 0), and triangles through the near plane are clipped,
//! never divided by zero or dropped.

use crate::common::{self, Both, Bounds, Screen};
use crate::{diff, flat_material, partition, TimedCase};
use fiatlux::compare;
use fiatlux::scene::procedural::SplitMix64;
use fiatlux::scene::Mesh;
use glam::Vec3;
use std::f64::consts::TAU;

/// Forty triangles with one or two vertices 1e5 px out (beyond the 32768 px guard band) and
/// the rest on screen, at distinct depths so that no depth tie can occur.
fn reaching_1e5(scr: &Screen) -> Mesh {
    let far = 1e5;
    let mut rng = SplitMix64::new(7);
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for i in 0..40u32 {
        let z = -0.5 + 0.02 * i as f32;
        for k in 0..3 {
            let p = if k == 0 || (k == 1 && rng.chance(0.5)) {
                let a = rng.range(0.0, TAU);
                (160.0 + far * a.cos(), 120.0 + far * a.sin())
            } else {
                (rng.range(0.0, 320.0), rng.range(0.0, 240.0))
            };
            positions.push(scr.approx(p.0, p.1, z));
        }
        triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    Screen::facing(positions, triangles)
}

/// Four quads (as positions; triangles [0, 1, 2] and [1, 0, 3]) whose diagonal 0-1 runs from
/// the screen to 1e5 px out, so both halves are clipped along the shared edge.
fn shared_1e5_pairs(scr: &Screen) -> Vec<Vec<Vec3>> {
    let far = 1e5;
    [(far, 3e4), (-7e4, far), (2e4, -far), (-far, -far)]
        .iter()
        .map(|&(fx, fy)| {
            let pts = [(150.3, 110.7), (fx, fy), (40.2, 30.9), (290.6, 200.1)];
            // Vertices 2 and 3 on opposite sides of the shared edge.
            let side = |p: (f64, f64)| {
                (fx - pts[0].0) * (p.1 - pts[0].1) - (fy - pts[0].1) * (p.0 - pts[0].0)
            };
            assert!(side(pts[2]) * side(pts[3]) < 0.0);
            pts.iter().map(|&(x, y)| scr.approx(x, y, 0.0)).collect()
        })
        .collect()
}

/// Vertices 1e5 pixels away (far outside the 32768 px guard band): a full-screen triangle,
/// triangles reaching out of the screen (coverage and ids; their colour is the next test), and
/// pairs sharing a long edge that is clipped, which must stay watertight.
#[test]
fn range_vertices_at_1e5_pixels() {
    let mut case = TimedCase::start("range vertices at 1e5 px");
    let (w, h) = (320, 240);
    let scr = Screen::new(w, h);
    let far = 1e5;
    let mk = |pts: &[(f64, f64)], z: f32| -> Vec<Vec3> {
        pts.iter().map(|&(x, y)| scr.approx(x, y, z)).collect()
    };
    // (a) A triangle containing the screen.
    let full = Screen::facing(
        mk(&[(-far, -far), (far, 0.0), (0.0, far)], 0.0),
        vec![[0, 1, 2]],
    );
    let r = diff(
        &mut case.gpu,
        "range_1e5_full",
        &scr.scene_with(full, flat_material()),
        w,
        h,
        Bounds::EXACT_IDS,
    );
    assert!(
        r.got.triangle.iter().all(|&t| t == 0),
        "every pixel is triangle 0"
    );
    // (b) Triangles reaching 1e5 px out: coverage and ids exact, colour in the next test.
    let rb = diff(
        &mut case.gpu,
        "range_1e5_reaching_ids",
        &scr.scene_with(reaching_1e5(&scr), flat_material()),
        w,
        h,
        Bounds::IDS_ONLY,
    );
    // (c) Pairs sharing an edge from inside the screen to 1e5 px out (colour: next test).
    let mut pair_px = Vec::new();
    for (i, positions) in shared_1e5_pairs(&scr).into_iter().enumerate() {
        let scene_of = |tris: &[[u32; 3]]| {
            let m = Screen::facing(positions.clone(), tris.to_vec());
            scr.scene_with(m, flat_material())
        };
        let p = partition(
            &mut case.gpu,
            &format!("range_1e5_shared_{i}"),
            &scene_of,
            &[vec![[0, 1, 2]], vec![[1, 0, 3]]],
            w,
            h,
            Bounds::IDS_ONLY,
        );
        p.assert_tiles(format!("shared edge {i}"));
        pair_px.push(p.covered);
    }
    case.say(format!(
        "{w}x{h}: full-screen triangle all {} px id 0; 40 triangles reaching 1e5 px out at \
         distinct depths: {} drawn, {} px, ids identical; 4 clipped shared-edge pairs \
         (px {pair_px:?}): 0 overlap, 0 missing",
        w * h,
        rb.got.stats.triangles_drawn,
        rb.got.covered_pixels()
    ));
}

/// The shading of the triangles reaching 1e5 px out, and of the clipped shared-edge pairs,
/// must stay within 1/255 of the reference like any other.
#[test]
fn range_shading_of_triangles_reaching_1e5_pixels() {
    let mut case = TimedCase::start("range shading 1e5 px out");
    let (w, h) = (320, 240);
    let scr = Screen::new(w, h);
    let mut scenes = vec![(
        "40 triangles".to_string(),
        scr.scene_with(reaching_1e5(&scr), flat_material()),
    )];
    for (i, positions) in shared_1e5_pairs(&scr).into_iter().enumerate() {
        let m = Screen::facing(positions, vec![[0, 1, 2], [1, 0, 3]]);
        scenes.push((format!("pair {i}"), scr.scene_with(m, flat_material())));
    }
    let mut out = Vec::new();
    let mut failing = Vec::new();
    for (i, (name, s)) in scenes.iter().enumerate() {
        let r = diff(
            &mut case.gpu,
            &format!("range_1e5_colour_{i}"),
            s,
            w,
            h,
            Bounds::IDS_ONLY,
        );
        let over = r.want.colour_differences(&r.got, 1);
        out.push(format!(
            "{name}: max {}/255, {over} px beyond 1/255",
            r.agreement.max_abs
        ));
        if over > 0 {
            // Images of every scene beyond the bound, not only the first.
            let dir = common::output_dir(&format!("stress_range_1e5_colour_{i}"));
            compare::write_images(&dir, &r.reference, &r.want, &r.got).unwrap();
            failing.push(format!("{name} ({over} px, images in {})", dir.display()));
        }
    }
    case.say(format!("{w}x{h}: {}", out.join(", ")));
    assert!(
        failing.is_empty(),
        "colour beyond 1/255 of the reference: {}",
        failing.join("; ")
    );
}

/// Vertices at and behind the eye (clip w = 0 and w < 0) and w a hair above 0: they must be
/// clipped by the near plane, never divided by.
#[test]
fn range_w_zero_and_negative() {
    let case = TimedCase::start("range w = 0 and w < 0");
    let scr = Screen::new(160, 120);
    // An edge in front of the eye, for the cases that move only the third vertex.
    let (a, b) = (Vec3::new(-0.8, -0.6, 0.0), Vec3::new(0.7, -0.5, 0.0));
    let tiny = 1.0 - f32::EPSILON / 2.0; // clip w = 1 - z = 2^-24
    let cases: [(&str, [Vec3; 3]); 8] = [
        (
            "vertex at the eye",
            [a, Vec3::new(0.7, -0.5, -0.2), Vec3::new(0.0, 0.0, 1.0)],
        ),
        (
            "vertex on the eye plane (w = 0)",
            [a, b, Vec3::new(0.4, 0.5, 1.0)],
        ),
        ("vertex at w = 2^-24", [a, b, Vec3::new(1e-3, 2e-3, tiny)]),
        (
            "two vertices behind",
            [a, Vec3::new(0.5, 0.4, 3.0), Vec3::new(-0.3, 0.8, 2.0)],
        ),
        (
            "vertex far behind (w = -1e6)",
            [a, b, Vec3::new(0.1, 0.1, 1e6)],
        ),
        (
            "spanning behind, wide",
            [
                Vec3::new(-5.0, 0.0, 3.0),
                Vec3::new(5.0, 0.1, 3.0),
                Vec3::new(0.0, -0.2, -0.5),
            ],
        ),
        (
            "all behind",
            [
                Vec3::new(-0.8, -0.6, 2.0),
                Vec3::new(0.7, -0.5, 3.0),
                Vec3::new(0.1, 0.9, 4.0),
            ],
        ),
        (
            "all at w = 0",
            [
                Vec3::new(-0.8, -0.6, 1.0),
                Vec3::new(0.7, -0.5, 1.0),
                Vec3::new(0.1, 0.9, 1.0),
            ],
        ),
    ];
    single_triangles(case, &scr, "range_w", &cases, |name, r| {
        if name.starts_with("all") {
            let n = r.got.covered_pixels();
            assert_eq!(n, 0, "{name}: nothing in front of the eye, nothing drawn");
        }
    });
}

/// Renders each of the named `triangles` alone on both backends with identical ids (failure
/// images as `<prefix>_<i>`), hands each one's frames to `check`, then says how many pixels
/// each covered.
fn single_triangles(
    mut case: TimedCase,
    scr: &Screen,
    prefix: &str,
    triangles: &[(&str, [Vec3; 3])],
    mut check: impl FnMut(&str, &Both),
) {
    let mut out = Vec::new();
    for (i, (name, p)) in triangles.iter().enumerate() {
        let mesh = Mesh::from_triangles(p.to_vec(), vec![[0, 1, 2]]).unwrap();
        let r = diff(
            &mut case.gpu,
            &format!("{prefix}_{i}"),
            &scr.scene_with(mesh, flat_material()),
            scr.w,
            scr.h,
            Bounds::EXACT_IDS,
        );
        check(name, &r);
        out.push(format!("{name} {} px", r.got.covered_pixels()));
    }
    let (w, h) = (scr.w, scr.h);
    case.say(format!("{w}x{h}, ids identical: {}", out.join(", ")));
}

/// Triangles crossing the near plane, lying exactly on it, and a floor running under the eye.
#[test]
fn range_near_plane_crossing() {
    let case = TimedCase::start("range near plane");
    let scr = Screen::new(160, 120);
    let zn = 1.0 - Screen::NEAR; // the near plane's z
    let zf = 1.0 - Screen::FAR;
    let cases: [(&str, [Vec3; 3]); 6] = [
        (
            "floor under the eye",
            [
                Vec3::new(-3.0, -0.5, -2.0),
                Vec3::new(3.0, -0.5, -2.0),
                Vec3::new(0.0, -0.5, 6.0),
            ],
        ),
        (
            "wall through the near plane",
            [
                Vec3::new(-0.6, -0.6, -1.0),
                Vec3::new(0.6, -0.4, 0.9),
                Vec3::new(0.2, 0.7, 0.9),
            ],
        ),
        (
            "on the near plane",
            [
                Vec3::new(-0.1, -0.1, zn),
                Vec3::new(0.1, -0.1, zn),
                Vec3::new(0.0, 0.1, zn),
            ],
        ),
        (
            "on the far plane",
            [
                Vec3::new(-3.0, -3.0, zf),
                Vec3::new(3.0, -3.0, zf),
                Vec3::new(0.0, 3.0, zf),
            ],
        ),
        (
            "through near and far",
            [
                Vec3::new(-0.4, -0.3, 0.95),
                Vec3::new(9.0, -0.3, -9.0),
                Vec3::new(-0.4, 5.0, -9.0),
            ],
        ),
        (
            "grazing the eye",
            [
                Vec3::new(-0.01, -0.3, 0.99),
                Vec3::new(0.01, -0.3, 0.99),
                Vec3::new(0.0, -0.3, -3.0),
            ],
        ),
    ];
    let mut ties = 0;
    single_triangles(case, &scr, "range_near", &cases, |_, r| {
        ties += r.agreement.tie_px;
    });
    assert_eq!(ties, 0);
}
