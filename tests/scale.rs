//! Scenes larger than one storage-buffer binding: their buffers are reached by device address
//! (the addressed variant of the pipelines), and the frame must still match the CPU reference.
//! Scenes whose per-frame data does not fit the device's memory stream through in chunks;
//! instances of one mesh store it once.  Scenes that cannot fit the device's memory even so are
//! refused before any allocation.

mod common;

use common::{check_with, gpu, lit, Bounds};
use fiatlux::scene::{procedural, Camera, Material, Scene};
use glam::{Mat4, Vec3};
use std::sync::Arc;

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

/// Raster triangles take 64 bytes each, sized for every input triangle and an eighth more
/// when the micro-triangle path is off: 2.5 M triangles need 180 MB, beyond lavapipe's
/// 128 MiB binding, and all the frame's buffers together more than two bindings.
#[test]
fn a_mesh_beyond_two_bindings_matches_the_reference() {
    let scene = torus(1250, 1000, Vec3::new(0.8, 0.5, 0.2));
    assert_eq!(scene.triangle_count(), 2_500_000);
    let mut renderer = gpu();
    // With the micro path (a dense view) most triangles need no raster triangle, and the
    // buffers of this scene fit one binding each.
    renderer.set_skips(fiatlux::gpu::Skips {
        micro_triangles: false,
        ..fiatlux::gpu::Skips::DEFAULT
    });
    let binding = renderer.device().max_storage_buffer_range;
    let raster_bytes = scene.triangle_count() as u64 * 9 / 8 * 64;
    if raster_bytes <= binding {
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

/// With bindings limited to 256 KiB, 60,000 small triangles over a 192x128 frame need more bin
/// entries than one binding holds: the bins (and the other per-triangle buffers) are reached by
/// address, the frame is rendered in bands, and it matches the reference and the frame rendered
/// with the device's own limit.
#[test]
fn bins_beyond_one_binding_match_the_reference() {
    let mut scene = lit(Camera {
        eye: Vec3::new(0.0, 0.0, 3.0),
        target: Vec3::ZERO,
        ..Camera::default()
    });
    let m = scene.add_material(common::two_sided(Material::plastic(Vec3::new(
        0.7, 0.4, 0.9,
    ))));
    scene.add_object(
        procedural::triangle_soup(60_000, 7, 1.6, 0.04),
        Mat4::IDENTITY,
        m,
    );
    let mut renderer = gpu();
    // Dense enough for the micro-triangle path, which would bin almost nothing.
    renderer.set_skips(fiatlux::gpu::Skips {
        micro_triangles: false,
        ..fiatlux::gpu::Skips::DEFAULT
    });
    let limit = 256 << 10;
    renderer.set_binding_limit(Some(limit));
    let both = check_with(
        &mut renderer,
        "bins_beyond_a_binding",
        &scene,
        192,
        128,
        Bounds::USUAL,
    );
    let bins = both.got.stats.bin_entries * 8;
    assert!(
        bins > limit,
        "{bins} bytes of bins fit one binding of {limit}"
    );
    assert!(renderer.last_frame_addressed());
    renderer.set_binding_limit(None);
    let plain = renderer.render(&scene, 192, 128).expect("renders");
    assert!(!renderer.last_frame_addressed());
    assert_same_frame(&both.got, &plain, "limited bindings against the device's");
}

/// Asserts that two GPU frames of one scene are the same bits: colour, depth and ids.
fn assert_same_frame(a: &fiatlux::Frame, b: &fiatlux::Frame, what: &str) {
    assert_eq!(a.triangle, b.triangle, "{what}: triangle ids differ");
    let bits = |f: &fiatlux::Frame| f.depth.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(a), bits(b), "{what}: depths differ");
    assert!(a.color == b.color, "{what}: colours differ");
}

/// A torus of 262,144 triangles (8 blocks of 32,768), an instance of it and a cube, streamed
/// through chunks of two blocks: chunks split both tori, and the frame matches the reference
/// and is bit for bit the frame rendered in one chunk.  The torus's vertices are renumbered
/// from a third of the way round, so that one block uses the first and the last vertices (two
/// vertex windows, as at a seam).
#[test]
fn a_chunked_frame_whose_chunks_split_objects_matches_the_reference() {
    let mut scene = torus(2048, 64, Vec3::new(0.8, 0.5, 0.2));
    {
        let m = Arc::make_mut(&mut scene.objects[0].mesh);
        let n = m.positions.len();
        let by = n / 3;
        m.positions.rotate_left(by);
        m.normals.rotate_left(by);
        if !m.uvs.is_empty() {
            m.uvs.rotate_left(by);
        }
        for t in &mut m.triangles {
            *t = t.map(|i| ((i as usize + n - by) % n) as u32);
        }
    }
    let mesh = scene.objects[0].mesh.clone();
    let m = scene.add_material(Material::plastic(Vec3::new(0.2, 0.5, 0.8)));
    scene.add_instance(&mesh, Mat4::from_translation(Vec3::new(0.9, -0.3, -0.8)), m);
    let cube = scene.add_material(Material::matte(Vec3::new(0.3, 0.8, 0.3)));
    scene.add_object(
        procedural::cube(0.6),
        Mat4::from_translation(Vec3::new(-1.0, 0.2, 0.5)),
        cube,
    );
    let mut renderer = gpu();
    renderer.set_max_chunk_triangles(Some(2 * 32_768));
    let both = check_with(&mut renderer, "chunked", &scene, 320, 240, Bounds::USUAL);
    let chunks = renderer.last_frame_chunks();
    assert!(chunks >= 8, "{chunks} chunks");
    assert!(both.got.covered_pixels() > 20_000);
    let chunked_bytes = both.got.stats.device_bytes;
    renderer.set_max_chunk_triangles(None);
    let whole = renderer
        .render(&scene, 320, 240)
        .expect("renders in one chunk");
    assert_eq!(renderer.last_frame_chunks(), 1);
    assert_same_frame(&both.got, &whole, "chunked against one chunk");
    // Counters do not depend on chunking (besides the tiles, counted per chunk).
    let (a, b) = (&both.got.stats, &whole.stats);
    assert_eq!(
        (
            a.triangles_drawn,
            a.culled_backface,
            a.bin_entries,
            a.pixels_shaded
        ),
        (
            b.triangles_drawn,
            b.culled_backface,
            b.bin_entries,
            b.pixels_shaded
        )
    );
    // A fresh renderer's chunked frame holds far fewer bytes than the whole frame's.
    let mut fresh = gpu();
    fresh.set_max_chunk_triangles(Some(2 * 32_768));
    let f = fresh.render(&scene, 320, 240).expect("renders chunked");
    assert_same_frame(&f, &whole, "fresh chunked renderer");
    assert!(
        f.stats.device_bytes * 2 < whole.stats.device_bytes,
        "chunked {} bytes against {} in one chunk (first chunked frame {chunked_bytes})",
        f.stats.device_bytes,
        whole.stats.device_bytes
    );
}

/// A memory budget below the whole frame's needs makes the renderer stream in chunks on its
/// own, and the frame still matches the reference.
#[test]
fn a_frame_beyond_the_memory_budget_streams_through_chunks() {
    let scene = torus(1024, 256, Vec3::new(0.6, 0.6, 0.3));
    assert_eq!(scene.triangle_count(), 524_288);
    let mut renderer = gpu();
    let whole = renderer.render(&scene, 320, 240).expect("fits the device");
    assert_eq!(renderer.last_frame_chunks(), 1);
    let budget = whole.stats.device_bytes / 2;
    let mut limited = gpu();
    limited.set_memory_budget(Some(budget));
    let both = check_with(
        &mut limited,
        "budget_chunks",
        &scene,
        320,
        240,
        Bounds::USUAL,
    );
    assert!(limited.last_frame_chunks() > 1);
    assert!(
        both.got.stats.device_bytes <= budget,
        "{} bytes used, budget {budget}",
        both.got.stats.device_bytes
    );
    assert_same_frame(&both.got, &whole, "budget-chunked against one chunk");
}

/// Instances: one sphere mesh placed 60 times with its own transforms and materials is stored
/// once, matches the reference (triangle ids count every instance), and needs less device
/// memory than the same scene with a copy of the mesh per object.
#[test]
fn instances_store_one_mesh_and_match_the_reference() {
    let build = |shared: bool| {
        let mut scene = lit(Camera {
            eye: Vec3::new(0.0, 5.0, 9.0),
            target: Vec3::ZERO,
            ..Camera::default()
        });
        let mesh = Arc::new(procedural::uv_sphere(0.4, 96, 48));
        for k in 0..60 {
            let hue = k as f32 / 60.0;
            let m = scene.add_material(Material::plastic(Vec3::new(hue, 1.0 - hue, 0.5)));
            let at = Vec3::new((k % 10) as f32 - 4.5, 0.0, (k / 10) as f32 * 1.1 - 3.0);
            let place = Mat4::from_translation(at) * Mat4::from_rotation_y(k as f32);
            if shared {
                scene.add_instance(&mesh, place, m);
            } else {
                scene.add_object((*mesh).clone(), place, m);
            }
        }
        scene
    };
    let shared = build(true);
    let mut renderer = gpu();
    let both = check_with(&mut renderer, "instances", &shared, 480, 270, Bounds::USUAL);
    assert!(both.got.covered_pixels() > 20_000);
    // Every instance is drawn: ids of the last instance appear.
    let per = shared.objects[0].mesh.triangles.len() as u32;
    assert!(both
        .got
        .triangle
        .iter()
        .any(|&t| t != u32::MAX && t >= 59 * per));
    let copies = build(false);
    let mut other = gpu();
    let c = other.render(&copies, 480, 270).expect("renders");
    assert_same_frame(&both.got, &c, "instances against copies");
    // Instanced and chunked at once.
    renderer.set_max_chunk_triangles(Some(32_768));
    let chunked = renderer.render(&shared, 480, 270).expect("renders chunked");
    assert!(renderer.last_frame_chunks() > 1);
    assert_same_frame(&chunked, &c, "chunked instances against copies");
    let mut fresh = gpu();
    let f = fresh.render(&shared, 480, 270).expect("renders");
    assert!(
        f.stats.device_bytes < c.stats.device_bytes,
        "instances take {} bytes, copies {}",
        f.stats.device_bytes,
        c.stats.device_bytes
    );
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
