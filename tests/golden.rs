//! Golden images of canonical scenes.  The CPU reference must reproduce each image in
//! tests/golden/ byte for byte; the GPU path is held to the reference by the differential
//! bounds.  `FIATLUX_BLESS=1 cargo test --test golden` rewrites the images (review them by eye).

mod common;

use common::lecture;
use fiatlux::reference::Reference;
use fiatlux::scene::{Light, Scene, Shading, Wireframe};
use glam::Vec3;
use std::path::PathBuf;

const W: u32 = 240;
const H: u32 = 135;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Renders `scene` with the reference, compares it with tests/golden/<name>.png exactly, then
/// checks the GPU against the reference.
fn golden(name: &str, scene: &Scene) {
    let frame = Reference::new(scene, W, H).unwrap().render();
    let path = root().join("tests/golden").join(format!("{name}.png"));
    if std::env::var("FIATLUX_BLESS").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        frame.color.save(&path).unwrap();
    }
    let want = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with FIATLUX_BLESS=1)", path.display()))
        .to_rgba8();
    if want.as_raw() != frame.color.as_raw() {
        let dir = common::output_dir(&format!("golden_{name}"));
        std::fs::create_dir_all(&dir).unwrap();
        frame.color.save(dir.join("reference.png")).unwrap();
        panic!(
            "{name}: the reference no longer matches {}; new image in {}",
            path.display(),
            dir.display()
        );
    }
    common::check(name, scene, W, H);
}

#[test]
fn lecture_sequence_wireframe_ambient_diffuse_specular() {
    for step in ["wireframe", "ambient", "diffuse", "specular"] {
        golden(&format!("lecture_{step}"), &lecture(step));
    }
}

#[test]
fn specular_coefficient_sweep() {
    for ks in [0.0f32, 0.3, 0.9] {
        let mut s = lecture("specular");
        for m in &mut s.materials {
            m.specular = Vec3::splat(ks);
        }
        golden(&format!("ks_{ks:.1}"), &s);
    }
}

#[test]
fn shininess_sweep() {
    for n in [2.0f32, 20.0, 200.0] {
        let mut s = lecture("specular");
        for m in &mut s.materials {
            m.shininess = n;
        }
        golden(&format!("n_{n}"), &s);
    }
}

#[test]
fn each_light_type() {
    let lights = [
        (
            "point",
            Light::point(
                Vec3::new(-3.0, 4.0, 4.0),
                Vec3::ONE,
                Vec3::new(1.0, 0.0, 0.01),
            ),
        ),
        (
            "spot",
            common::lecture_spot(Vec3::splat(1.4), Vec3::new(1.0, 0.0, 0.0)),
        ),
        (
            "directional",
            Light::directional(Vec3::new(1.0, -1.5, -1.0), Vec3::splat(0.9)),
        ),
    ];
    for (name, light) in lights {
        let mut s = lecture("specular");
        s.lights = vec![light];
        golden(&format!("light_{name}"), &s);
    }
}

#[test]
fn each_shading_model() {
    for shading in Shading::ALL {
        let mut s = lecture("specular");
        for m in &mut s.materials {
            m.shading = shading;
        }
        golden(&format!("shading_{}", shading.name()), &s);
    }
}

#[test]
fn gouraud_against_phong_on_a_coarse_sphere() {
    for shading in [Shading::Gouraud, Shading::Phong] {
        let mut s = lecture("specular");
        s.objects.truncate(1);
        s.objects[0].mesh = fiatlux::scene::procedural::uv_sphere(0.9, 10, 6).into();
        for m in &mut s.materials {
            m.shading = shading;
            m.shininess = 80.0;
        }
        golden(&format!("coarse_sphere_{}", shading.name()), &s);
    }
}

#[test]
fn wireframe_over_each_shading_model() {
    for shading in [Shading::Flat, Shading::Phong] {
        let mut s = lecture("specular");
        for m in &mut s.materials {
            m.shading = shading;
        }
        s.wireframe = Some(Wireframe {
            width: 1.0,
            color: Vec3::ZERO,
            alone: false,
        });
        golden(&format!("wireframe_over_{}", shading.name()), &s);
    }
}
