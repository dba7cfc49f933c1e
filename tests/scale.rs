//! Scenes larger than one storage-buffer binding: their buffers are reached by device address
//! (the addressed variant of the pipelines), and the frame must still match the CPU reference.
//! Scenes that cannot fit the device's memory are refused before any allocation.

mod common;

use common::{check_with, gpu, lit, Bounds};
use fiatlux::scene::{procedural, Camera, Material, Scene};
use glam::{Mat4, Vec3};

/// A [`lit`] torus of 2 x `segments` x `sides` triangles in plastic of `colour`, tilted towards
/// the camera.
fn torus(segments: u32, sides: u32, colour: Vec3) -> Scene {
    let mut scene = lit(Camera {
        eye: Vec3::new(0.0, 1.6, 3.2),
        target: Vec3::ZERO,
        ..Camera::default()
    });
    let m = scene.add_material(Material::plastic(colour));
    scene.add_object(
        procedural::torus(1.0, 0.4, segments, sides),
        Mat4::from_rotation_x(0.6),
        m,
    );
    scene
}

/// Interpolation planes take 112 bytes per input triangle: 2.5 M triangles need 280 MB, more
/// than twice lavapipe's 128 MiB binding, and the clip positions, world attributes, raster
/// triangles and small-triangle list of the 1.25 M vertices and 2.5 M triangles exceed it too.
#[test]
fn a_mesh_beyond_two_bindings_matches_the_reference() {
    let scene = torus(1250, 1000, Vec3::new(0.8, 0.5, 0.2));
    assert_eq!(scene.triangle_count(), 2_500_000);
    let mut renderer = gpu();
    let binding = renderer.device().max_storage_buffer_range;
    let interp_bytes = scene.triangle_count() as u64 * 112;
    if interp_bytes <= 2 * binding {
        eprintln!("skipping: this device's bindings ({binding} bytes) hold the whole scene");
        return;
    }
    let both = check_with(
        &mut renderer,
        "beyond_two_bindings",
        &scene,
        320,
        240,
        Bounds::USUAL,
    );
    assert!(renderer.last_frame_addressed(), "the large scene ran bound");
    let bytes = both.got.stats.device_bytes;
    assert!(
        bytes > 2 * binding,
        "{bytes} bytes of buffers: the scene should not fit two bindings"
    );
    assert!(both.got.covered_pixels() > 20_000);
    // The same renderer goes back to the bound variant for a small scene: buffers kept from the
    // large one that exceed a binding are replaced by ones that fit, not reused.
    let small = fiatlux::scene::Scene::default_scene();
    let after = check_with(
        &mut renderer,
        "after_a_large_scene",
        &small,
        160,
        90,
        Bounds::USUAL,
    );
    assert!(
        !renderer.last_frame_addressed(),
        "a small scene ran the addressed variant ({} bytes of buffers kept)",
        after.got.stats.device_bytes
    );
}

/// With a lowered memory budget the scene is refused with the sizes named, nothing is
/// allocated for it, and the renderer goes on rendering scenes that fit.
#[test]
fn a_scene_beyond_the_memory_budget_is_refused_before_any_allocation() {
    let scene = fiatlux::scene::Scene::default_scene();
    let mut renderer = gpu();
    renderer.set_memory_budget(Some(1 << 20));
    let before = renderer.device_allocations();
    let err = renderer
        .render(&scene, 640, 360)
        .expect_err("1 MiB cannot hold the default scene's frame");
    let text = err.to_string();
    assert!(
        text.contains("MiB of device memory") && text.contains("triangles"),
        "{text}"
    );
    assert_eq!(
        renderer.device_allocations(),
        before,
        "allocated before refusing"
    );
    renderer.set_memory_budget(None);
    let frame = renderer.render(&scene, 640, 360).expect("fits the device");
    assert!(frame.stats.device_bytes > 1 << 20);
}

/// Six million triangles (the "done when"): about 1.7 GB of device buffers, within
/// lavapipe's 2 GiB heap.  Slow under validation (about a minute), so run on demand:
/// `cargo test --test scale -- --ignored`.
#[test]
#[ignore]
fn six_million_triangles_match_the_reference() {
    let scene = torus(2000, 1500, Vec3::new(0.3, 0.6, 0.8));
    assert_eq!(scene.triangle_count(), 6_000_000);
    let both = check_with(&mut gpu(), "six_million", &scene, 640, 480, Bounds::USUAL);
    eprintln!(
        "six million triangles: {} MiB of device buffers, GPU {:.2} s, reference {:.2} s",
        both.got.stats.device_bytes >> 20,
        both.gpu_s,
        both.cpu_s
    );
}
