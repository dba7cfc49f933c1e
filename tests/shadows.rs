//! Shadow maps: the GPU's maps and lookup against the reference's (f64, the same algorithm
//! written again).  The method against exact ray-cast shadows, in the same scenes
//! (common/shadow_scenes.rs), is tested with the benchmark's metric in
//! cli/tests/shadow_error.rs.
//!
//! Differential bound: coverage identical, visibility equal up to depth ties, and 99.5% of the
//! covered pixels within 2/255; pixels whose shadow lookup is a near tie (a depth comparison
//! within 1e-5 of the map's depth, or a texel boundary) are counted and reported.

mod common;
#[path = "common/shadow_scenes.rs"]
mod shadow_scenes;

use fiatlux::reference::Reference;
use fiatlux::scene::{procedural, Light, Material, Scene};
use fiatlux::Frame;
use glam::{Mat4, Vec3};
use shadow_scenes::{
    directional, floor_and_sphere, point, point_and_cube, spot, two_sided_sheet, H, W,
};

/// Renders `scene` with both backends and holds the GPU to the shadow bound; returns both.
fn differential(name: &str, scene: &Scene, w: u32, h: u32) -> common::Both {
    let mut gpu = common::gpu();
    let both = common::render_both(&mut gpu, name, scene, w, h);
    let (want, got, a) = (&both.want, &both.got, &both.agreement);
    let covered = want.covered_pixels() as u64;
    let far = want.colour_differences(got, 2) as u64;
    common::say(&format!(
        "{name} {w}x{h}: {a}; {far} of {covered} px differ by more than 2/255"
    ));
    let ok = a.coverage_px == 0 && a.visibility_px == 0 && far * 200 <= covered;
    if !ok {
        let dir = common::output_dir(name);
        fiatlux::compare::write_images(&dir, &both.reference, want, got).unwrap();
        panic!(
            "{name}: GPU and reference disagree beyond the shadow bound: {a}; {far} of {covered} \
             px beyond 2/255; images in {}",
            dir.display()
        );
    }
    both
}

/// Each pixel's largest channel difference `with - without`; panics naming the first pixel
/// where shadows brighten.
fn never_brighter(name: &str, with: &Frame, without: &Frame) {
    for (i, (a, b)) in with.color.pixels().zip(without.color.pixels()).enumerate() {
        for c in 0..3 {
            assert!(
                a[c] <= b[c],
                "{name}: pixel {i} is brighter with shadows: {a:?} > {b:?}"
            );
        }
    }
}

fn without_shadows(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.shadows.set_all(s.lights.len(), false);
    s
}

#[test]
fn spot_shadows_match_the_reference() {
    let s = floor_and_sphere(spot(), 0.4);
    differential("shadow_spot", &s, W, H);
}

#[test]
fn directional_shadows_match_the_reference() {
    let s = floor_and_sphere(directional(), 0.4);
    differential("shadow_directional", &s, W, H);
}

#[test]
fn point_shadows_match_the_reference() {
    differential("shadow_point", &point_and_cube(), W, H);
}

#[test]
fn contact_shadows_match_the_reference() {
    // The sphere touches the floor (cli/tests/shadow_error.rs holds the method to exact
    // shadows there: no leak, no acne).
    for (name, light) in [("spot", spot()), ("directional", directional())] {
        let s = floor_and_sphere(light, 0.0);
        differential(&format!("shadow_contact_{name}"), &s, W, H);
    }
}

#[test]
fn grazing_light_at_85_degrees_leaves_a_bare_floor_lit() {
    // A floor with nothing on it, lit at 85 degrees from its normal: every texel holds the
    // floor itself, and no pixel may come out darker than without shadows.
    let mut s = floor_and_sphere(spot(), 0.0);
    s.objects.truncate(1);
    let a = 85f32.to_radians();
    s.lights = vec![Light::directional(
        Vec3::new(a.sin(), -a.cos(), 0.3 * a.sin()),
        Vec3::ONE,
    )];
    let both = differential("shadow_grazing", &s, W, H);
    let plain = without_shadows(&s);
    let want = Reference::new(&plain, W, H).unwrap().render();
    assert_eq!(both.want.differing_pixels(&want), 0, "reference: acne");
    let got = common::gpu().render(&plain, W, H).unwrap();
    assert!(both.got.colour_differences(&got, 0) == 0, "GPU: acne");
}

#[test]
fn a_caster_behind_the_light_casts_nothing() {
    // A large plane above a spot light that points down: behind the light, outside its map.
    let mut s = floor_and_sphere(
        Light::spot(
            Vec3::new(0.0, 3.0, 0.0),
            -Vec3::Y,
            0.7,
            1.0,
            Vec3::ONE,
            Vec3::X,
        ),
        0.4,
    );
    s.objects.truncate(1);
    let m = s.add_material(common::two_sided(Material::matte(Vec3::ONE)));
    s.add_object(
        procedural::plane(6.0, 6.0, 2),
        Mat4::from_translation(Vec3::new(0.0, 3.5, 0.0)),
        m,
    );
    let both = differential("shadow_behind", &s, W, H);
    let plain = without_shadows(&s);
    let want = Reference::new(&plain, W, H).unwrap().render();
    assert_eq!(both.want.differing_pixels(&want), 0);
    let got = common::gpu().render(&plain, W, H).unwrap();
    assert_eq!(both.got.colour_differences(&got, 0), 0);
}

#[test]
fn two_sided_materials_cast_and_receive() {
    // cli/tests/shadow_error.rs holds the reference's maps to exact shadows in this scene.
    differential("shadow_two_sided", &two_sided_sheet(), W, H);
}

#[test]
fn shadows_never_brighten_a_pixel() {
    let scenes = [
        ("default", Scene::default_scene()),
        ("spot", floor_and_sphere(spot(), 0.0)),
        ("point", floor_and_sphere(point(), 0.3)),
    ];
    let mut gpu = common::gpu();
    for (name, s) in scenes {
        let plain = without_shadows(&s);
        let with = Reference::new(&s, W, H).unwrap().render();
        let without = Reference::new(&plain, W, H).unwrap().render();
        never_brighter(name, &with, &without);
        assert!(
            with.differing_pixels(&without) > 0,
            "{name}: no shadow at all"
        );
        let with = gpu.render(&s, W, H).unwrap();
        let without = gpu.render(&plain, W, H).unwrap();
        never_brighter(name, &with, &without);
    }
}

#[test]
fn shadow_maps_are_reused_until_the_light_or_a_caster_changes() {
    let mut s = floor_and_sphere(point(), 0.4);
    let mut gpu = common::gpu();
    let first = gpu.render(&s, W, H).unwrap();
    // Six cube faces but the one looking up, away from the scene.
    assert_eq!(gpu.last_frame_shadow_maps(), 5);
    let again = gpu.render(&s, W, H).unwrap();
    assert_eq!(gpu.last_frame_shadow_maps(), 0);
    assert!(first.identical(&again));
    s.objects[1].transform = Mat4::from_translation(Vec3::new(0.3, 1.1, 0.0));
    let moved = gpu.render(&s, W, H).unwrap();
    assert_eq!(gpu.last_frame_shadow_maps(), 5);
    assert!(moved.differing_pixels(&again) > 0);
    if let Light::Point { position, .. } = &mut s.lights[0] {
        position.x += 0.2;
    }
    gpu.render(&s, W, H).unwrap();
    assert_eq!(gpu.last_frame_shadow_maps(), 5);
    // Without the skips the maps are rendered every frame, and the image is the same.
    let mut skips = fiatlux::gpu::Skips::ALL;
    skips.shadow_cache = false;
    skips.shadow_faces = false;
    gpu.set_skips(skips);
    let a = gpu.render(&s, W, H).unwrap();
    assert_eq!(gpu.last_frame_shadow_maps(), 6);
    gpu.set_skips(fiatlux::gpu::Skips::DEFAULT);
    let b = gpu.render(&s, W, H).unwrap();
    assert!(a.identical(&b));
}

#[test]
fn scene_files_turn_shadows_on_per_light() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("shadow_scene");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.json");
    std::fs::write(
        &path,
        r#"{
  "shadow": { "map_size": 256, "pcf": 5, "bias": 2, "normal_offset": 0.5 },
  "lights": [ { "type": "point", "position": [0, 3, 0], "shadows": true },
              { "type": "directional", "direction": [0, -1, 0] } ],
  "objects": [ { "mesh": { "cube": { "size": 1 } } } ]
}"#,
    )
    .unwrap();
    let (s, _) = fiatlux::scene::file::load_scene(&path).unwrap();
    assert!(s.shadows.casts(0) && !s.shadows.casts(1));
    assert_eq!(
        (
            s.shadows.map_size,
            s.shadows.pcf,
            s.shadows.bias,
            s.shadows.normal_offset
        ),
        (256, 5, 2.0, 0.5)
    );
    std::fs::write(
        &path,
        r#"{ "shadow": { "pcf": 4 }, "objects": [ { "mesh": { "cube": { "size": 1 } } } ] }"#,
    )
    .unwrap();
    let e = fiatlux::scene::file::load_scene(&path).expect_err("an even kernel is refused");
    assert!(e.to_string().contains("pcf"), "{e}");
    std::fs::write(&path, r#"{ "shadow": { "size": 4 }, "objects": [] }"#).unwrap();
    assert!(fiatlux::scene::file::load_scene(&path).is_err());
}
