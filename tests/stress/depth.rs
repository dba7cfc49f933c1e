//! Depth: coplanar duplicates, an extreme near/far ratio and interpenetrating planes.

use crate::common::{lit, two_sided, Bounds, Screen};
use crate::{diff, flat_material, TimedCase};
use fiatlux::abi::NO_TRIANGLE;
use fiatlux::scene::{procedural, Camera, Light, Material, Mesh, Scene};
use glam::{Mat4, Vec3};

/// Coplanar duplicates: exactly equal depths go to the smaller id, on every run.
#[test]
fn depth_coplanar_duplicates() {
    let mut case = TimedCase::start("depth coplanar duplicates");
    let (w, h) = (320, 240);
    let scr = Screen::new(w, h);
    let tilted = [
        Vec3::new(-1.0, -0.8, -0.3),
        Vec3::new(1.1, -0.6, 0.2),
        Vec3::new(0.1, 0.9, -0.6),
    ];
    let mut out = Vec::new();
    // (1) The same triangle twice, three ways: shared indices, copied vertices, two objects.
    // (case, scene, which ids may win the contested pixels)
    type Case = (&'static str, Scene, Box<dyn Fn(u32) -> bool>);
    let mut scenes: Vec<Case> = Vec::new();
    let m = Mesh::from_triangles(tilted.to_vec(), vec![[0, 1, 2], [0, 1, 2]]).unwrap();
    scenes.push((
        "same indices twice",
        scr.scene_with(m, flat_material()),
        Box::new(|t| t == 0),
    ));
    let mut p = tilted.to_vec();
    p.extend(tilted);
    let m = Mesh::from_triangles(p, vec![[0, 1, 2], [3, 4, 5]]).unwrap();
    scenes.push((
        "copied vertices",
        scr.scene_with(m, flat_material()),
        Box::new(|t| t == 0),
    ));
    let mut s2 = scr.scene();
    let mat = s2.add_material(flat_material());
    let one = Mesh::from_triangles(tilted.to_vec(), vec![[0, 1, 2]]).unwrap();
    s2.add_object(one.clone(), Mat4::IDENTITY, mat);
    s2.add_object(one, Mat4::IDENTITY, mat);
    scenes.push(("two objects", s2, Box::new(|t| t == 0)));
    // (2) Two overlapping coplanar quads parallel to the screen: equal depths everywhere, so
    // the first quad (ids 0, 1) must win the whole overlap.
    let quad = |x0: f64, y0: f64, x1: f64, y1: f64| [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    let mut pts = quad(20.3, 20.7, 200.1, 150.6).to_vec();
    pts.extend(quad(100.4, 60.2, 300.9, 220.8));
    let tris = [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]];
    let m = scr.mesh(&pts, &tris, -0.3);
    // Where the first quad alone covers, its ids must win.
    let mut first_only = m.clone();
    first_only.triangles.truncate(2);
    let first_mask = fiatlux::reference::render(&scr.scene_with(first_only, flat_material()), w, h)
        .unwrap()
        .triangle;
    scenes.push((
        "screen-parallel quads",
        scr.scene_with(m, flat_material()),
        Box::new(|t| t <= 1),
    ));
    for (name, s, ok) in &scenes {
        let r = diff(
            &mut case.gpu,
            &format!("coplanar_{}", name.replace(' ', "_")),
            s,
            w,
            h,
            Bounds::EXACT_IDS,
        );
        let contested = |i: usize| *name != "screen-parallel quads" || first_mask[i] != NO_TRIANGLE;
        let losers = r
            .got
            .triangle
            .iter()
            .enumerate()
            .filter(|&(i, &t)| t != NO_TRIANGLE && contested(i) && !ok(t))
            .count();
        let mut same = 0;
        for _ in 0..10 {
            same += case.gpu.render(s, w, h).unwrap().identical(&r.got) as usize;
        }
        out.push(format!(
            "{name}: {} px, {losers} px won by the larger id, {same}/10 runs identical",
            r.got.covered_pixels()
        ));
        assert_eq!(losers, 0, "{name}");
        assert_eq!(same, 10, "{name}");
    }
    // (3) Overlapping coplanar quads on a tilted plane: their depths come from different
    // vertices, so they differ by rounding and the contract promises no winner; report the
    // share that the smaller id wins, require determinism and agreement up to ties.
    let plane = |x: f64, y: f64| (x * 0.5, y * 0.4, (-0.2 + 0.3 * x - 0.2 * y) as f32);
    let q = |x0: f64, y0: f64, x1: f64, y1: f64| {
        [(x0, y0), (x1, y0), (x1, y1), (x0, y1)].map(|(x, y)| {
            let (a, b, z) = plane(x, y);
            Vec3::new(a as f32, b as f32, z)
        })
    };
    let mut p = q(-1.5, -1.2, 0.6, 0.9).to_vec();
    p.extend(q(-0.7, -0.5, 1.6, 1.4));
    let m = Mesh::from_triangles(p, tris.to_vec()).unwrap();
    let s = scr.scene_with(m, flat_material());
    let r = diff(
        &mut case.gpu,
        "coplanar_tilted_quads",
        &s,
        w,
        h,
        Bounds::USUAL,
    );
    let mut same = 0;
    for _ in 0..10 {
        same += case.gpu.render(&s, w, h).unwrap().identical(&r.got) as usize;
    }
    let in_first: usize = r.got.triangle.iter().filter(|&&t| t <= 1).count();
    out.push(format!(
        "tilted quads: {} px, first quad {in_first} px, {} tie px, {same}/10 runs identical",
        r.got.covered_pixels(),
        r.agreement.tie_px
    ));
    assert_eq!(same, 10);
    case.say(format!("{w}x{h}: {}", out.join("; ")));
}

/// near = 1e-3, far = 1e5: interpenetrating spheres from 1e-2 to 1e4 units away.
#[test]
fn depth_near_1e_3_far_1e5() {
    let mut case = TimedCase::start("depth near 1e-3 far 1e5");
    let (w, h) = (320, 240);
    let camera = Camera {
        eye: Vec3::ZERO,
        target: Vec3::new(0.0, 0.0, -1.0),
        up: Vec3::Y,
        fov_y: 60f32.to_radians(),
        near: 1e-3,
        far: 1e5,
        ortho_half_height: None,
    };
    let mut s = lit(camera);
    s.lights[0] = Light::point(
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::ONE,
        Vec3::new(1.0, 0.0, 0.0),
    );
    let a = s.add_material(Material::plastic(Vec3::new(0.9, 0.3, 0.2)));
    let b = s.add_material(Material::plastic(Vec3::new(0.2, 0.5, 0.9)));
    let sphere = procedural::icosphere(1.0, 3);
    for (i, d) in [0.01f32, 1.0, 100.0, 1e4].iter().enumerate() {
        let x = (i as f32 - 1.5) * 0.5 * d;
        let at = |dx: f32, r: f32| {
            Mat4::from_translation(Vec3::new(x + dx * d, 0.0, -d))
                * Mat4::from_scale(Vec3::splat(r * d))
        };
        s.add_object(sphere.clone(), at(-0.06, 0.15), a);
        s.add_object(sphere.clone(), at(0.06, 0.13), b);
    }
    // A wall just before the far plane.
    s.add_object(
        procedural::plane(2e5, 2e5, 1),
        Mat4::from_translation(Vec3::new(0.0, 0.0, -9e4))
            * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
        b,
    );
    let r = diff(&mut case.gpu, "near_1e-3_far_1e5", &s, w, h, Bounds::USUAL);
    case.say(format!(
        "{w}x{h}, sphere pairs at 0.01, 1, 100, 1e4: {} px covered, {}",
        r.got.covered_pixels(),
        r.agreement
    ));
}

/// Planes crossing at 30, 1 and 0.01 degrees: the intersection lines are depth ties.
#[test]
fn depth_interpenetrating_planes() {
    let mut case = TimedCase::start("depth interpenetrating planes");
    let (w, h) = (320, 240);
    let mut out = Vec::new();
    for (i, deg) in [30f32, 1.0, 0.01].iter().enumerate() {
        let mut s = lit(Camera::default());
        let a = s.add_material(two_sided(Material::plastic(Vec3::new(0.2, 0.8, 0.3))));
        let b = s.add_material(two_sided(Material::metal(Vec3::new(0.9, 0.7, 0.3))));
        let facing = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
        let half = deg.to_radians() * 0.5;
        s.add_object(
            procedural::plane(3.0, 3.0, 4),
            Mat4::from_rotation_y(half) * facing,
            a,
        );
        s.add_object(
            procedural::plane(3.0, 3.0, 5),
            Mat4::from_rotation_y(-half) * facing,
            b,
        );
        let r = diff(
            &mut case.gpu,
            &format!("interpenetrating_{i}"),
            &s,
            w,
            h,
            Bounds::USUAL,
        );
        out.push(format!(
            "{deg} deg: {} px, {} tie px, visibility {} px",
            r.got.covered_pixels(),
            r.agreement.tie_px,
            r.agreement.visibility_px
        ));
    }
    case.say(format!("{w}x{h}: {}", out.join(", ")));
}
