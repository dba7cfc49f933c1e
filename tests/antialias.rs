//! Multi-sample anti-aliasing: coverage and depth at 1 to 16 samples per pixel, on both
//! backends.  Sample masks must be identical to the reference's (coverage per sample),
//! visibility equal up to ties per sample, and the resolved colour within 1/255 where the
//! masks agree.

mod common;

use common::{lit, two_sided, Bounds, Screen};
use fiatlux::abi::NO_TRIANGLE;
use fiatlux::raster::{sample_positions, SAMPLE_COUNTS};
use fiatlux::reference::Reference;
use fiatlux::scene::{procedural, Antialias, Camera, Material, Mesh, Scene, Shading, Wireframe};
use fiatlux::{Frame, Outputs};
use glam::{Mat4, Vec3, Vec4};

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

/// The default scene, the lecture's wireframe and specular scenes, each shading model, a
/// textured floor: 4 samples (and 16 for the default scene) against the reference.
#[test]
fn scenes_and_models_match_the_reference_at_4_samples() {
    let mut gpu = common::gpu();
    let mut cases: Vec<(String, Scene)> = vec![
        ("default".into(), Scene::default_scene()),
        ("lecture_wireframe".into(), common::lecture("wireframe")),
        ("lecture_specular".into(), common::lecture("specular")),
        (
            "checker_floor".into(),
            fiatlux::scene::presets::checker_floor(fiatlux::scene::TextureFilter::Trilinear, true),
        ),
    ];
    for (name, shading) in [
        ("flat", Shading::Flat),
        ("gouraud", Shading::Gouraud),
        ("toon", Shading::Toon { bands: 4 }),
    ] {
        let mut s = sphere_and_planes();
        for m in &mut s.materials {
            m.shading = shading;
        }
        cases.push((name.into(), s));
    }
    let mut over = sphere_and_planes();
    over.wireframe = Some(Wireframe {
        width: 1.5,
        color: Vec3::new(1.0, 1.0, 0.2),
        alone: false,
    });
    cases.push(("wireframe_over".into(), over));
    for (name, scene) in &cases {
        for mode in [Mode::Merged, Mode::PerTriangle] {
            let s = with_samples(scene, 4, mode);
            common::check_with(
                &mut gpu,
                &format!("aa_{name}_4_{mode:?}"),
                &s,
                160,
                90,
                Bounds::USUAL,
            );
        }
    }
    let s = with_samples(&Scene::default_scene(), 16, Mode::Merged);
    common::check_with(&mut gpu, "aa_default_16", &s, 160, 90, Bounds::USUAL);
}

/// The Stanford bunny at 4 samples, if the shared meshes are present.
#[test]
fn bunny_matches_the_reference_at_4_samples() {
    let Some(path) = common::shared_mesh("stanford_bunny/stanford-bunny.obj") else {
        return;
    };
    let (scene, _) = Scene::from_obj(&path, 16.0 / 9.0).unwrap();
    let scene = with_samples(&scene, 4, Mode::Merged);
    common::check_with(
        &mut common::gpu(),
        "aa_bunny_4",
        &scene,
        320,
        180,
        Bounds::USUAL,
    );
}

/// Whether sample `s` of pixel (x, y) lies in the half-open rectangle [x0, x1) x [y0, y1)
/// (sub-pixel units): what the top-left rule gives an axis-aligned rectangle, whose left and
/// top edges are in and right and bottom edges out.
fn in_rect(n: u32, s: usize, x: u32, y: u32, r: [i64; 4]) -> bool {
    let p = sample_positions(n).unwrap()[s];
    let (sx, sy) = (
        256 * x as i64 + 16 * p[0] as i64,
        256 * y as i64 + 16 * p[1] as i64,
    );
    r[0] <= sx && sx < r[2] && r[1] <= sy && sy < r[3]
}

/// A screen-facing rectangle with corners at sub-pixel positions `r` = (x0, y0, x1, y1),
/// split along a diagonal, in `material`, on a [`Screen`] of `w` x `h`.  Returns the scene
/// and the two triangles' vertex lists.
fn rectangle(scr: &Screen, r: [i64; 4], diagonal: bool, reversed: bool) -> Mesh {
    let px = |v: i64| v as f64 / 256.0;
    let corners = [(r[0], r[1]), (r[2], r[1]), (r[2], r[3]), (r[0], r[3])];
    let pts: Vec<(f64, f64)> = corners.iter().map(|&(x, y)| (px(x), px(y))).collect();
    let d = diagonal as u32;
    let mut tris = vec![[d, d + 1, (d + 2) % 4], [d, (d + 2) % 4, (d + 3) % 4]];
    if reversed {
        for t in &mut tris {
            t.swap(1, 2);
        }
    }
    let mesh = scr.mesh(&pts, &tris, 0.0);
    for (k, &(x, y)) in corners.iter().enumerate() {
        assert_eq!(
            scr.snapped(mesh.positions[k]),
            (x as i32, y as i32),
            "corner {k} placed exactly"
        );
    }
    mesh
}

/// Coverage per sample (1 where a triangle shows) of a frame.
fn mask(f: &Frame) -> Vec<u32> {
    f.triangle
        .iter()
        .map(|&t| (t != NO_TRIANGLE) as u32)
        .collect()
}

/// Samples exactly on a rectangle's edges: those on the left and top edges are covered, those
/// on the right and bottom edges are not, on both backends; the two triangles of the split
/// cover every sample inside exactly once (rendered apart, then together), along either
/// diagonal and in either winding.
#[test]
fn samples_on_edges_follow_the_top_left_rule_and_shared_edges_cover_each_sample_once() {
    let mut gpu = common::gpu();
    let (w, h) = (8, 6);
    let scr = Screen::new(w, h);
    // 4 samples: (6, 2)/16 is the first; the left edge at x = 2 + 6/16 px and the right one at
    // 5 + 6/16 px run through that sample's column, the top edge at y = 1 + 2/16 px through its
    // row, the bottom one at 4 + 2/16 px through it again.  16 samples: (9, 9)/16 likewise.
    let rects = [
        (4, [2 * 256 + 96, 256 + 32, 5 * 256 + 96, 4 * 256 + 32]),
        (16, [256 + 144, 144, 6 * 256 + 144, 4 * 256 + 144]),
    ];
    let material = two_sided(Material::matte(Vec3::new(0.7, 0.6, 0.3)));
    let mut checked = 0;
    for (n, r) in rects {
        let expect: Vec<u32> = (0..h)
            .flat_map(|y| {
                (0..w)
                    .flat_map(move |x| (0..n as usize).map(move |s| in_rect(n, s, x, y, r) as u32))
            })
            .collect();
        assert!(expect.iter().sum::<u32>() > 0);
        for diagonal in [false, true] {
            for reversed in [false, true] {
                let mesh = rectangle(&scr, r, diagonal, reversed);
                let whole = with_samples(
                    &scr.scene_with(mesh.clone(), material.clone()),
                    n,
                    Mode::Merged,
                );
                let name = format!("aa_rect_{n}_{diagonal}_{reversed}");
                let both = common::check_with(&mut gpu, &name, &whole, w, h, Bounds::EXACT_IDS);
                assert_eq!(mask(&both.got), expect, "{name}: GPU coverage per sample");
                assert_eq!(
                    mask(&both.want),
                    expect,
                    "{name}: reference coverage per sample"
                );
                // Each triangle alone: the counts add up to one inside, zero outside.
                let mut count = vec![0u32; expect.len()];
                for t in 0..2 {
                    let mut part = mesh.clone();
                    part.triangles = vec![mesh.triangles[t]];
                    let scene =
                        with_samples(&scr.scene_with(part, material.clone()), n, Mode::Merged);
                    let f = common::check_with(
                        &mut gpu,
                        &format!("{name}_part{t}"),
                        &scene,
                        w,
                        h,
                        Bounds::EXACT_IDS,
                    )
                    .got;
                    for (c, m) in count.iter_mut().zip(mask(&f)) {
                        *c += m;
                    }
                }
                assert_eq!(
                    count, expect,
                    "{name}: the shared diagonal covers a sample twice or never"
                );
                checked += 1;
            }
        }
    }
    common::say(&format!("top-left rule and shared edges: {checked} rectangles at 4 and 16 samples, every sample as expected"));
}

/// A head-on rectangle of one unlit colour: the number of covered samples of each pixel is
/// known exactly from the sample positions, and so is its resolved colour.
#[test]
fn head_on_rectangle_has_the_exact_coverage_and_colour_of_each_pixel() {
    let mut gpu = common::gpu();
    let (w, h) = (12, 9);
    let scr = Screen::new(w, h);
    let r = [2 * 256 + 100, 256 + 200, 9 * 256 + 37, 6 * 256 + 3];
    let colour = Vec3::new(0.9, 0.5, 0.1);
    let background = Vec4::new(0.1, 0.2, 0.4, 1.0);
    for &n in &SAMPLE_COUNTS {
        let mut s = with_samples(
            &scr.scene_with(
                rectangle(&scr, r, false, false),
                two_sided(Material::new("unlit", colour, Vec3::ZERO, Vec3::ZERO, 1.0)),
            ),
            n,
            Mode::Merged,
        );
        s.lights.clear();
        s.ambient = Vec3::ONE;
        s.background = background;
        let both = common::check_with(
            &mut gpu,
            &format!("aa_coverage_{n}"),
            &s,
            w,
            h,
            Bounds::EXACT_IDS,
        );
        for y in 0..h {
            for x in 0..w {
                let k = (0..n as usize).filter(|&s| in_rect(n, s, x, y, r)).count() as f64;
                let f = k / n as f64;
                let want = [0, 1, 2].map(|c| {
                    fiatlux::raster::to_unorm8(
                        f * colour[c] as f64 + (1.0 - f) * background[c] as f64,
                    )
                });
                let i = (y * w + x) as usize * n as usize;
                let got = both.got.triangle[i..i + n as usize]
                    .iter()
                    .filter(|&&t| t != NO_TRIANGLE)
                    .count();
                assert_eq!(
                    got as f64, k,
                    "{n} samples, pixel ({x}, {y}): covered samples"
                );
                for frame in [&both.got, &both.want] {
                    let p = frame.color.get_pixel(x, y).0;
                    for c in 0..3 {
                        assert!(
                            p[c].abs_diff(want[c]) <= 1,
                            "{n} samples, pixel ({x}, {y}): {p:?} vs {want:?}"
                        );
                    }
                }
            }
        }
    }
}

/// Pixels whose samples all show one triangle are shaded at the centre, as with one sample:
/// where the one-sample frame shows that triangle too, the colours are identical.
#[test]
fn interior_pixels_are_shaded_as_with_one_sample() {
    let mut gpu = common::gpu();
    let scene = sphere_and_planes();
    let (w, h) = (160, 120);
    let one = gpu.render(&scene, w, h).unwrap();
    for n in [4, 16] {
        let many = gpu
            .render(&with_samples(&scene, n, Mode::Merged), w, h)
            .unwrap();
        let (mut interior, mut same) = (0, 0);
        for p in 0..(w * h) as usize {
            let ids = &many.triangle[p * n as usize..(p + 1) * n as usize];
            if ids[0] != NO_TRIANGLE
                && ids.iter().all(|&t| t == ids[0])
                && one.triangle[p] == ids[0]
            {
                interior += 1;
                let (x, y) = (p as u32 % w, p as u32 / w);
                same += (one.color.get_pixel(x, y) == many.color.get_pixel(x, y)) as u32;
            }
        }
        assert!(interior > 3000, "{interior} interior pixels");
        assert_eq!(
            same, interior,
            "{n} samples: interior pixels shaded unlike one sample"
        );
    }
}

/// Bands change no colour and no sample's triangle (depth bits may differ: each band's planes
/// are anchored in it), two renders are identical, and so is the general variant's frame.
#[test]
fn banded_frames_and_repeated_frames_are_identical() {
    let mut gpu = common::gpu();
    let scene = with_samples(&sphere_and_planes(), 8, Mode::Merged);
    let whole = gpu.render(&scene, 160, 120).unwrap();
    assert!(whole.identical(&gpu.render(&scene, 160, 120).unwrap()));
    gpu.set_band_rows(Some(32));
    let banded = gpu.render(&scene, 160, 120).unwrap();
    assert_eq!(
        whole.differing_pixels(&banded),
        0,
        "bands changed the frame"
    );
    let colour = gpu.render_with(&scene, 160, 120, Outputs::COLOR).unwrap();
    assert_eq!(colour.color, whole.color);
    // The general variant (every specialization constant on) gives the same frame, at 8
    // samples and at 1.
    gpu.set_band_rows(None);
    let mut skips = gpu.skips();
    skips.specialization = false;
    for n in [8, 1] {
        let scene = with_samples(&sphere_and_planes(), n, Mode::Merged);
        gpu.set_skips(fiatlux::gpu::Skips::DEFAULT);
        let special = gpu.render(&scene, 160, 120).unwrap();
        gpu.set_skips(skips);
        let general = gpu.render(&scene, 160, 120).unwrap();
        assert_eq!(
            special.differing_pixels(&general),
            0,
            "{n} samples: the general variant differs"
        );
    }
}

/// A count not offered, or a multi-sampled frame that would need chunks, is a clear error.
#[test]
fn unsupported_sample_counts_and_chunked_frames_are_refused() {
    let mut gpu = common::gpu();
    let scene = with_samples(&Scene::default_scene(), 3, Mode::Merged);
    for e in [
        Reference::new(&scene, 32, 24).err().unwrap().to_string(),
        gpu.render(&scene, 32, 24).err().unwrap().to_string(),
    ] {
        assert!(
            e.contains("3 samples per pixel is not offered: use one of 1, 2, 4, 8, 16"),
            "{e}"
        );
        assert!(!e.contains('\n'));
    }
    let mut s = lit(Camera::default());
    let m = s.add_material(Material::plastic(Vec3::ONE));
    s.add_object(procedural::torus(1.3, 0.5, 256, 160), Mat4::IDENTITY, m);
    gpu.set_max_chunk_triangles(Some(32_768));
    let e = gpu
        .render(&with_samples(&s, 4, Mode::Merged), 64, 48)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("one chunk"), "{e}");
    assert!(
        gpu.render(&s, 64, 48).is_ok(),
        "one sample streams through chunks"
    );
}

/// 16 samples at 3840 x 2160: the depth buffer (1 GiB) does not fit one binding, so the frame
/// renders in bands; on a device that cannot hold even one band it is refused before any
/// allocation.
#[test]
fn sixteen_samples_at_4k_render_in_bands() {
    let mut gpu = common::gpu();
    let mut s = lit(Camera::default());
    let m = s.add_material(Material::plastic(Vec3::new(0.9, 0.2, 0.1)));
    s.add_object(procedural::icosphere(0.6, 3), Mat4::IDENTITY, m);
    let s = with_samples(&s, 16, Mode::Merged);
    let f = gpu.render_with(&s, 3840, 2160, Outputs::COLOR).unwrap();
    assert_eq!(f.color.dimensions(), (3840, 2160));
    assert!(f.stats.pixels_shaded > 100_000);
    let before = gpu.device_allocations();
    gpu.set_memory_budget(Some(64 << 20));
    let e = gpu
        .render_with(&s, 3840, 2160, Outputs::COLOR)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("MiB"), "{e}");
    assert_eq!(gpu.device_allocations(), before, "refused after allocating");
}

/// Stress cases at 16 samples against the reference: a floor crossing the near plane, a
/// triangle far beyond the guard band, 20 000 triangles of a few sub-pixel samples each; a
/// non-finite vertex is refused by both backends with a clear error.
#[test]
fn clipped_huge_tiny_and_non_finite_triangles_at_16_samples() {
    let mut gpu = common::gpu();
    let material = two_sided(Material::plastic(Vec3::new(0.8, 0.8, 0.2)));
    let one = |p: [Vec3; 3]| {
        let mut s = lit(Camera::default());
        let m = s.add_material(material.clone());
        s.add_object(
            Mesh::from_triangles(p.to_vec(), vec![[0, 1, 2]]).unwrap(),
            Mat4::IDENTITY,
            m,
        );
        s
    };
    let near = one([
        Vec3::new(-3.0, -1.0, 0.0),
        Vec3::new(3.0, -1.0, 0.0),
        Vec3::new(0.0, -1.0, 12.0),
    ]);
    let huge = one([
        Vec3::new(-1e4, -1e4, -1.0),
        Vec3::new(1e4, -1e4, -1.0),
        Vec3::new(0.0, 1e4, -1.0),
    ]);
    let mut tiny = lit(Camera::default());
    let m = tiny.add_material(material.clone());
    tiny.add_object(
        procedural::triangle_soup(20_000, 7, 3.0, 0.01),
        Mat4::IDENTITY,
        m,
    );
    let mut broken = sphere_and_planes();
    let mut mesh = (*broken.objects[0].mesh).clone();
    mesh.positions[5] = Vec3::new(f32::NAN, 0.0, 0.0);
    mesh.positions[9] = Vec3::new(0.0, f32::INFINITY, 0.0);
    broken.objects[0].mesh = std::sync::Arc::new(mesh);
    let broken = with_samples(&broken, 16, Mode::Merged);
    let e = gpu.render(&broken, 160, 120).err().unwrap().to_string();
    assert!(e.contains("non-finite"), "{e}");
    assert!(Reference::new(&broken, 160, 120).is_err());
    for (name, scene) in [("near", near), ("huge", huge), ("tiny", tiny)] {
        let s = with_samples(&scene, 16, Mode::Merged);
        let both = common::check_with(
            &mut gpu,
            &format!("aa_stress_{name}"),
            &s,
            160,
            120,
            Bounds::USUAL,
        );
        assert!(both.got.covered_pixels() > 0, "{name}");
    }
}
