//! Outputs beside colour (depth, normals, triangle, object and material ids) and several views
//! in one run: files read back equal the frame's buffers, ids map to the scene's objects, and
//! orbit views equal separate renders of the same cameras.

#[path = "support/binary.rs"]
mod binary;
#[path = "support/common.rs"]
mod common;

use binary::{exits_with, render_options, succeeds};
use fiatlux::abi::NO_TRIANGLE;
use fiatlux::aov::{self, Aov, Format, TriangleMap};
use fiatlux::scene::views;
use fiatlux::scene::{procedural, Camera, Light, Material, Scene};
use fiatlux::Frame;
use glam::{Mat4, Vec3};
use std::path::{Path, PathBuf};

const W: u32 = 96;
const H: u32 = 64;

fn tmp(name: &str) -> PathBuf {
    binary::tmp("outputs", name)
}

/// A parsed `.npy` file: dtype, shape and the raw little-endian data.
struct Npy {
    descr: String,
    shape: Vec<usize>,
    data: Vec<u8>,
}

/// A small `.npy` reader (format 1.0, C order only), independent of the writer.
fn read_npy(path: &Path) -> Npy {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY", "magic");
    assert_eq!(&bytes[6..8], [1, 0], "version 1.0");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let start = 10 + len;
    assert_eq!(start % 64, 0, "data aligned to 64 bytes");
    let header = std::str::from_utf8(&bytes[10..start]).unwrap();
    assert!(header.ends_with('\n'));
    let field = |key: &str| {
        let at = header.find(&format!("'{key}': ")).unwrap() + key.len() + 4;
        &header[at..]
    };
    assert!(field("fortran_order").starts_with("False"));
    let descr = field("descr");
    let descr = descr[1..descr[1..].find('\'').unwrap() + 1].to_string();
    let shape = field("shape");
    let shape = &shape[1..shape.find(')').unwrap()];
    let shape: Vec<usize> = shape
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect();
    Npy {
        descr,
        shape,
        data: bytes[start..].to_vec(),
    }
}

impl Npy {
    /// The data as 4-byte little-endian values of the dtype `descr`.
    fn words<T>(&self, descr: &str, from_le_bytes: fn([u8; 4]) -> T) -> Vec<T> {
        assert_eq!(self.descr, descr);
        self.data
            .chunks_exact(4)
            .map(|b| from_le_bytes(b.try_into().unwrap()))
            .collect()
    }

    fn u32s(&self) -> Vec<u32> {
        self.words("<u4", u32::from_le_bytes)
    }

    fn f32s(&self) -> Vec<f32> {
        self.words("<f4", f32::from_le_bytes)
    }
}

/// An RGBA8 id PNG back to u32s.
fn read_id_png(path: &Path) -> Vec<u32> {
    let img = image::open(path).unwrap();
    let img = img.as_rgba8().expect("RGBA8");
    assert_eq!(img.dimensions(), (W, H));
    img.pixels().map(|p| u32::from_le_bytes(p.0)).collect()
}

/// Four objects apart from each other, two materials, with known triangle counts.
fn scene() -> Scene {
    let mut s = Scene::new(Camera {
        eye: Vec3::new(0.0, 1.0, 6.0),
        target: Vec3::ZERO,
        ..Camera::default()
    });
    let red = s.add_material(Material::plastic(Vec3::new(0.9, 0.1, 0.1)));
    let blue = s.add_material(Material::matte(Vec3::new(0.1, 0.2, 0.9)));
    s.add_object(
        procedural::uv_sphere(0.7, 24, 12),
        Mat4::from_translation(Vec3::new(-1.6, 0.6, 0.0)),
        blue,
    );
    s.add_object(
        procedural::cube(1.0),
        Mat4::from_translation(Vec3::new(1.6, 0.6, 0.0)) * Mat4::from_rotation_y(0.5),
        red,
    );
    s.add_object(
        procedural::torus(0.6, 0.2, 24, 12),
        Mat4::from_translation(Vec3::new(-1.2, -1.0, 0.5)) * Mat4::from_rotation_x(1.2),
        red,
    );
    s.add_object(
        procedural::icosphere(0.6, 2),
        Mat4::from_translation(Vec3::new(1.2, -1.0, 0.5)),
        blue,
    );
    s.lights.push(Light::point(
        Vec3::new(3.0, 4.0, 5.0),
        Vec3::ONE,
        Vec3::new(1.0, 0.0, 0.01),
    ));
    s
}

#[test]
fn triangle_ids_number_the_objects_in_order() {
    let s = scene();
    let map = TriangleMap::new(&s);
    let mut id = 0u32;
    for (o, object) in s.objects.iter().enumerate() {
        for t in 0..object.mesh.triangles.len() {
            assert_eq!(map.locate(id), Some((o, t)), "id {id}");
            id += 1;
        }
    }
    assert_eq!(id as usize, s.triangle_count());
    assert_eq!(map.locate(id), None);
    assert_eq!(map.locate(NO_TRIANGLE), None);

    // In a frame, each object's id covers the pixels of that object: its centre projects
    // onto it, and every pixel of it shows a triangle of its own range.
    let frame = fiatlux::reference::render(&s, W, H).unwrap();
    let objects = aov::object_ids(&s, &frame);
    let materials = aov::material_ids(&s, &frame);
    let clip = s.camera.projection(W as f32 / H as f32) * s.camera.view();
    for (o, object) in s.objects.iter().enumerate() {
        let c = clip * object.transform.w_axis;
        let (x, y) = (
            ((c.x / c.w * 0.5 + 0.5) * W as f32) as usize,
            ((c.y / c.w * 0.5 + 0.5) * H as f32) as usize,
        );
        let i = y * W as usize + x;
        // The torus has a hole at its centre: look at its ring instead.
        if o != 2 {
            assert_eq!(objects[i], o as u32, "object {o} at its centre ({x}, {y})");
        }
        let pixels = objects.iter().filter(|&&id| id == o as u32).count();
        assert!(pixels > 20, "object {o}: {pixels} pixels");
    }
    for i in 0..frame.triangle.len() {
        match map.locate(frame.triangle[i]) {
            None => {
                assert_eq!(frame.triangle[i], NO_TRIANGLE);
                assert_eq!((objects[i], materials[i]), (NO_TRIANGLE, NO_TRIANGLE));
            }
            Some((o, _)) => {
                assert_eq!(objects[i], o as u32);
                assert_eq!(materials[i], s.objects[o].material as u32);
            }
        }
    }
}

/// Writes every output of `frame` in both formats and checks that reading them back gives
/// the frame's buffers.
fn round_trip(name: &str, s: &Scene, frame: &Frame) {
    let visible = |i: usize| frame.triangle[i] != NO_TRIANGLE;
    let n = frame.triangle.len();
    let normals = aov::normals(s, frame).unwrap();
    let ids = [
        (Aov::Triangles, frame.triangle.clone()),
        (Aov::Objects, aov::object_ids(s, frame)),
        (Aov::Materials, aov::material_ids(s, frame)),
    ];
    for format in ["png", "npy"] {
        let path = |aov: Aov| tmp(&format!("{name}-{aov:?}.{format}"));
        for aov in Aov::ALL {
            aov::write(aov, s, frame, &path(aov)).unwrap();
        }
        match Format::from_path(&path(Aov::Depth)).unwrap() {
            Format::Npy => {
                let depth = read_npy(&path(Aov::Depth));
                assert_eq!(depth.shape, [H as usize, W as usize]);
                let bits: Vec<u32> = depth.f32s().iter().map(|d| d.to_bits()).collect();
                let want: Vec<u32> = frame.depth.iter().map(|d| d.to_bits()).collect();
                assert_eq!(bits, want, "{name}: depth bits");
                let got = read_npy(&path(Aov::Normals));
                assert_eq!(got.shape, [H as usize, W as usize, 3]);
                let flat: Vec<f32> = normals.iter().flatten().copied().collect();
                assert_eq!(got.f32s(), flat, "{name}: normals");
                for (aov, want) in &ids {
                    let got = read_npy(&path(*aov));
                    assert_eq!(got.shape, [H as usize, W as usize]);
                    assert_eq!(&got.u32s(), want, "{name}: {aov:?}");
                }
            }
            Format::Png => {
                let img = image::open(path(Aov::Depth)).unwrap();
                let depth = img.as_luma16().expect("16-bit grey").as_raw().clone();
                assert_eq!(depth, aov::depth_levels(&frame.depth));
                // 0 at the nearest visible depth, 65534 at the farthest, 65535 background,
                // in the order of the depths.
                let mut order: Vec<usize> = (0..n).filter(|&i| visible(i)).collect();
                order.sort_by(|&a, &b| frame.depth[a].total_cmp(&frame.depth[b]));
                assert_eq!(depth[order[0]], 0);
                assert_eq!(depth[*order.last().unwrap()], 65534);
                assert!(order.windows(2).all(|p| depth[p[0]] <= depth[p[1]]));
                assert!((0..n).all(|i| (depth[i] == 65535) != visible(i)));
                let img = image::open(path(Aov::Normals)).unwrap();
                let rgb = img.as_rgb8().expect("RGB8");
                for (i, p) in rgb.pixels().enumerate() {
                    if !visible(i) {
                        assert_eq!(p.0, [0; 3]);
                        continue;
                    }
                    for (k, (&c, &want)) in p.0.iter().zip(&normals[i]).enumerate() {
                        let decoded = c as f32 / 255.0 * 2.0 - 1.0;
                        assert!(
                            (decoded - want).abs() <= 1.0 / 255.0 + 1e-6,
                            "{name}: pixel {i} axis {k}: {decoded} vs {want}"
                        );
                    }
                }
                for (aov, want) in &ids {
                    assert_eq!(&read_id_png(&path(*aov)), want, "{name}: {aov:?}");
                }
            }
        }
    }
}

/// Normals are unit vectors on every visible pixel, zero elsewhere, and face the camera.
fn check_normals(s: &Scene, frame: &Frame) {
    let normals = aov::normals(s, frame).unwrap();
    let view = s.camera.view();
    for (i, n) in normals.iter().enumerate() {
        let n = Vec3::from(*n);
        if frame.triangle[i] == NO_TRIANGLE {
            assert_eq!(n, Vec3::ZERO);
        } else {
            assert!((n.length() - 1.0).abs() < 1e-5, "pixel {i}: {n}");
            // The scene's meshes are closed and one-sided: only front faces are visible, so
            // the normal points towards the viewer (view space +z) except at grazing angles.
            assert!(view.transform_vector3(n).z > -0.5, "pixel {i}: {n}");
        }
    }
}

#[test]
fn outputs_round_trip_from_both_backends() {
    let s = scene();
    let cpu = fiatlux::reference::render(&s, W, H).unwrap();
    check_normals(&s, &cpu);
    round_trip("cpu", &s, &cpu);
    let gpu = common::gpu().render(&s, W, H).unwrap();
    round_trip("gpu", &s, &gpu);
    // The same ids give the same derived outputs, whichever backend drew them.
    let mut mixed = cpu.clone();
    mixed.depth = gpu.depth.clone();
    mixed.triangle = gpu.triangle.clone();
    assert_eq!(
        aov::normals(&s, &gpu).unwrap(),
        aov::normals(&s, &mixed).unwrap()
    );
}

#[test]
fn normals_are_the_shading_normals() {
    // A plane facing the camera: +z everywhere, for flat and for interpolated shading; seen
    // from behind with a two-sided material, -z (the side that is lit).
    for (eye, two_sided, want) in [
        (Vec3::new(0.3, 0.2, 4.0), false, Vec3::Z),
        (Vec3::new(0.3, 0.2, -4.0), true, -Vec3::Z),
    ] {
        for shading in [
            fiatlux::scene::Shading::Flat,
            fiatlux::scene::Shading::Phong,
        ] {
            let mut s = Scene::new(Camera {
                eye,
                ..Camera::default()
            });
            let m = s.add_material(Material {
                two_sided,
                shading,
                ..Material::default()
            });
            s.add_object(
                procedural::plane(9.0, 9.0, 2),
                Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
                m,
            );
            let frame = fiatlux::reference::render(&s, W, H).unwrap();
            assert!(frame.triangle.iter().all(|&t| t != NO_TRIANGLE));
            for n in aov::normals(&s, &frame).unwrap() {
                assert!((Vec3::from(n) - want).length() < 1e-6, "{n:?} vs {want}");
            }
        }
    }
    // A sphere with analytic normals: the normal at the image centre points at the eye.
    let mut s = Scene::new(Camera::default());
    let m = s.add_material(Material::default());
    s.add_object(procedural::uv_sphere(1.0, 64, 32), Mat4::IDENTITY, m);
    let frame = fiatlux::reference::render(&s, W + 1, H + 1).unwrap();
    let centre = (H / 2 * (W + 1) + W / 2) as usize;
    let n = Vec3::from(aov::normals(&s, &frame).unwrap()[centre]);
    assert!(n.dot(Vec3::Z) > 0.999, "{n}");
}

/// An asymmetric OBJ (an L of two boxes' faces), so that every view differs.
fn mesh() -> PathBuf {
    let p = tmp("l-shape.obj");
    let mut text = String::new();
    for (k, (x0, y0, z0, x1, y1, z1)) in [
        (0.0, 0.0, 0.0, 2.0, 0.5, 0.5),
        (0.0, 0.5, 0.0, 0.5, 1.5, 1.0),
    ]
    .into_iter()
    .enumerate()
    {
        for (x, y, z) in [
            (x0, y0, z0),
            (x1, y0, z0),
            (x1, y1, z0),
            (x0, y1, z0),
            (x0, y0, z1),
            (x1, y0, z1),
            (x1, y1, z1),
            (x0, y1, z1),
        ] {
            text += &format!("v {x} {y} {z}\n");
        }
        let b = 8 * k;
        for f in [
            [1, 4, 3, 2],
            [5, 6, 7, 8],
            [1, 2, 6, 5],
            [4, 8, 7, 3],
            [1, 5, 8, 4],
            [2, 3, 7, 6],
        ] {
            text += &format!("f {} {} {} {}\n", f[0] + b, f[1] + b, f[2] + b, f[3] + b);
        }
    }
    std::fs::write(&p, text).unwrap();
    p
}

fn rgba(path: &Path) -> image::RgbaImage {
    image::open(path).unwrap().to_rgba8()
}

#[test]
fn orbit_views_equal_separate_renders() {
    let mesh = mesh();
    let size = ["--width", "96", "--height", "64"];
    for backend in ["gpu", "cpu"] {
        let out = tmp(&format!("orbit-{backend}-{{}}.png"));
        let ids = tmp(&format!("orbit-{backend}-ids-{{}}.npy"));
        let mut args = vec![
            "render",
            mesh.to_str().unwrap(),
            "--orbit",
            "3",
            "--backend",
            backend,
            "--out",
            out.to_str().unwrap(),
            "--ids",
            ids.to_str().unwrap(),
        ];
        args.extend_from_slice(&size);
        assert!(succeeds(&args).stdout.is_empty());
        // The single view equals view 0 file for file.
        let single = tmp(&format!("orbit-{backend}-single.png"));
        // One sample, as the orbit's run with its ids takes by default.
        let mut args = vec![
            "render",
            mesh.to_str().unwrap(),
            "--samples",
            "1",
            "--backend",
            backend,
            "--out",
            single.to_str().unwrap(),
        ];
        args.extend_from_slice(&size);
        succeeds(&args);
        let view = |k: usize| tmp(&format!("orbit-{backend}-{k}.png"));
        assert_eq!(
            std::fs::read(&single).unwrap(),
            std::fs::read(view(0)).unwrap()
        );
        // Every view equals a render of its camera on its own, with a fresh renderer.
        let (scene, _) = Scene::from_obj(&mesh, 1.5).unwrap();
        let cameras = views::orbit(&scene, 3, true);
        let mut images = Vec::new();
        for (k, v) in cameras.iter().enumerate() {
            let mut s = scene.clone();
            v.apply(&mut s);
            let frame = match backend {
                "gpu" => common::gpu().render(&s, W, H).unwrap(),
                _ => fiatlux::reference::render(&s, W, H).unwrap(),
            };
            let got = rgba(&view(k));
            assert!(got == frame.color, "{backend}: view {k} differs");
            let ids = read_npy(&tmp(&format!("orbit-{backend}-ids-{k}.npy")));
            assert_eq!(ids.u32s(), frame.triangle, "{backend}: ids of view {k}");
            images.push(got);
        }
        assert!(images[0] != images[1] && images[1] != images[2]);
    }
}

#[test]
fn scene_cameras_render_one_file_each() {
    let scene = tmp("two-cameras.json");
    std::fs::write(
        &scene,
        r#"{
  // Two views of a cube; the second camera gives only its eye.
  "cameras": [ { "eye": [0, 2, 5], "fov_y_degrees": 40 }, { "eye": [4, 1, 2] } ],
  "lights": [ { "type": "directional", "direction": [-1, -2, -1] } ],
  "objects": [ { "mesh": { "cube": { "size": 1.5 } }, "rotate_degrees": [0, 20, 0] } ]
}
"#,
    )
    .unwrap();
    let out = tmp("camera-{}.png");
    let depth = tmp("camera-depth-{}.png");
    let with_scene = ["render", "--scene", scene.to_str().unwrap()];
    succeeds(
        &[
            &with_scene[..],
            &render_options("cpu", "96", "64", &out),
            &["--depth", depth.to_str().unwrap()],
        ]
        .concat(),
    );
    let loaded = fiatlux::scene::file::load_scene_views(&scene).unwrap();
    assert_eq!(loaded.cameras.len(), 2);
    for (k, camera) in loaded.cameras.iter().enumerate() {
        let mut s = loaded.scene.clone();
        s.camera = camera.clone();
        let frame = fiatlux::reference::render(&s, W, H).unwrap();
        assert!(
            rgba(&tmp(&format!("camera-{k}.png"))) == frame.color,
            "view {k}"
        );
        let img = image::open(tmp(&format!("camera-depth-{k}.png"))).unwrap();
        assert_eq!(
            img.as_luma16().unwrap().as_raw(),
            &aov::depth_levels(&frame.depth)
        );
    }
    // Several views and no `{}` in a file name: an error before anything is rendered.
    let fixed = tmp("camera-fixed.png");
    let _ = std::fs::remove_file(&fixed);
    let fixed_out = ["--backend", "cpu", "--out", fixed.to_str().unwrap()];
    let err = exits_with(1, &[&with_scene[..], &fixed_out].concat());
    assert!(err.contains("{}") && err.starts_with("error:"), "{err}");
    assert!(!fixed.exists());
    // --orbit needs a single camera.
    let orbit = ["--orbit", "2", "--out", out.to_str().unwrap()];
    assert!(exits_with(1, &[&with_scene[..], &orbit].concat()).contains("one camera"));
}
