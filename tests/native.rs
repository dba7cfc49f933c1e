//! The native backend (the device's own graphics pipeline) against the compute path, with the
//! validation layer on: coverage must agree pixel by pixel, except where a vertex snaps to a
//! different sub-pixel step because Vulkan's viewport transform rounds differently in f32 from
//! the contract's formula (src/raster.rs, step 4); every such pixel is re-derived here.

mod common;

use fiatlux::abi::NO_TRIANGLE;
use fiatlux::gpu::native::NativeRenderer;
use fiatlux::gpu::GpuRenderer;
use fiatlux::scene::{presets, procedural, Camera, Light, Material, Scene};
use fiatlux::{Frame, Outputs};
use glam::{Mat4, Vec3};

fn renderers() -> (NativeRenderer, GpuRenderer) {
    let ctx = common::context();
    let native = NativeRenderer::with_context(ctx.clone()).expect("native renderer");
    let gpu = GpuRenderer::with_context(ctx).expect("GPU renderer");
    (native, gpu)
}

/// Snapped sub-pixel vertex of object-space point `p` under clip matrix `m`, in three ways:
/// the contract's `roundEven((x/w + 1) * W*128)`; Vulkan's viewport transform
/// `x_f = (W/2) x/w + W/2` followed by `roundEven(256 x_f)`; and the same as Mesa's draw
/// module evaluates it on lavapipe, with `x * (1/w)` for the divide (llvmpipe's half-pixel
/// offset, `roundEven(256 (x_f - 1/2)) + 128`, is exact and changes nothing).  The three agree
/// except when a value lies within an f32 rounding error of a half sub-pixel step.
fn snaps(m: &Mat4, p: Vec3, w: u32, h: u32) -> [[i64; 2]; 3] {
    let m = m.to_cols_array_2d();
    let c: Vec<f32> = (0..4)
        .map(|k| ((m[0][k] * p.x + m[1][k] * p.y) + m[2][k] * p.z) + m[3][k])
        .collect();
    let (x, y) = (c[0] / c[3], c[1] / c[3]);
    let r = 1.0 / c[3];
    let (fw, fh) = (w as f32, h as f32);
    let viewport = |ndc: f32, size: f32| (ndc * (size * 0.5) + size * 0.5) * 256.0;
    [
        [
            ((x + 1.0) * (fw * 128.0)).round_ties_even() as i64,
            ((y + 1.0) * (fh * 128.0)).round_ties_even() as i64,
        ],
        [
            viewport(x, fw).round_ties_even() as i64,
            viewport(y, fh).round_ties_even() as i64,
        ],
        [
            viewport(c[0] * r, fw).round_ties_even() as i64,
            viewport(c[1] * r, fh).round_ties_even() as i64,
        ],
    ]
}

/// Whether snapped triangle `v` covers the centre of pixel (x, y), by the top-left rule.
fn covers(v: [[i64; 2]; 3], x: u32, y: u32) -> bool {
    let e = |a: [i64; 2], b: [i64; 2], p: [i64; 2]| {
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
    };
    let mut v = v;
    let area = e(v[0], v[1], v[2]);
    if area == 0 {
        return false;
    }
    if area < 0 {
        v.swap(1, 2); // interior on the positive side of every edge
    }
    let p = [256 * x as i64 + 128, 256 * y as i64 + 128];
    (0..3).all(|i| {
        let (a, b) = (v[i], v[(i + 1) % 3]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let f = e(a, b, p);
        // With the interior positive (y down): a top edge runs in +x, a left edge in -y.
        f > 0 || (f == 0 && (dy < 0 || (dy == 0 && dx > 0)))
    })
}

/// Compares coverage; every pixel covered by one renderer and not the other must be explained
/// by snapping: the triangle involved covers it as snapped by the contract exactly when the
/// compute path shows it there, and as snapped by one of the viewport-transform variants
/// exactly when native does.  Returns (differing pixels, covered pixels).
fn check_coverage(scene: &Scene, w: u32, h: u32, native: &Frame, gpu: &Frame) -> (usize, usize) {
    // Triangle id -> (object, triangle within it).
    let mut owner = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        owner.extend((0..o.mesh.triangles.len()).map(|t| (i, t)));
    }
    let mut differ = 0;
    for (i, (&n, &g)) in native.triangle.iter().zip(&gpu.triangle).enumerate() {
        if (n == NO_TRIANGLE) == (g == NO_TRIANGLE) {
            continue;
        }
        differ += 1;
        let (x, y) = (i as u32 % w, i as u32 / w);
        let t = if n != NO_TRIANGLE { n } else { g };
        let (object, k) = owner[t as usize];
        let o = &scene.objects[object];
        let m = fiatlux::raster::object_clip_matrix(scene, object, w, h);
        let all = o.mesh.triangles[k].map(|v| snaps(&m, o.mesh.positions[v as usize], w, h));
        let by = |way: usize| covers(all.map(|s| s[way]), x, y);
        let (by_contract, by_viewport) = (by(0), [by(1), by(2)]);
        assert!(
            by_contract == (g == t) && by_viewport.contains(&(n == t)),
            "pixel ({x}, {y}): native {n:#x}, compute {g:#x}; triangle {t} covers it by the \
             contract's snapping: {by_contract}, by the viewport transform's (x/w, x*(1/w)): \
             {by_viewport:?}"
        );
    }
    (differ, gpu.covered_pixels())
}

/// Largest and mean colour difference (1/255 steps) where both show the same triangle.
fn colour_difference(native: &Frame, gpu: &Frame) -> (u8, f64) {
    let (mut max, mut sum, mut n) = (0u8, 0f64, 0u64);
    for (i, (a, b)) in native.color.pixels().zip(gpu.color.pixels()).enumerate() {
        if native.triangle[i] != gpu.triangle[i] || gpu.triangle[i] == NO_TRIANGLE {
            continue;
        }
        for c in 0..3 {
            let d = a[c].abs_diff(b[c]);
            max = max.max(d);
            sum += d as f64;
        }
        n += 3;
    }
    (max, sum / n.max(1) as f64)
}

fn run(name: &str, scene: &Scene, w: u32, h: u32) {
    // The native baseline draws no shadows: compare the compute path without them.
    let mut scene = scene.clone();
    scene.shadows.set_all(scene.lights.len(), false);
    let scene = &scene;
    let (mut native, mut gpu) = renderers();
    let n = native.render(scene, w, h).expect("native render");
    let g = gpu.render(scene, w, h).expect("GPU render");
    let (differ, covered) = check_coverage(scene, w, h, &n, &g);
    let same_id = n
        .triangle
        .iter()
        .zip(&g.triangle)
        .filter(|(a, b)| a == b && **b != NO_TRIANGLE)
        .count();
    let (max, mean) = colour_difference(&n, &g);
    eprintln!(
        "{name} {w}x{h}: {covered} px covered, coverage differs at {differ} px (each explained \
         by snapping), same triangle at {same_id} px, colour max {max}/255 mean {mean:.3}/255, \
         native frame {:?} ms",
        n.stats.gpu_ms
    );
    assert!(covered > 0, "{name}: nothing drawn");
    // Visibility may differ only at near-ties of depth (the two interpolate depth differently);
    // on these scenes they are a handful of pixels on silhouettes and intersections.
    assert!(
        same_id as f64 >= 0.995 * covered as f64,
        "{name}: only {same_id} of {covered} pixels show the same triangle"
    );
    // Both evaluate lighting.glsl in f32 from interpolated attributes; the interpolation
    // differs (planes fitted by setup.comp vs lavapipe's), a few steps at highlights.
    assert!(
        max <= 16 && mean < 0.5,
        "{name}: colour differs by up to {max}/255, mean {mean}"
    );
    // The colour-only frames: native's plain pass (no id attachment) draws the same image as
    // its ids pass, and neither renderer returns the buffers it was not asked for.
    let plain = native
        .render_with(scene, w, h, Outputs::COLOR)
        .expect("native plain pass");
    assert_eq!(
        plain.colour_differences(&n, 0),
        0,
        "{name}: the plain pass's colour differs from the ids pass's"
    );
    let colour = gpu
        .render_with(scene, w, h, Outputs::COLOR)
        .expect("GPU colour only");
    assert_eq!(
        colour.color.as_raw(),
        g.color.as_raw(),
        "{name}: colour-only frame differs"
    );
    for f in [&plain, &colour] {
        assert!(
            f.depth.is_empty() && f.triangle.is_empty(),
            "{name}: unasked buffers"
        );
    }
    // A frame rendered into an earlier one's buffers is the same as a fresh one.
    let mut reused = colour;
    gpu.render_into(scene, w, h, Outputs::ALL, &mut reused)
        .expect("GPU render into a frame");
    assert!(
        reused.identical(&g),
        "{name}: the frame rendered into differs"
    );
    let depth_only = Outputs {
        depth: true,
        triangle: false,
    };
    let d = gpu
        .render_with(scene, w, h, depth_only)
        .expect("GPU depth only");
    assert!(d.triangle.is_empty(), "{name}: ids returned unasked");
    assert!(
        d.depth.len() == g.depth.len()
            && d.depth
                .iter()
                .zip(&g.depth)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
        "{name}: the depth-only frame's depth differs"
    );
}

#[test]
fn default_scene_matches_the_compute_path() {
    run("default_scene", &Scene::default_scene(), 320, 180);
}

/// One-sided faces seen from behind are culled by both; two-sided ones are lit from the side
/// the viewer sees (gl_FrontFacing in native.frag), in both winding orders on screen.
#[test]
fn faces_seen_from_behind_cull_and_light_alike() {
    let mut s = Scene::new(Camera::default());
    s.lights.push(Light::point(
        Vec3::new(2.0, 3.0, 4.0),
        Vec3::ONE,
        Vec3::new(1.0, 0.0, 0.02),
    ));
    let one = s.add_material(Material::plastic(Vec3::new(0.8, 0.3, 0.2)));
    let two = s.add_material(Material {
        two_sided: true,
        ..Material::plastic(Vec3::new(0.2, 0.6, 0.9))
    });
    // plane() faces +y; rotated by +-90 degrees about x it faces the camera (+z) or away.
    let toward = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
    let away = Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let at = |x: f32, y: f32| Mat4::from_translation(Vec3::new(x, y, 0.0));
    s.add_object(procedural::plane(1.5, 1.5, 3), at(-1.0, 0.9) * toward, one);
    s.add_object(procedural::plane(1.5, 1.5, 3), at(1.0, 0.9) * away, one); // culled
    s.add_object(procedural::plane(1.5, 1.5, 3), at(-1.0, -0.9) * toward, two);
    s.add_object(procedural::plane(1.5, 1.5, 3), at(1.0, -0.9) * away, two);
    // A closed one-sided sphere cut by nothing, and a two-sided torus seen through its hole.
    s.add_object(
        procedural::uv_sphere(0.5, 24, 12),
        Mat4::from_translation(Vec3::new(0.0, 0.0, 0.5)),
        one,
    );
    s.add_object(
        procedural::torus(0.6, 0.2, 24, 12),
        Mat4::from_translation(Vec3::new(0.0, 0.0, -1.0)) * Mat4::from_rotation_x(0.4),
        two,
    );
    run("faces_seen_from_behind", &s, 256, 192);
}

#[test]
fn dense_mesh_at_an_odd_resolution() {
    let mut s = Scene::new(Camera::default());
    s.lights.push(Light::point(
        Vec3::new(-3.0, 2.0, 5.0),
        Vec3::splat(0.9),
        Vec3::new(1.0, 0.0, 0.01),
    ));
    let m = s.add_material(Material::metal(Vec3::new(1.0, 0.8, 0.4)));
    s.add_object(procedural::icosphere(1.8, 5), Mat4::from_rotation_y(0.3), m);
    run("dense_icosphere", &s, 333, 211);
}

/// The Stanford bunny at 1920x1080 (skipped without the shared meshes): one pixel differs,
/// where a vertex's y lands exactly half-way between two sub-pixel steps under the viewport
/// transform (ties to even) but not under the contract's formula.
#[test]
fn stanford_bunny_full_hd() {
    let Some(path) = common::shared_mesh("stanford_bunny/stanford-bunny.obj") else {
        return;
    };
    let (scene, _) = Scene::from_obj(&path, 16.0 / 9.0).expect("bunny");
    run("stanford_bunny", &scene, 1920, 1080);
}

/// The benchmark's procedural scenes at their size: 100,000 two-sided triangles facing every
/// way, and 64 spheres.
#[test]
fn benchmark_scenes() {
    let (w, h) = (1280, 720);
    let aspect = w as f32 / h as f32;
    for (name, scene) in [
        ("sphere-grid", presets::sphere_grid(aspect)),
        ("triangle-soup", presets::triangle_soup(aspect)),
    ] {
        run(name, &scene, w, h);
    }
}

/// Pixels whose 3x3 neighbourhood in a multi-sampled reference frame mixes covered and
/// uncovered samples: the silhouette of a scene of one convex object.
fn silhouette_pixels(frame: &Frame, w: u32, h: u32) -> Vec<bool> {
    let n = frame.samples as usize;
    let mixed: Vec<bool> = frame
        .triangle
        .chunks(n)
        .map(|s| s.contains(&NO_TRIANGLE) && s.iter().any(|&t| t != NO_TRIANGLE))
        .collect();
    let (w, h) = (w as i64, h as i64);
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (u, v) = (x + dx, y + dy);
                    (0..w).contains(&u) && (0..h).contains(&v) && mixed[(v * w + u) as usize]
                })
            })
        })
        .collect()
}

/// Native 4x MSAA (where the device renders 4 samples; lavapipe does) on a sphere: the
/// resolved colour differs from the 1x frame only at the silhouette (interior pixels within
/// 2/255: both shade once per pixel at its centre there), it does differ there, and it agrees
/// with the CPU reference's 4x resolve; per-sample shading renders too.  A count the device
/// does not render is a one-line error naming those it does, and so are buffers beyond the
/// colour of a multi-sampled frame.
#[test]
fn multisampled_colour_differs_only_at_silhouettes() {
    let ctx = common::context();
    let mut native = NativeRenderer::with_context(ctx).expect("native renderer");
    let counts = native.sample_counts();
    assert!(counts.contains(&1), "{counts:?}");
    let mut s = Scene::new(Camera::default());
    s.lights.push(Light::point(
        Vec3::new(-3.0, 2.0, 5.0),
        Vec3::splat(0.9),
        Vec3::new(1.0, 0.0, 0.01),
    ));
    let m = s.add_material(Material::plastic(Vec3::new(0.8, 0.3, 0.2)));
    s.add_object(procedural::uv_sphere(1.4, 48, 24), Mat4::IDENTITY, m);
    let (w, h) = (160, 120);
    let one = native
        .render_with(&s, w, h, Outputs::COLOR)
        .expect("native 1x");
    let unsupported = fiatlux::raster::SAMPLE_COUNTS
        .into_iter()
        .filter(|n| !counts.contains(n));
    for n in unsupported {
        s.antialias.samples = n;
        let e = native
            .render_with(&s, w, h, Outputs::COLOR)
            .expect_err("a count the device does not render")
            .to_string();
        eprintln!("{n} samples: {e}");
        assert!(!e.contains('\n') && e.contains(&n.to_string()), "{e}");
        for c in &counts {
            assert!(e.contains(&c.to_string()), "{e} does not name {c}");
        }
    }
    if !counts.contains(&4) {
        eprintln!("the device does not render 4 samples: {counts:?}");
        return;
    }
    s.antialias.samples = 4;
    let e = native.render(&s, w, h).expect_err("ids of a 4x frame");
    assert!(e.to_string().contains("colour only"), "{e}");
    let four = native
        .render_with(&s, w, h, Outputs::COLOR)
        .expect("native 4x");
    let reference = fiatlux::reference::render(&s, w, h).expect("reference 4x");
    let edge = silhouette_pixels(&reference, w, h);
    let compare = |name: &str, frame: &Frame| {
        let (mut interior_max, mut edge_changed, mut ref_sum, mut ref_max) = (0u8, 0, 0u64, 0u8);
        let pixels = frame.color.pixels().zip(one.color.pixels());
        for (i, ((p, q), r)) in pixels.zip(reference.color.pixels()).enumerate() {
            let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
            if edge[i] {
                edge_changed += (d > 2) as usize;
            } else {
                interior_max = interior_max.max(d);
            }
            for c in 0..3 {
                ref_sum += p[c].abs_diff(r[c]) as u64;
                ref_max = ref_max.max(p[c].abs_diff(r[c]));
            }
        }
        let ref_mean = ref_sum as f64 / (3 * w * h) as f64;
        eprintln!(
            "native {name} {w}x{h}: interior max {interior_max}/255 from 1x, {edge_changed} \
             silhouette px changed; against the reference's 4x: max {ref_max}/255 mean \
             {ref_mean:.3}/255; frame {:?} ms",
            frame.stats.gpu_ms
        );
        assert!(
            interior_max <= 2,
            "{name}: interior differs by {interior_max}/255"
        );
        assert!(
            edge_changed > 50,
            "{name}: only {edge_changed} silhouette px changed"
        );
        assert!(
            ref_mean < 1.0,
            "{name}: mean {ref_mean}/255 from the reference"
        );
    };
    compare("4x", &four);
    if native.sample_shading() {
        s.antialias.per_sample = true;
        let each = native
            .render_with(&s, w, h, Outputs::COLOR)
            .expect("native 4x per sample");
        compare("4x per sample", &each);
        // lavapipe runs the shader per sample but interpolates native.frag's undecorated
        // inputs at the pixel centre, which gives per-pixel shading's image (docs/notes.md).
        let differ = each.colour_differences(&four, 0);
        eprintln!("native 4x per sample against per pixel: {differ} px differ");
        s.antialias.per_sample = false;
    }
    // The default scene (both pipelines, several objects): close to the reference's 4x.
    let mut d = Scene::default_scene();
    d.antialias.samples = 4;
    // The native baseline draws no shadows: the reference renders without them too.
    d.shadows.set_all(d.lights.len(), false);
    let native_4x = native
        .render_with(&d, w, h, Outputs::COLOR)
        .expect("native 4x default scene");
    let want = fiatlux::reference::render(&d, w, h).expect("reference 4x default scene");
    let sum: u64 = native_4x
        .color
        .as_raw()
        .iter()
        .zip(want.color.as_raw())
        .map(|(a, b)| a.abs_diff(*b) as u64)
        .sum();
    let mean = sum as f64 / (4 * w * h) as f64;
    eprintln!("native 4x default scene: mean {mean:.3}/255 from the reference's 4x");
    assert!(
        mean < 1.0,
        "default scene: mean {mean}/255 from the reference"
    );
    // Back to one sample: the same image as before.
    s.antialias.samples = 1;
    let again = native
        .render_with(&s, w, h, Outputs::COLOR)
        .expect("native 1x again");
    assert_eq!(again.color.as_raw(), one.color.as_raw());
}
