//! Multi-sample anti-aliasing: coverage and depth at 1 to 16 samples per pixel, on both
//! backends.  Sample masks must be identical to the reference's (coverage per sample),
//! visibility equal up to ties per sample, and the resolved colour within 1/255 where the
//! masks agree.

mod common;

use common::{lit, two_sided, Bounds, Screen};
use fiatlux::abi::NO_TRIANGLE;
use fiatlux::raster::{sample_positions, SAMPLE_COUNTS};
use fiatlux::scene::{procedural, Antialias, Camera, Material, Scene, Shading, Wireframe};
use glam::{Mat4, Vec3};

/// How the samples of a pixel are shaded: multi-sampling with merged surfaces (the default),
/// multi-sampling per triangle, or every sample.
#[derive(Clone, Copy, Debug)]
enum Mode {
    Merged,
    PerTriangle,
    PerSample,
}

const MODES: [Mode; 3] = [Mode::Merged, Mode::PerTriangle, Mode::PerSample];

/// `scene` with `samples` samples per pixel, shaded as `mode` says.
fn with_samples(scene: &Scene, samples: u32, mode: Mode) -> Scene {
    let mut s = scene.clone();
    s.antialias = Antialias {
        samples,
        per_sample: matches!(mode, Mode::PerSample),
        merge_surfaces: matches!(mode, Mode::Merged),
    };
    s
}

/// A sphere in front of two interpenetrating two-sided planes: silhouettes, an intersection
/// line and back faces.
fn sphere_and_planes() -> Scene {
    let mut s = lit(Camera::default());
    let ball = s.add_material(Material::plastic(Vec3::new(0.9, 0.2, 0.1)));
    let a = s.add_material(two_sided(Material::plastic(Vec3::new(0.2, 0.8, 0.3))));
    let b = s.add_material(two_sided(Material::metal(Vec3::new(0.9, 0.7, 0.3))));
    let facing = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
    s.add_object(
        procedural::icosphere(0.8, 3),
        Mat4::from_translation(Vec3::new(0.6, 0.2, 0.8)),
        ball,
    );
    s.add_object(
        procedural::plane(3.0, 3.0, 4),
        Mat4::from_rotation_y(0.5) * facing,
        a,
    );
    s.add_object(
        procedural::plane(3.0, 3.0, 4),
        Mat4::from_rotation_y(-0.5) * facing,
        b,
    );
    s
}

#[test]
fn every_sample_count_matches_the_reference() {
    let mut gpu = common::gpu();
    let base = sphere_and_planes();
    for &n in &SAMPLE_COUNTS {
        for mode in MODES {
            if n == 1 && !matches!(mode, Mode::Merged) {
                continue;
            }
            let name = format!("aa_planes_{n}_{mode:?}");
            let scene = with_samples(&base, n, mode);
            let both = common::check_with(&mut gpu, &name, &scene, 160, 120, Bounds::USUAL);
            assert_eq!(both.got.samples, n);
            assert_eq!(both.got.triangle.len(), 160 * 120 * n as usize);
        }
    }
}
