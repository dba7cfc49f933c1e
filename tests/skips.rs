//! Every skip of the compute path turned off in turn changes no pixel: the image and the
//! triangle ids stay byte-identical to those with every skip on (the ablation's premise).

mod common;

use common::Bounds;

use fiatlux::gpu::{GpuRenderer, Skips};
use fiatlux::scene::{procedural, Camera, Material, Scene, Wireframe};
use glam::{Mat4, Vec3};

/// What setup decided, counted: triangles drawn, culled back-facing, frustum, degenerate,
/// clipped.
fn setup_counts(s: &fiatlux::FrameStats) -> [u64; 5] {
    [
        s.triangles_drawn,
        s.culled_backface,
        s.culled_frustum,
        s.culled_degenerate,
        s.clipped,
    ]
}

/// Renders `scene` with every skip on, then with each one off, and compares.
fn identical_without_each_skip(gpu: &mut GpuRenderer, name: &str, scene: &Scene, w: u32, h: u32) {
    gpu.set_skips(Skips::ALL);
    let want = gpu.render(scene, w, h).unwrap();
    for (skip, skips) in Skips::each_off().into_iter().chain([("all", Skips::NONE)]) {
        gpu.set_skips(skips);
        let got = gpu.render(scene, w, h).unwrap();
        let changed = got.differing_pixels(&want);
        assert!(
            changed == 0,
            "{name}: the image changes with the {skip} skip off: {changed} px"
        );
        assert_eq!(
            got.stats.pixels_shaded, want.stats.pixels_shaded,
            "{name}: {skip}"
        );
        // Skips that cull nothing count nothing differently.
        if [
            "mesh frustum",
            "empty tiles",
            "covered tiles",
            "small triangles",
            "micro triangles",
            "specialization",
            "geometry cache",
        ]
        .contains(&skip)
        {
            assert_eq!(
                setup_counts(&got.stats),
                setup_counts(&want.stats),
                "{name}: {skip}"
            );
        }
    }
    // Culling whole objects never changes what setup would count, whatever else is on: with
    // the triangle-frustum test off, setup clips against the guard band, and so does the
    // bounding-sphere test.
    for base in [
        Skips::ALL,
        Skips {
            triangle_frustum: false,
            ..Skips::ALL
        },
    ] {
        gpu.set_skips(base);
        let with = gpu.render(scene, w, h).unwrap().stats;
        gpu.set_skips(Skips {
            mesh_frustum: false,
            ..base
        });
        let without = gpu.render(scene, w, h).unwrap().stats;
        assert_eq!(
            setup_counts(&with),
            setup_counts(&without),
            "{name}: mesh culling over {base:?}"
        );
    }
    gpu.set_skips(Skips::DEFAULT);
    // And the image is the reference's, within the usual bounds (unbanded: the counters of a
    // banded frame are sums over its bands).
    gpu.set_band_rows(None);
    common::check_with(gpu, name, scene, w, h, Bounds::USUAL);
}

/// Objects in front of, beside and behind the camera; one-sided and two-sided materials; a
/// floor through the near plane; flat, Gouraud and toon materials.
fn mixed() -> Scene {
    let mut s = common::lit(Camera {
        eye: Vec3::new(0.0, 0.8, 4.0),
        target: Vec3::new(0.0, 0.3, 0.0),
        near: 0.3,
        ..Camera::default()
    });
    let mut flat = Material::plastic(Vec3::new(0.8, 0.2, 0.2));
    flat.shading = fiatlux::scene::Shading::Flat;
    let mut toon = Material::metal(Vec3::new(0.2, 0.3, 0.9));
    toon.shading = fiatlux::scene::Shading::Toon { bands: 3 };
    let mut gouraud = Material::matte(Vec3::new(0.6, 0.6, 0.5));
    gouraud.shading = fiatlux::scene::Shading::Gouraud;
    let m = [
        s.add_material(flat),
        s.add_material(common::two_sided(toon)),
        s.add_material(gouraud),
    ];
    for (i, x) in [-6.0f32, -1.0, 1.0, 6.0].iter().enumerate() {
        s.add_object(
            procedural::uv_sphere(0.6, 16, 8),
            Mat4::from_translation(Vec3::new(*x, 0.3, 0.0)),
            m[i % 2],
        );
    }
    s.add_object(
        procedural::torus(0.5, 0.2, 24, 12),
        Mat4::from_translation(Vec3::new(0.0, 0.3, 8.0)), // behind the camera
        m[1],
    );
    s.add_object(
        procedural::plane(20.0, 20.0, 8),
        Mat4::from_translation(Vec3::new(0.0, -0.4, 0.0)),
        m[2],
    );
    // Sub-pixel and zero-area triangles.
    s.add_object(
        procedural::triangle_soup(400, 7, 1.5, 0.004),
        Mat4::from_translation(Vec3::new(0.0, 0.6, 1.0)),
        m[0],
    );
    s
}

#[test]
fn mixed_scene() {
    let mut gpu = common::gpu();
    let frame = gpu.render(&mixed(), 256, 160).unwrap();
    // The spheres far left and right and the torus behind the camera are culled whole.
    assert_eq!(frame.stats.meshes_culled, 3);
    identical_without_each_skip(&mut gpu, "skips_mixed", &mixed(), 256, 160);
}

#[test]
fn frames_allocate_nothing_once_warm() {
    let mut gpu = common::gpu();
    let s = mixed();
    gpu.render(&s, 256, 160).unwrap();
    let before = gpu.device_allocations();
    for _ in 0..3 {
        gpu.render(&s, 256, 160).unwrap();
    }
    assert_eq!(
        gpu.device_allocations(),
        before,
        "device buffers created per frame"
    );
    // A smaller frame, a moved camera and new light colours reuse the buffers too.
    let mut moved = s.clone();
    moved.camera.eye.x += 0.5;
    moved.lights[0] =
        fiatlux::scene::Light::point(Vec3::new(1.0, 3.0, 2.0), Vec3::splat(0.7), Vec3::X);
    gpu.render(&moved, 200, 100).unwrap();
    assert_eq!(gpu.device_allocations(), before);
}

#[test]
fn mixed_scene_with_a_wireframe_in_bands() {
    let mut gpu = common::gpu();
    gpu.set_band_rows(Some(48));
    let mut s = mixed();
    s.wireframe = Some(Wireframe {
        width: 1.5,
        color: Vec3::new(1.0, 1.0, 0.0),
        alone: false,
    });
    identical_without_each_skip(&mut gpu, "skips_wire_banded", &s, 200, 120);
}

/// A dense view (a torus of 60 k triangles and a sphere of 9 k in 192x108 pixels): most
/// triangles cover at most 2x2 pixels, so setup's micro-triangle path fills them, with no bin
/// entry.  Turning it off, or any other skip, changes no pixel, and the frame matches the
/// reference whole, in bands (the path's band offsets) and in chunks (its tiles-only mode in
/// the shading pass).
#[test]
fn dense_scene_takes_the_micro_path() {
    let mut s = common::lit(Camera::default());
    let a = s.add_material(Material::plastic(Vec3::new(0.8, 0.5, 0.2)));
    let mut flat = Material::matte(Vec3::new(0.3, 0.5, 0.9));
    flat.shading = fiatlux::scene::Shading::Flat;
    let b = s.add_material(common::two_sided(flat));
    s.add_object(
        procedural::torus(1.2, 0.45, 300, 100),
        Mat4::from_rotation_x(0.7),
        a,
    );
    s.add_object(procedural::uv_sphere(0.5, 96, 48), Mat4::IDENTITY, b);
    let (w, h) = (192, 108);
    let mut gpu = common::gpu();
    // The micro path is on by default (Skips::DEFAULT).
    let on = gpu.render(&s, w, h).unwrap().stats;
    gpu.set_skips(Skips {
        micro_triangles: false,
        ..Skips::DEFAULT
    });
    let off = gpu.render(&s, w, h).unwrap().stats;
    gpu.set_skips(Skips::DEFAULT);
    assert_eq!(on.triangles_drawn, off.triangles_drawn);
    assert!(
        on.bin_entries * 10 < off.bin_entries,
        "the micro-triangle path was not taken: {} bin entries ({} without the path)",
        on.bin_entries,
        off.bin_entries
    );
    identical_without_each_skip(&mut gpu, "skips_dense", &s, w, h);
    gpu.set_skips(Skips::DEFAULT);
    let whole = gpu.render(&s, w, h).unwrap();
    gpu.set_band_rows(Some(32));
    let banded = gpu.render(&s, w, h).unwrap();
    assert_eq!(
        banded.differing_pixels(&whole),
        0,
        "bands change the dense frame"
    );
    gpu.set_band_rows(None);
    gpu.set_max_chunk_triangles(Some(16_384));
    common::check_with(&mut gpu, "dense_chunked", &s, w, h, Bounds::USUAL);
    assert!(gpu.last_frame_chunks() > 1);
}

/// A dense view of triangles too large for the micro path (20 k triangles of about 20 pixels
/// in 64x48 pixels): the raster buffer sized for a dense view (a quarter of the triangles and
/// of the pixels) overflows, the frame runs again with room for all of them, and it matches
/// the reference, then and on the next frame, and the frame without the micro path.
#[test]
fn a_dense_view_of_large_triangles_outgrows_the_dense_estimate() {
    let mut s = common::lit(Camera::default());
    let m = s.add_material(common::two_sided(Material::plastic(Vec3::new(
        0.3, 0.6, 0.9,
    ))));
    s.add_object(
        procedural::triangle_soup(20_000, 11, 3.0, 1.0),
        Mat4::IDENTITY,
        m,
    );
    let mut gpu = common::gpu();
    let first = common::check_with(&mut gpu, "dense_large", &s, 64, 48, Bounds::USUAL);
    let dense_estimate = 20_000 / 4 + 64 * 48 / 4 + 64;
    assert!(
        first.got.stats.triangles_drawn > 2 * dense_estimate,
        "{} triangles drawn: the dense estimate did not overflow",
        first.got.stats.triangles_drawn
    );
    let again = gpu.render(&s, 64, 48).unwrap();
    assert!(again.identical(&first.got), "the next frame differs");
    gpu.set_skips(Skips {
        micro_triangles: false,
        ..Skips::DEFAULT
    });
    let without = gpu.render(&s, 64, 48).unwrap();
    assert!(
        without.identical(&first.got),
        "the micro path changed the frame"
    );
}

#[test]
fn large_triangles_cover_whole_tiles() {
    // A few big quads: most (triangle, tile) pairs are fully covered.
    let mut s = common::lit(Camera::default());
    let m = s.add_material(Material::plastic(Vec3::new(0.3, 0.7, 0.3)));
    s.add_object(procedural::cube(1.5), Mat4::from_rotation_y(0.5), m);
    let mut gpu = common::gpu();
    identical_without_each_skip(&mut gpu, "skips_cube", &s, 320, 240);
}

#[test]
fn default_scene_and_lights_of_each_kind() {
    let mut gpu = common::gpu();
    let s = Scene::default_scene();
    identical_without_each_skip(&mut gpu, "skips_default", &s, 240, 135);
    let mut s = common::lecture("specular");
    s.lights.push(fiatlux::scene::Light::directional(
        Vec3::new(1.0, -1.0, -1.0),
        Vec3::splat(0.3),
    ));
    s.lights.push(common::lecture_spot(
        Vec3::splat(1.0),
        Vec3::new(1.0, 0.1, 0.0),
    ));
    identical_without_each_skip(&mut gpu, "skips_lights", &s, 240, 135);
}
