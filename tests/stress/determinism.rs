//! Determinism: byte-identical frames across runs (across lavapipe's thread counts, which
//! need a process each, in the command line's tests: cli/tests/determinism.rs).

use crate::common::two_sided;
use crate::TimedCase;
use fiatlux::scene::{procedural, Material, Scene};
use glam::{Mat4, Vec3};

/// Ten renders of a scene full of ties (coplanar overlaps, interpenetration, a soup) by one
/// renderer are byte-identical: colour, triangle ids and depth bits.
#[test]
fn determinism_ten_runs() {
    let mut case = TimedCase::start("determinism 10 runs");
    let (w, h) = (320, 240);
    let mut s = Scene::default_scene();
    let m = s.add_material(two_sided(Material::plastic(Vec3::new(0.3, 0.6, 0.9))));
    s.add_object(
        procedural::triangle_soup(3000, 11, 3.0, 0.3),
        Mat4::IDENTITY,
        m,
    );
    let facing = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
    s.add_object(procedural::plane(3.0, 3.0, 3), facing, m);
    s.add_object(procedural::plane(3.0, 3.0, 4), facing, m);
    let first = case.gpu.render(&s, w, h).unwrap();
    let mut same = 1;
    for _ in 1..10 {
        same += case.gpu.render(&s, w, h).unwrap().identical(&first) as usize;
    }
    case.say(format!(
        "{w}x{h}, {} triangles, {} px covered: {same}/10 byte-identical",
        s.triangle_count(),
        first.covered_pixels()
    ));
    assert_eq!(same, 10);
}
