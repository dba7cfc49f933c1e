//! The reference on hand-made scenes: coverage, clipping, visibility, shading and its guards.

use super::*;
use crate::scene::{Camera, Light, Material, Mesh};
use glam::{Mat4, Vec3};

/// A camera on the +z axis looking at the origin with a 90 degree field of view: at the
/// z = 0 plane one world unit is `size / 10` pixels.
fn camera(eye: Vec3, target: Vec3) -> Camera {
    Camera {
        eye,
        target,
        up: Vec3::Y,
        fov_y: 90f32.to_radians(),
        near: 0.1,
        far: 100.0,
        ortho_half_height: None,
    }
}

fn material(two_sided: bool) -> Material {
    Material {
        two_sided,
        ..Material::default()
    }
}

/// A mesh of independent triangles, all with the same normal.
fn mesh(tris: &[[Vec3; 3]], normal: Vec3) -> Mesh {
    let positions: Vec<Vec3> = tris.iter().flatten().copied().collect();
    Mesh {
        normals: vec![normal; positions.len()],
        triangles: (0..tris.len() as u32)
            .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
            .collect(),
        positions,
        polygon_edges: Vec::new(),
        uvs: Vec::new(),
    }
}

/// Points (x, y) of the z = 0 plane, at which the camera of [`scene`] looks.
fn in_plane<const N: usize>(xy: [(f32, f32); N]) -> [Vec3; N] {
    xy.map(|(x, y)| Vec3::new(x, y, 0.0))
}

/// The triangle (-h, -h), (h, -h), (0, h) in the z = 0 plane, wound to face +z.
fn upright(h: f32) -> [Vec3; 3] {
    in_plane([(-h, -h), (h, -h), (0.0, h)])
}

/// A scene with one object made of `tris`, front side towards +z, one light at the eye.
fn scene(tris: &[[Vec3; 3]], two_sided: bool) -> Scene {
    let mut s = Scene::new(camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO));
    let m = s.add_material(material(two_sided));
    s.add_object(mesh(tris, Vec3::Z), Mat4::IDENTITY, m);
    s.lights.push(Light::point(
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ONE,
        Vec3::new(1.0, 0.0, 0.0),
    ));
    s
}

fn drawn(f: &Frame) -> usize {
    f.triangle.iter().filter(|&&t| t != NO_TRIANGLE).count()
}

/// Depth z/w of a point at view distance d.
fn depth_at_distance(cam: &Camera, d: f64) -> f64 {
    let (n, fa) = (cam.near as f64, cam.far as f64);
    fa * (d - n) / (d * (fa - n))
}

#[test]
fn single_triangle_covers_its_area() {
    let t = in_plane([(-2.0, -2.0), (3.0, -1.0), (0.0, 2.5)]);
    let s = scene(&[t], false);
    let f = render(&s, 64, 64).unwrap();
    // World area 10.25 at 6.4 pixels per unit.
    let expect = 10.25 * 6.4 * 6.4;
    let n = drawn(&f) as f64;
    assert!((n - expect).abs() < 0.05 * expect, "{n} vs {expect}");
    assert_eq!(f.stats.triangles_in, 1);
    assert_eq!(f.stats.triangles_drawn, 1);
    assert_eq!((f.stats.bin_entries, f.stats.stage_ms.clone()), (0, None));
    let bg = s.background.to_array().map(|c| to_unorm8(c as f64));
    let d = depth_at_distance(&s.camera, 5.0);
    for (i, &id) in f.triangle.iter().enumerate() {
        let px = f.color.as_raw()[4 * i..4 * i + 4].to_vec();
        if id == NO_TRIANGLE {
            assert_eq!(f.depth[i], f32::INFINITY);
            assert_eq!(px, bg);
        } else {
            assert_eq!(id, 0);
            assert!((f.depth[i] as f64 - d).abs() < 1e-6);
            assert_ne!(px, bg);
            assert_eq!(px[3], 255);
        }
    }
}

#[test]
fn quad_halves_cover_the_same_pixels_in_either_split() {
    // A quad split along either diagonal (and in the other vertex order) must cover the
    // same pixels: its outer edges are the same snapped segments, and each pixel on the
    // diagonal goes to exactly one half (counted per pixel in fill.rs's tests).
    let q = in_plane([(-3.1, -2.3), (2.7, -3.0), (3.3, 2.9), (-2.2, 3.4)]);
    // (triangles, two-sided): the last two are wound clockwise, i.e. back faces, and
    // need a two-sided material to be drawn at all.
    let splits = [
        ([[q[0], q[1], q[2]], [q[0], q[2], q[3]]], false),
        ([[q[1], q[2], q[3]], [q[1], q[3], q[0]]], false),
        ([[q[3], q[0], q[2]], [q[2], q[0], q[1]]], false),
        ([[q[0], q[2], q[1]], [q[0], q[3], q[2]]], true),
        ([[q[3], q[2], q[1]], [q[1], q[0], q[3]]], true),
    ];
    let masks: Vec<Vec<bool>> = splits
        .iter()
        .map(|(split, two_sided)| {
            let f = render(&scene(split, *two_sided), 64, 64).unwrap();
            assert!(f.triangle.iter().all(|&t| t <= 1 || t == NO_TRIANGLE));
            assert!(f.triangle.contains(&0) && f.triangle.contains(&1));
            f.triangle.iter().map(|&t| t != NO_TRIANGLE).collect()
        })
        .collect();
    for m in &masks[1..] {
        assert_eq!(&masks[0], m);
    }
    // Shoelace area of the quad, in pixels.
    let area: f32 = (0..4)
        .map(|i| q[i].x * q[(i + 1) % 4].y - q[i].y * q[(i + 1) % 4].x)
        .sum();
    let expect = (area.abs() / 2.0 * 6.4 * 6.4) as f64;
    let n = masks[0].iter().filter(|&&b| b).count() as f64;
    assert!((n - expect).abs() < 0.03 * expect, "{n} vs {expect}");
}

#[test]
fn back_faces_are_culled_only_for_one_sided_materials() {
    let front = upright(2.0);
    let back = [front[0], front[2], front[1]];
    let one = render(&scene(&[back], false), 32, 32).unwrap();
    assert_eq!(drawn(&one), 0);
    assert_eq!(one.stats.triangles_drawn, 0);

    // Two-sided: drawn, and lit with the negated normal.  The back triangle's own normal
    // points away from the camera (-z); negated it faces the light at the eye, so the
    // image equals that of the front triangle with normal +z.
    let mut s = scene(&[back], true);
    std::sync::Arc::make_mut(&mut s.objects[0].mesh).normals = vec![-Vec3::Z; 3];
    let two = render(&s, 32, 32).unwrap();
    let reference = render(&scene(&[front], true), 32, 32).unwrap();
    assert!(drawn(&two) > 50);
    assert_eq!(two.stats.triangles_drawn, 1);
    assert_eq!(two.triangle, reference.triangle);
    assert_eq!(two.color, reference.color);
    // Diffuse light did reach it: brighter than ambient alone (0.2 * 0.2 -> 10).
    let i = two.triangle.iter().position(|&t| t == 0).unwrap();
    assert!(two.color.as_raw()[4 * i] > 100);
}

#[test]
fn triangle_crossing_the_near_plane_covers_the_lower_half() {
    // A ground triangle at y = -1 reaching from far behind the camera to far ahead of it:
    // clipped by the near plane, the guard band and the far plane, it must cover exactly
    // the rows below the horizon (the middle of the image).
    let mut s = Scene::new(camera(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0)));
    let m = s.add_material(material(false));
    let t = [
        Vec3::new(-1000.0, -1.0, 1000.0),
        Vec3::new(1000.0, -1.0, 1000.0),
        Vec3::new(0.0, -1.0, -1000.0),
    ];
    s.add_object(mesh(&[t], Vec3::Y), Mat4::IDENTITY, m);
    s.lights
        .push(Light::point(Vec3::new(0.0, 5.0, -5.0), Vec3::ONE, Vec3::X));
    let r = Reference::new(&s, 64, 64).unwrap();
    let f = r.render();
    assert!(f.stats.triangles_drawn >= 1);
    for y in 0..64u32 {
        for x in 0..64u32 {
            let i = (y * 64 + x) as usize;
            if y >= 32 {
                assert_eq!(f.triangle[i], 0, "pixel ({x},{y})");
                assert!((0.0..=1.0).contains(&f.depth[i]), "depth {}", f.depth[i]);
                let c = r.shade_at(0, x, y).unwrap();
                assert!(c.iter().all(|v| v.is_finite()));
            } else {
                assert_eq!(f.triangle[i], NO_TRIANGLE, "pixel ({x},{y})");
            }
        }
    }
}

#[test]
fn huge_triangle_is_clipped_to_the_guard_band() {
    // Vertices about 1e5 pixels from the centre, far beyond the 32768-pixel guard band.
    let t = upright(1e5 / 6.4);
    let s = scene(&[t], false);
    let f = render(&s, 64, 64).unwrap();
    assert!(f.stats.triangles_drawn >= 1);
    assert!(f.triangle.iter().all(|&t| t == 0));
    let d = depth_at_distance(&s.camera, 5.0);
    assert!(f.depth.iter().all(|&z| (z as f64 - d).abs() < 1e-6));
}

#[test]
fn equal_depths_go_to_the_smaller_id_and_nearer_wins() {
    let t = upright(2.0);
    let f = render(&scene(&[t, t], false), 32, 32).unwrap();
    assert!(drawn(&f) > 50);
    assert!(f.triangle.iter().all(|&id| id == 0 || id == NO_TRIANGLE));

    // A smaller triangle in front (z = 1) hides part of the first one.
    let near = t.map(|v| v * 0.5 + Vec3::Z);
    let r = Reference::new(&scene(&[t, near], false), 32, 32).unwrap();
    let f = r.render();
    let c = (16 * 32 + 16) as usize;
    assert_eq!(f.triangle[c], 1);
    assert!(f.triangle.contains(&0));
    for (i, &id) in f.triangle.iter().enumerate() {
        if id != NO_TRIANGLE {
            let (x, y) = (i as u32 % 32, i as u32 / 32);
            let d = r.depth_at(id, x, y).unwrap();
            assert_eq!(f.depth[i], d as f32);
            if id == 1 {
                assert!(r.depth_at(0, x, y).unwrap() > d);
            }
        }
    }
    assert_eq!(r.depth_at(2, 0, 0), None);
    assert_eq!(r.shade_at(2, 0, 0), None);
}

#[test]
fn phong_at_one_pixel_matches_hand_computation() {
    // 3x3 image: the centre pixel's ray is the camera axis, hitting the z = 0 plane at the
    // origin, so P = 0, N = V = +z.
    let big = upright(9.0);
    let mut s = Scene::new(camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO));
    s.ambient = Vec3::splat(0.2);
    let m = s.add_material(Material::new(
        "test",
        Vec3::new(0.1, 0.2, 0.4),
        Vec3::splat(0.6),
        Vec3::splat(0.25),
        2.0,
    ));
    s.add_object(mesh(&[big], Vec3::Z), Mat4::IDENTITY, m);
    // L = (0, 0.6, 0.8), d = 5, f_att = 1 / (1 + 0.04 * 25) = 0.5, N.L = 0.8,
    // R = (0, -0.6, 0.8), R.V = 0.8, (R.V)^2 = 0.64.
    s.lights.push(Light::point(
        Vec3::new(0.0, 3.0, 4.0),
        Vec3::ONE,
        Vec3::new(1.0, 0.0, 0.04),
    ));
    // Behind the surface: contributes nothing.
    s.lights
        .push(Light::point(Vec3::new(0.0, 0.0, -3.0), Vec3::ONE, Vec3::X));
    // I = 0.2 k_a + 0.5 (0.6 * 0.8 + 0.25 * 0.64) = 0.2 k_a + 0.32
    let expect = [0.02 + 0.32, 0.04 + 0.32, 0.08 + 0.32];
    let r = Reference::new(&s, 3, 3).unwrap();
    let got = r.shade_at(0, 1, 1).unwrap();
    for k in 0..3 {
        assert!((got[k] - expect[k]).abs() < 1e-6, "{got:?} vs {expect:?}");
    }
    let f = r.render();
    assert_eq!(f.color.get_pixel(1, 1).0, [87, 92, 102, 255]);
}

#[test]
fn shading_guards_degenerate_inputs() {
    let lighting = shade::Lighting::new(&{
        let mut s = Scene::new(camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO));
        s.ambient = Vec3::ZERO;
        // Exactly at the shaded point (the origin): skipped.
        s.lights.push(Light::point(Vec3::ZERO, Vec3::ONE, Vec3::X));
        // Straight above, with n = 0 a full specular term: 1 * (0.5 * 1 + 0.5 * 1) = 1.
        s.lights.push(Light::point(
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::splat(0.25),
            Vec3::X,
        ));
        s
    });
    let surface = shade::Surface {
        ka: DVec3::ONE,
        kd: DVec3::splat(0.5),
        ks: DVec3::splat(0.5),
        n: 0.0,
        shading: crate::scene::Shading::Phong,
        blinn: false,
        metallic: 0.0,
        roughness: 1.0,
        emission: DVec3::ZERO,
    };
    let p = [
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
    ];
    let bary = [0.25, 0.25, 0.5];
    // Normals that cancel at this point: the face normal (+z) stands in.
    let n = [DVec3::Z, DVec3::Z, -DVec3::Z];
    assert_eq!(
        shade::shade(&lighting, &surface, &p, &n, bary, false),
        [0.25; 3]
    );
    // Seen from the back, N = -z faces away from both lights: black.
    assert_eq!(
        shade::shade(&lighting, &surface, &p, &n, bary, true),
        [0.0; 3]
    );
}

#[test]
fn bands_do_not_change_the_result() {
    // Overlapping, intersecting and duplicated triangles at an odd size.
    let t = [
        Vec3::new(-3.0, -2.0, 0.0),
        Vec3::new(2.5, -2.5, 1.0),
        Vec3::new(0.5, 3.0, -1.0),
    ];
    let u = [
        Vec3::new(-2.0, 2.0, 0.5),
        Vec3::new(-1.0, -3.0, -0.5),
        Vec3::new(3.0, 0.5, 0.0),
    ];
    let r = Reference::new(&scene(&[t, u, t], true), 37, 23).unwrap();
    let world = |t| r.world(t);
    for samples in [1, 4] {
        let pattern = fill::Pattern::new(samples);
        let target = fill::Target {
            rays: &r.rays,
            width: 37,
            height: 23,
            pattern: &pattern,
            keeps: None,
            alpha_ties: None,
        };
        let one = fill::run_banded(&r.setup.fans, &world, &target, 1);
        assert!(one.tri.contains(&0) && one.tri.contains(&1) && !one.tri.contains(&2));
        for n in [2, 3, 7, 23, 40] {
            assert_eq!(one, fill::run_banded(&r.setup.fans, &world, &target, n));
        }
    }
}

#[test]
fn bad_input_is_an_error() {
    let t = upright(2.0);
    let s = scene(&[t], false);
    assert!(Reference::new(&s, 0, 10).is_err());
    assert!(Reference::new(&s, 10, MAX_VIEWPORT + 1).is_err());
    let mut bad = s.clone();
    bad.objects[0].material = 5;
    assert!(render(&bad, 10, 10).is_err());
}
