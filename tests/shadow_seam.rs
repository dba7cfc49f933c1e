//! A point light's shadow is continuous across its cube faces, on both backends.
//!
//! A small square just below a point light casts a large square shadow on the floor, whose
//! interior the light's cube faces divide: the floor right under the light is seen through the
//! -y face, the rest of the shadow through the four side faces.  Every floor pixel whose ray to
//! the light passes well inside the square (the filter's footprint and the bias far smaller
//! than the margin) must come out exactly as dark as with no light at all, and every pixel
//! whose ray passes well outside it exactly as bright as with shadows off.  A lookup that
//! counts filter taps beyond its face's edge as lit (how the default render got a light line
//! across the sphere's shadow) brightens a line of pixels along each face boundary.

mod common;

use fiatlux::scene::shadow::cube_face;
use fiatlux::scene::{procedural, Camera, Light, Material, Scene};
use fiatlux::Frame;
use glam::{Mat4, Vec3, Vec4};

const W: u32 = 200;
const H: u32 = 150;

/// The light, a little off the square's centre so that no face boundary meets a texel or
/// pixel boundary exactly.
const LIGHT: Vec3 = Vec3::new(0.13, 2.0, -0.21);
/// Height and half side of the square below the light: 0.3 below it and 0.45 across, so that
/// it spans five faces itself and its shadow on the floor is about 3 across each way, where
/// the face boundaries lie 2 from the light's foot.
const SQUARE_Y: f32 = 1.7;
const HALF: f32 = 0.45;
/// How far inside or outside the square (world units, at its height) a pixel's ray to the
/// light must pass to be judged: 40 times a texel of the 128-texel maps there (the filter
/// reaches 1.5 texels, the bias a few more).
const MARGIN: f32 = 0.04;

/// The floor (8 across, 16 triangles, the first object), the square above it, the light.
fn scene(pcf: u32) -> Scene {
    let mut s = Scene::new(Camera {
        eye: Vec3::new(0.0, 6.0, 6.5),
        target: Vec3::new(0.0, 0.0, 0.4),
        up: Vec3::Y,
        fov_y: 55f32.to_radians(),
        near: 0.1,
        far: 50.0,
        ortho_half_height: None,
    });
    s.ambient = Vec3::splat(0.3);
    let floor = s.add_material(Material::matte(Vec3::new(0.7, 0.7, 0.65)));
    let card = s.add_material(Material::matte(Vec3::new(0.8, 0.3, 0.1)));
    s.add_object(procedural::plane(8.0, 8.0, 2), Mat4::IDENTITY, floor);
    s.add_object(
        procedural::plane(2.0 * HALF, 2.0 * HALF, 1),
        Mat4::from_translation(Vec3::new(LIGHT.x, SQUARE_Y, LIGHT.z)),
        card,
    );
    s.lights = vec![Light::point(
        LIGHT,
        Vec3::splat(1.5),
        Vec3::new(1.0, 0.0, 0.0),
    )];
    s.shadows.set_all(1, true);
    // Coarse maps: each texel is many pixels wide on the floor, so a brightened band along a
    // face boundary covers every pixel it crosses.
    s.shadows.map_size = 128;
    s.shadows.pcf = pcf;
    s
}

/// What the light should do at a floor pixel.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Expect {
    Shadowed,
    Lit,
    /// Near the shadow's edge, or not the floor: not judged.
    Either,
}

/// Per pixel, whether its floor point's ray to the light passes well inside the square, well
/// outside it, or neither; and the light's cube face the floor point lies in.
fn expectations(s: &Scene, frame: &Frame) -> Vec<(Expect, usize)> {
    let floor_triangles = 2 * 2 * 2;
    let inverse = (s.camera.projection(W as f32 / H as f32) * s.camera.view()).inverse();
    (0..W * H)
        .map(|i| {
            let t = frame.triangle[i as usize];
            let depth = frame.depth[i as usize];
            if t >= floor_triangles || !depth.is_finite() {
                return (Expect::Either, 0);
            }
            let (x, y) = (i % W, i / W);
            let ndc = Vec4::new(
                (x as f32 + 0.5) / W as f32 * 2.0 - 1.0,
                (y as f32 + 0.5) / H as f32 * 2.0 - 1.0,
                depth,
                1.0,
            );
            let p = inverse * ndc;
            let floor = p.truncate() / p.w;
            // Where the ray from the floor point to the light crosses the square's plane.
            let k = (SQUARE_Y - floor.y) / (LIGHT.y - floor.y);
            let at = floor + (LIGHT - floor) * k - LIGHT;
            let d = at.x.abs().max(at.z.abs());
            let face = cube_face((floor - LIGHT).as_dvec3().to_array());
            let e = if d < HALF - MARGIN {
                Expect::Shadowed
            } else if d > HALF + MARGIN {
                Expect::Lit
            } else {
                Expect::Either
            };
            (e, face)
        })
        .collect()
}

/// Checks `with` (shadows on) against `dark` (no light) and `bright` (shadows off) where the
/// geometry decides; panics naming the pixels that differ.
fn check(name: &str, s: &Scene, with: &Frame, dark: &Frame, bright: &Frame) {
    let expect = expectations(s, with);
    // The judged pixels must cover the face boundaries: shadowed pixels in the -y face and in
    // side faces, lit ones in side faces.
    let count = |e: Expect, down: bool| {
        expect
            .iter()
            .filter(|&&(x, f)| x == e && (f == 3) == down)
            .count()
    };
    let (under, beside) = (
        count(Expect::Shadowed, true),
        count(Expect::Shadowed, false),
    );
    assert!(
        under > 1000 && beside > 1000 && count(Expect::Lit, false) > 1000,
        "{name}: the shadow should span the -y face and its neighbours: {under} shadowed px \
         under the light, {beside} beside it"
    );
    let mut wrong = Vec::new();
    for (i, &(e, face)) in expect.iter().enumerate() {
        let (x, y) = (i as u32 % W, i as u32 / W);
        let want = match e {
            Expect::Shadowed => dark.color.get_pixel(x, y),
            Expect::Lit => bright.color.get_pixel(x, y),
            Expect::Either => continue,
        };
        let got = with.color.get_pixel(x, y);
        if (0..3).any(|c| got[c].abs_diff(want[c]) > 1) {
            wrong.push(format!(
                "({x}, {y}) {e:?} face {face}: {got:?} not {want:?}"
            ));
        }
    }
    assert!(
        wrong.is_empty(),
        "{name}: {} of {} judged px wrong, first: {:?}",
        wrong.len(),
        expect.iter().filter(|e| e.0 != Expect::Either).count(),
        &wrong[..wrong.len().min(8)]
    );
}

/// The scene with shadows on, with no light, and with shadows off.
fn variants(pcf: u32) -> [Scene; 3] {
    let with = scene(pcf);
    let mut dark = with.clone();
    dark.lights.clear();
    let mut bright = with.clone();
    bright.shadows.set_all(1, false);
    [with, dark, bright]
}

#[test]
fn point_light_shadow_has_no_seam_between_cube_faces_on_the_gpu() {
    let mut gpu = common::gpu();
    for pcf in [3, 5] {
        let [f0, f1, f2] = variants(pcf).map(|s| gpu.render(&s, W, H).expect("GPU render"));
        check(&format!("gpu pcf {pcf}"), &scene(pcf), &f0, &f1, &f2);
    }
}

#[test]
fn point_light_shadow_has_no_seam_between_cube_faces_in_the_reference() {
    for pcf in [3, 5] {
        let [f0, f1, f2] =
            variants(pcf).map(|s| fiatlux::reference::render(&s, W, H).expect("reference"));
        check(&format!("reference pcf {pcf}"), &scene(pcf), &f0, &f1, &f2);
    }
}

#[test]
fn point_light_shadow_across_cube_faces_matches_the_reference() {
    // The taps read from a neighbouring face agree within the usual bound, ties reported.
    common::check("shadow_seam", &scene(3), W, H);
}
