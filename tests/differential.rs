//! Differential tests: the GPU compute path against the CPU reference on procedural scenes.
//! Coverage must be identical, visibility equal up to reported depth ties, colour within 1/255.

mod common;

use common::{lit, two_sided, Bounds};
use fiatlux::scene::{procedural, Camera, Material, Mesh, Scene};
use glam::{Mat4, Vec3};

#[test]
fn closed_sphere() {
    let mut s = lit(Camera::default());
    let m = s.add_material(Material::plastic(Vec3::new(0.9, 0.2, 0.1)));
    s.add_object(procedural::uv_sphere(1.5, 48, 24), Mat4::IDENTITY, m);
    let a = common::check("closed_sphere", &s, 320, 240).agreement;
    assert!(a.colour_px > 0);
}

#[test]
fn overlapping_and_interpenetrating_planes() {
    let mut s = lit(Camera::default());
    let a = s.add_material(two_sided(Material::plastic(Vec3::new(0.2, 0.8, 0.3))));
    let b = s.add_material(two_sided(Material::metal(Vec3::new(0.9, 0.7, 0.3))));
    let c = s.add_material(two_sided(Material::matte(Vec3::new(0.3, 0.3, 0.9))));
    let facing = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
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
    s.add_object(
        procedural::plane(4.0, 2.0, 1),
        Mat4::from_translation(Vec3::new(0.5, 0.3, -0.4)) * facing,
        c,
    );
    common::check("planes", &s, 320, 240);
}

/// A [`lit`] scene with the default camera and one triangle, `p`, of `material` drawn from both
/// sides.
fn single_triangle(material: Material, p: [Vec3; 3]) -> Scene {
    let mut s = lit(Camera::default());
    let m = s.add_material(two_sided(material));
    let mesh = Mesh::from_triangles(p.to_vec(), vec![[0, 1, 2]]).unwrap();
    s.add_object(mesh, Mat4::IDENTITY, m);
    s
}

#[test]
fn triangle_crossing_the_near_plane() {
    // A floor under the eye (at z = 5) reaching behind it: the triangle must be clipped at the
    // near plane, not dropped, inverted or stretched to infinity.
    let s = single_triangle(
        Material::plastic(Vec3::new(0.8, 0.8, 0.2)),
        [
            Vec3::new(-3.0, -1.0, 0.0),
            Vec3::new(3.0, -1.0, 0.0),
            Vec3::new(0.0, -1.0, 12.0),
        ],
    );
    let frame = common::check("near_plane", &s, 320, 240).got;
    let covered = frame.triangle.iter().filter(|&&t| t == 0).count();
    // The floor fills most of the lower half of the image.
    assert!(covered > 320 * 240 / 4, "{covered} px covered");
}

#[test]
fn triangle_far_larger_than_the_screen() {
    let s = single_triangle(
        Material::matte(Vec3::new(0.6, 0.6, 0.6)),
        [
            Vec3::new(-1e4, -1e4, -1.0),
            Vec3::new(1e4, -1e4, -1.0),
            Vec3::new(0.0, 1e4, -1.0),
        ],
    );
    let mut gpu = common::gpu();
    let r = common::check_with(&mut gpu, "huge_triangle", &s, 320, 240, Bounds::USUAL);
    assert!(
        r.got.triangle.iter().all(|&t| t == 0),
        "every pixel is covered by triangle 0"
    );
    assert_eq!(r.agreement.coverage_px, 0);
}

#[test]
fn thousands_of_small_triangles() {
    let mut s = lit(Camera::default());
    let m = s.add_material(two_sided(Material::plastic(Vec3::new(0.3, 0.6, 0.9))));
    s.add_object(
        procedural::triangle_soup(20_000, 7, 3.0, 0.06),
        Mat4::IDENTITY,
        m,
    );
    common::check("small_triangles", &s, 640, 480);
}

/// Objects of every kind at once: large ones (a segment of their own, whose matrices vertex
/// and setup load once per subgroup), small ones (merged into runs, each vertex naming its
/// object) and instances, with many materials: the torus cut into 8 parts of about 8,000
/// vertices and 24 parts of about 500, under 12 materials, beside a row of cubes.
#[test]
fn many_objects_of_every_size_and_many_materials() {
    let mut s = fiatlux::scene::presets::split_torus(131_072, 8, 6, 4.0 / 3.0);
    let small = fiatlux::scene::presets::split_torus(24_576, 24, 6, 4.0 / 3.0);
    let base = s.materials.len();
    s.materials.extend(small.materials.iter().cloned());
    let lift = Mat4::from_translation(Vec3::new(0.0, 0.0, 0.4));
    for o in &small.objects {
        s.add_object(o.mesh.clone(), lift * o.transform, base + o.material);
    }
    let cube = s.add_object(
        procedural::cube(0.3),
        Mat4::from_translation(Vec3::new(-1.2, -0.6, 0.5)),
        0,
    );
    for k in 1..5 {
        let offset = Vec3::new(-1.2 + 0.6 * k as f32, -0.6, 0.5);
        s.add_instance(&cube, Mat4::from_translation(offset), k % s.materials.len());
    }
    assert!(s.objects.len() > 32 && s.materials.len() == 12);
    let a = common::check("many_objects", &s, 400, 300).agreement;
    assert!(a.colour_px > 10_000, "{a}");
}

#[test]
fn default_scene() {
    common::check("default_scene", &Scene::default_scene(), 640, 360);
}

#[test]
fn orthographic_camera_with_shadows_textures_and_multisampling() {
    // The default scene seen with parallel rays: the view vector is one direction everywhere,
    // depth is linear, and the shadow maps, the checker texture and 4 samples per pixel see the
    // same projection on both renderers.
    let mut s = Scene::default_scene();
    s.camera.ortho_half_height = Some(2.2);
    s.camera.near = 1.0;
    s.camera.far = 20.0;
    common::check("orthographic", &s, 320, 180);
    for l in 0..s.lights.len() {
        s.shadows.set(l, true);
    }
    s.antialias.samples = 4;
    let a = common::check("orthographic_shadows_4spp", &s, 320, 180).agreement;
    assert!(a.colour_px > 10_000, "{a}");
}

#[test]
fn gpu_output_is_deterministic() {
    let s = Scene::default_scene();
    let mut gpu = common::gpu();
    let a = gpu.render(&s, 400, 300).unwrap();
    for _ in 0..3 {
        let b = gpu.render(&s, 400, 300).unwrap();
        // Colour, triangle ids and depth bits.
        assert!(a.identical(&b), "{} px differ", a.differing_pixels(&b));
    }
}

#[test]
fn banded_frames_change_no_pixel() {
    // Frames too large for one storage-buffer binding are rendered in bands of tile rows;
    // forcing small bands here must give the reference's image exactly as one band does.
    let s = Scene::default_scene();
    let mut gpu = common::gpu();
    let whole = gpu.render(&s, 320, 200).unwrap();
    for rows in [16, 48, 100] {
        gpu.set_band_rows(Some(rows));
        // Not common::check_with: the counters of a banded frame are sums over its bands.
        let r = common::render_both(&mut gpu, &format!("bands_{rows}"), &s, 320, 200);
        assert!(
            r.agreement.within(1),
            "bands of {rows} rows: {}",
            r.agreement
        );
        assert_eq!(r.got.differing_pixels(&whole), 0, "bands of {rows} rows");
    }
}
