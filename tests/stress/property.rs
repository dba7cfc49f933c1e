//! Property tests: seeded random soups and shared-edge quads, GPU against CPU.

use crate::common::{lit, two_sided, Bounds, Screen};
use crate::{diff, flat_material, partition, TimedCase};
use fiatlux::scene::procedural::SplitMix64;
use fiatlux::scene::{Camera, Material, Mesh};
use glam::{Mat4, Vec3};
use std::f64::consts::TAU;

/// Seeded random soups: triangles of random size (some huge), some through the near plane or
/// behind the eye, random winding, one-sided and two-sided materials.
#[test]
fn property_random_soups() {
    let mut case = TimedCase::start("property random soups");
    let (w, h) = (160, 120);
    let (mut tris, mut drawn, mut px, mut ties, mut max_colour) = (0, 0, 0, 0, 0);
    let seeds = 30;
    for seed in 0..seeds {
        let mut rng = SplitMix64::new(seed);
        let mut s = lit(Camera::default());
        let one = s.add_material(Material::plastic(Vec3::new(0.8, 0.4, 0.2)));
        let two = s.add_material(two_sided(Material::metal(Vec3::new(0.3, 0.6, 0.9))));
        for material in [one, two] {
            let mut positions = Vec::new();
            let mut triangles = Vec::new();
            for i in 0..25u32 {
                let size = match rng.below(10) {
                    0 => rng.range(100.0, 1e5),
                    1 | 2 => rng.range(2.0, 20.0),
                    3 => rng.range(1e-3, 0.05),
                    _ => rng.range(0.1, 2.0),
                };
                // Centres around the view, some at or behind the eye (z = 5).
                let c = Vec3::new(
                    rng.range(-3.0, 3.0) as f32,
                    rng.range(-2.5, 2.5) as f32,
                    rng.range(-6.0, 6.0) as f32,
                );
                for _ in 0..3 {
                    let d = Vec3::new(
                        rng.range(-1.0, 1.0) as f32,
                        rng.range(-1.0, 1.0) as f32,
                        rng.range(-1.0, 1.0) as f32,
                    );
                    positions.push(c + d * size as f32);
                }
                triangles.push(if rng.chance(0.5) {
                    [3 * i, 3 * i + 1, 3 * i + 2]
                } else {
                    [3 * i, 3 * i + 2, 3 * i + 1]
                });
            }
            let mesh = Mesh::from_triangles(positions, triangles).unwrap();
            s.add_object(mesh, Mat4::IDENTITY, material);
        }
        let r = diff(
            &mut case.gpu,
            &format!("soup_{seed}"),
            &s,
            w,
            h,
            Bounds::USUAL,
        );
        tris += s.triangle_count();
        drawn += r.got.stats.triangles_drawn;
        px += r.got.covered_pixels();
        ties += r.agreement.tie_px;
        max_colour = max_colour.max(r.agreement.max_abs);
    }
    case.say(format!(
        "{seeds} seeds at {w}x{h}: {tris} triangles, {drawn} drawn after clipping, {px} px \
         covered, coverage identical, {ties} tie px, colour max {max_colour}/255"
    ));
}

/// Seeded random convex quads at random sub-pixel positions (a third of the vertices exactly
/// on pixel centres), split along a random diagonal: the two halves never overlap and leave
/// nothing out.
#[test]
fn property_random_shared_edges() {
    let mut case = TimedCase::start("property random shared edges");
    let (w, h) = (24, 24);
    let scr = Screen::new(w, h);
    let (mut pairs, mut px) = (0, 0);
    for seed in 0..30u64 {
        let mut rng = SplitMix64::new(1000 + seed);
        // A convex quad: four angles around a centre, sorted, at random radii.
        let (cx, cy) = (rng.range(8.0, 16.0), rng.range(8.0, 16.0));
        let mut angles: Vec<f64> = (0..4)
            .map(|k| k as f64 * TAU / 4.0 + rng.range(-0.5, 0.5))
            .collect();
        angles.sort_by(f64::total_cmp);
        let pts: Vec<(f64, f64)> = angles
            .iter()
            .map(|a| {
                let r = rng.range(4.0, 8.0);
                let p = (cx + r * a.cos(), cy + r * a.sin());
                if rng.chance(0.33) {
                    (p.0.floor() + 0.5, p.1.floor() + 0.5)
                } else {
                    p
                }
            })
            .collect();
        let convex = (0..4).all(|i| {
            let (a, b, c) = (pts[i], pts[(i + 1) % 4], pts[(i + 2) % 4]);
            (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0) > 0.5
        });
        if !convex {
            continue;
        }
        let d = rng.below(2) as u32;
        let tris = [[d, d + 1, (d + 2) % 4], [d, (d + 2) % 4, (d + 3) % 4]];
        let z = rng.range(-0.5, 0.3) as f32;
        let scene_of = |t: &[[u32; 3]]| scr.scene_with(scr.mesh(&pts, t, z), flat_material());
        let p = partition(
            &mut case.gpu,
            &format!("random_shared_edge_{seed}"),
            &scene_of,
            &[vec![tris[0]], vec![tris[1]]],
            w,
            h,
            Bounds::EXACT_IDS,
        );
        p.assert_tiles(format!("seed {seed}"));
        pairs += 1;
        px += p.covered;
    }
    case.say(format!(
        "{pairs} convex quads at {w}x{h}: {px} px, 0 overlap, 0 missing, ids identical"
    ));
    assert!(pairs >= 15);
}
