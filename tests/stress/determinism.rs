//! Determinism: byte-identical frames across runs and across lavapipe's thread counts.

use crate::common::two_sided;
use crate::{gpu, say_timed, tmp_dir, TimedCase};
use fiatlux::scene::{procedural, Material, Scene};
use glam::{Mat4, Vec3};
use std::time::Instant;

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

/// lavapipe's thread count changes how invocations interleave, never the image: the CLI run
/// with LP_NUM_THREADS = 1, 2 and 4 writes identical pixels, equal to this process's render.
#[test]
fn determinism_across_lp_num_threads() {
    let t = Instant::now();
    let dir = tmp_dir("threads");
    let mut images = Vec::new();
    for threads in [1, 2, 4] {
        let out = dir.join(format!("default-{threads}.png"));
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_fiatlux"))
            .args([
                "render",
                "--backend",
                "gpu",
                "--width",
                "320",
                "--height",
                "240",
                "--out",
            ])
            .arg(&out)
            .env("LP_NUM_THREADS", threads.to_string())
            .env("FIATLUX_VALIDATE", "1")
            .output()
            .expect("run the fiatlux binary");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "LP_NUM_THREADS={threads}: {stderr}");
        images.push(image::open(&out).unwrap().to_rgba8());
    }
    let here = gpu().render(&Scene::default_scene(), 320, 240).unwrap();
    let same = images
        .iter()
        .filter(|i| i.as_raw() == images[0].as_raw())
        .count();
    let as_here = images[0].as_raw() == here.color.as_raw();
    say_timed(
        "determinism LP_NUM_THREADS 1/2/4",
        t,
        format!(
            "CLI 320x240 default scene: {same}/3 identical to LP_NUM_THREADS=1, {} to the \
             in-process render",
            if as_here { "equal" } else { "NOT equal" }
        ),
    );
    assert_eq!(same, 3);
    assert!(as_here);
}
