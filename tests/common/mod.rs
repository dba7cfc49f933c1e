//! Shared by the integration tests: GPU-vs-reference comparison with failure images.
#![allow(dead_code)]

use fiatlux::compare::{self, Agreement};
use fiatlux::gpu::{Context, GpuRenderer};
use fiatlux::reference::Reference;
use fiatlux::scene::{Camera, Light, Material, Scene};
use fiatlux::Frame;
use glam::Vec3;
use std::path::PathBuf;
use std::sync::Arc;

/// A renderer with the validation layer on, whatever the environment says: any validation
/// message makes render() return an error, which fails the test.
pub fn gpu() -> GpuRenderer {
    let ctx =
        Context::with_validation(true).expect("Vulkan with validation (run scripts/setup.sh)");
    GpuRenderer::with_context(Arc::new(ctx)).expect("GPU renderer")
}

/// Where a failing test leaves its images.
pub fn output_dir(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("differential")
        .join(name)
}

/// Renders `scene` with both backends and returns (reference frame, gpu frame, agreement).
pub fn render_both(
    gpu: &mut GpuRenderer,
    scene: &Scene,
    w: u32,
    h: u32,
) -> (Reference, Frame, Frame, Agreement) {
    let reference = Reference::new(scene, w, h).expect("reference setup");
    let want = reference.render();
    let got = gpu.render(scene, w, h).expect("GPU render");
    let agreement = compare::compare(&reference, &want, &got).expect("compare");
    (reference, want, got, agreement)
}

/// Checks the project's bounds: identical coverage, visibility equal up to reported depth
/// ties, colour within 1/255 where the triangle agrees.  On failure writes want/got/diff PNGs.
pub fn check(name: &str, scene: &Scene, w: u32, h: u32) -> Agreement {
    let mut gpu = gpu();
    check_with(&mut gpu, name, scene, w, h)
}

/// [`check`] with a renderer the caller keeps.
pub fn check_with(gpu: &mut GpuRenderer, name: &str, scene: &Scene, w: u32, h: u32) -> Agreement {
    let (reference, want, got, a) = render_both(gpu, scene, w, h);
    let covered = want
        .triangle
        .iter()
        .filter(|&&t| t != fiatlux::abi::NO_TRIANGLE)
        .count();
    eprintln!(
        "{name} {w}x{h}: {} triangles, {} drawn, {covered} px covered: {a}",
        want.stats.triangles_in, got.stats.triangles_drawn
    );
    // The frame counters must agree too: they count the same contract's decisions.
    let (ws, gs) = (&want.stats, &got.stats);
    let counts = |s: &fiatlux::FrameStats| {
        [
            s.triangles_in,
            s.triangles_drawn,
            s.culled_backface,
            s.culled_frustum,
            s.culled_degenerate,
            s.clipped,
            s.pixels_shaded,
        ]
    };
    assert_eq!(
        counts(ws),
        counts(gs),
        "{name}: counters (in, drawn, back, frustum, degenerate, clipped, shaded) differ"
    );
    if !a.within(1) {
        let dir = output_dir(name);
        compare::write_images(&dir, &reference, &want, &got).expect("write failure images");
        panic!(
            "{name}: GPU and reference disagree: {a}; images in {}",
            dir.display()
        );
    }
    a
}

/// The shared meshes folder beside the project, if present.
pub fn shared_mesh(relative: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/meshes")
        .join(relative);
    if p.exists() {
        Some(p)
    } else {
        eprintln!(
            "skipping: {} is absent (the shared meshes live in ../shared/meshes)",
            p.display()
        );
        None
    }
}

/// A scene with `camera` and two point lights.
pub fn lit(camera: Camera) -> Scene {
    let mut s = Scene::new(camera);
    s.lights.push(Light::point(
        Vec3::new(3.0, 4.0, 5.0),
        Vec3::new(1.0, 0.9, 0.8),
        Vec3::new(1.0, 0.0, 0.01),
    ));
    s.lights.push(Light::point(
        Vec3::new(-4.0, 1.0, 3.0),
        Vec3::new(0.3, 0.4, 0.6),
        Vec3::new(1.0, 0.05, 0.0),
    ));
    s
}

/// `m`, drawn from both sides.
pub fn two_sided(m: Material) -> Material {
    Material {
        two_sided: true,
        ..m
    }
}
