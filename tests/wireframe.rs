//! The wireframe: polygon edges (not triangulation diagonals) drawn with a width in pixels,
//! alone or over the shaded image, GPU against the CPU reference within the usual bounds.

mod common;

use common::Bounds;

use fiatlux::reference::Reference;
use fiatlux::scene::{procedural, Camera, Material, Scene, Wireframe};
use glam::{Mat4, Vec3};

const WIRE: Vec3 = Vec3::new(1.0, 1.0, 0.0);

fn wire(width: f32, alone: bool) -> Option<Wireframe> {
    Some(Wireframe {
        width,
        color: WIRE,
        alone,
    })
}

/// A uv sphere (quads and pole triangles), a torus and a floor that runs through the near
/// plane, so that clipped triangles draw their edges too.
fn scene(wireframe: Option<Wireframe>) -> Scene {
    let mut s = common::lit(Camera {
        eye: Vec3::new(0.0, 0.6, 3.5),
        target: Vec3::new(0.0, 0.2, 0.0),
        near: 0.5,
        ..Camera::default()
    });
    common::add_placed(
        &mut s,
        procedural::uv_sphere(0.8, 12, 6),
        Vec3::new(-0.7, 0.3, 0.0),
        Material::plastic(common::BALL),
    );
    let ring = s.add_material(common::two_sided(Material::metal(Vec3::new(0.3, 0.4, 0.9))));
    s.add_object(
        procedural::torus(0.5, 0.18, 16, 8),
        Mat4::from_translation(Vec3::new(0.9, 0.3, 0.0)) * Mat4::from_rotation_x(1.2),
        ring,
    );
    common::add_floor(&mut s, 12.0, Material::matte(common::FLOOR));
    s.wireframe = wireframe;
    s
}

#[test]
fn alone_and_over_agree_with_the_reference() {
    let mut gpu = common::gpu();
    for width in [1.0, 2.5, 6.0] {
        for alone in [true, false] {
            let name = format!("wire_{}_{width}", if alone { "alone" } else { "over" });
            let a = common::check_with(
                &mut gpu,
                &name,
                &scene(wire(width, alone)),
                320,
                200,
                Bounds::USUAL,
            )
            .agreement;
            assert!(a.colour_px > 10_000, "{name}: too little compared");
        }
    }
}

#[test]
fn banded_frames_draw_the_same_lines() {
    let mut gpu = common::gpu();
    let s = scene(wire(2.0, false));
    let whole = gpu.render(&s, 200, 120).unwrap();
    gpu.set_band_rows(Some(32));
    let banded = gpu.render(&s, 200, 120).unwrap();
    assert_eq!(whole.colour_differences(&banded, 0), 0);
}

/// Colour of pixel (x, y) of a reference frame.
fn at(frame: &fiatlux::Frame, x: u32, y: u32) -> [u8; 3] {
    let p = frame.color.get_pixel(x, y).0;
    [p[0], p[1], p[2]]
}

/// A 4 x 4 grid of quads, seen head-on so that its lines are axis-aligned with known pixel
/// positions: edges every 16 px from x = 32 to 96 and y = 16 to 80 in a 128 x 96 image.
fn grid(width: f32) -> Scene {
    // An orthographic-like narrow view: the camera far away with a small field of view.
    let d = 100.0;
    let mut s = Scene::new(Camera {
        eye: Vec3::new(0.0, 0.0, d),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y: 2.0 * (0.5f32 / d).atan(), // the view spans y in [-0.5, 0.5] at z = 0
        near: 1.0,
        far: 200.0,
        ortho_half_height: None,
    });
    s.background = glam::Vec4::new(0.0, 0.0, 0.0, 1.0);
    let m = s.add_material(Material::matte(Vec3::ONE));
    // plane() lies in xz; stand it up facing +z.  64 px of 96 rows = 2/3 of the view.
    s.add_object(
        procedural::plane(2.0 / 3.0, 2.0 / 3.0, 4),
        Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
        m,
    );
    s.wireframe = wire(width, true);
    s
}

#[test]
fn quads_show_their_edges_and_not_their_diagonals() {
    let frame = Reference::new(&grid(1.0), 128, 96).unwrap().render();
    let lit = |x, y| at(&frame, x, y) != [0, 0, 0];
    // Inside each quad (16 px cells between lines at 32, 48, 64, 80, 96 and 16, 32, ..., 80),
    // along both diagonals, nothing is drawn.
    for cell_x in 0..4 {
        for cell_y in 0..4 {
            let (x0, y0) = (32 + 16 * cell_x, 16 + 16 * cell_y);
            for k in 3..13 {
                assert!(
                    !lit(x0 + k, y0 + k),
                    "diagonal drawn at ({}, {})",
                    x0 + k,
                    y0 + k
                );
                assert!(
                    !lit(x0 + k, y0 + 15 - k),
                    "diagonal drawn in cell {cell_x},{cell_y}"
                );
            }
        }
    }
    // Every polygon edge is drawn along its whole length.
    for i in 0..5 {
        for t in 18..78 {
            assert!(
                lit(32 + 16 * i, t) || lit(31 + 16 * i, t),
                "vertical line {i} gap at y {t}"
            );
            assert!(
                lit(t + 16, 16 + 16 * i) || lit(t + 16, 15 + 16 * i),
                "horizontal line {i}"
            );
        }
    }
    common::check("wire_grid", &grid(1.0), 128, 96);
}

#[test]
fn line_width_is_in_pixels() {
    // An interior vertical edge at x = 64 exactly (pixel boundary): pixel centres lie at
    // 0.5, 1.5, ... px from it on each side, so the weight clamp(w/2 + 0.5 - d, 0, 1) gives,
    // per side, floor(w/2) full pixels, then a partial one where w is odd.
    for (width, full) in [(1.0f32, 0u32), (2.0, 1), (3.0, 1), (4.0, 2), (6.5, 3)] {
        let frame = Reference::new(&grid(width), 128, 96).unwrap().render();
        let y = 40; // inside a cell row, away from horizontal lines
        let profile: Vec<u8> = (56..72).map(|x| at(&frame, x, y)[0]).collect();
        let expect: Vec<u8> = (56..72)
            .map(|x: i32| {
                let d = (x as f32 + 0.5 - 64.0).abs();
                let a = (width / 2.0 + 0.5 - d).clamp(0.0, 1.0);
                (a * 255.0).round() as u8
            })
            .collect();
        assert_eq!(profile, expect, "width {width}");
        let solid = profile.iter().filter(|&&v| v == 255).count() as u32;
        assert_eq!(solid, 2 * full, "width {width}");
        common::check(&format!("wire_width_{width}"), &grid(width), 128, 96);
    }
}

#[test]
fn bad_wireframes_are_refused() {
    for width in [0.0, -1.0, f32::NAN, f32::INFINITY, 65.0] {
        let err = fiatlux::reference::render(&scene(wire(width, true)), 64, 48).unwrap_err();
        assert!(err.to_string().contains("wireframe width"), "{err}");
        let err = common::gpu()
            .render(&scene(wire(width, true)), 64, 48)
            .err()
            .unwrap();
        assert!(err.to_string().contains("wireframe width"), "{err}");
    }
    let mut s = scene(wire(1.0, false));
    s.wireframe.as_mut().unwrap().color = Vec3::new(f32::NAN, 0.0, 0.0);
    assert!(fiatlux::reference::render(&s, 64, 48).is_err());
}
