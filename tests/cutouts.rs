//! Cut-outs (alpha-tested materials, `crate::raster` step 6) on both paths: what lies behind a
//! cut-out shows through its holes, the GPU keeps exactly the samples the reference keeps (up
//! to reported alpha ties), with one and four samples, through the clipping pass, without
//! texture coordinates, and in shadow maps.

mod common;

use common::{gpu, lit, output_dir, render_both, say, Both};
use fiatlux::scene::texture::Texture;
use fiatlux::scene::{procedural, Camera, Cutout, Light, MapKind, Material, Scene, TextureMap};
use fiatlux::{compare, NO_TRIANGLE};
use glam::{Mat4, Vec2, Vec3};
use std::sync::Arc;

const W: u32 = 240;
const H: u32 = 180;

/// A `cells` x `cells` checkerboard of alpha 0 and 255 over `size` x `size` texels, with a
/// ramp of alpha through the threshold along the top row of cells (so the threshold itself is
/// tested, not only 0 and 255).
fn holes(size: u32, cells: u32) -> Arc<Texture> {
    let mut texels = Vec::with_capacity((size * size) as usize);
    for y in 0..size {
        for x in 0..size {
            let (cx, cy) = (x * cells / size, y * cells / size);
            let a = if cy == 0 {
                (x * 255 / (size - 1)) as u8
            } else if (cx + cy) % 2 == 0 {
                255
            } else {
                0
            };
            texels.push([200, 180, 60, a]);
        }
    }
    Arc::new(Texture::from_rgba("holes", size, size, texels).unwrap().0)
}

/// A cut-out material with the `holes` alpha map (repeated `repeat` times over the mesh).
fn cutout_material(repeat: f32) -> Material {
    let mut m = Material::plastic(Vec3::new(0.9, 0.8, 0.3));
    m.two_sided = true;
    m.maps.set(
        MapKind::Alpha,
        Some(TextureMap {
            scale: Vec2::splat(repeat),
            ..TextureMap::new(holes(64, 8))
        }),
    );
    m.cutout = Some(Cutout::at(0.5));
    m
}

/// A blue wall at z = -2 and, in front of it, a square `front` facing the camera, 2.4 wide.
fn wall_and_screen(front: Material, camera: Camera) -> Scene {
    let mut s = lit(camera);
    s.ambient = Vec3::splat(0.3);
    let wall = s.add_material(Material::matte(Vec3::new(0.2, 0.3, 0.9)));
    let upright = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
    s.add_object(
        procedural::plane(8.0, 8.0, 2),
        Mat4::from_translation(Vec3::new(0.0, 0.0, -2.0)) * upright,
        wall,
    );
    let screen = s.add_material(front);
    s.add_object(procedural::plane(2.4, 2.4, 3), upright, screen);
    s
}

fn camera() -> Camera {
    Camera {
        eye: Vec3::new(0.4, 0.3, 3.0),
        target: Vec3::new(0.0, 0.0, -0.5),
        ..Camera::default()
    }
}

/// Both paths on `scene`: coverage and visibility agree up to reported ties, colour within
/// 1/255 where they agree.  On failure writes want/got/diff images.
fn check(name: &str, scene: &Scene, w: u32, h: u32) -> Both {
    let both = render_both(&mut gpu(), name, scene, w, h);
    let a = &both.agreement;
    say(&format!(
        "{name} {w}x{h}: {} px covered: {a}",
        both.want.covered_pixels()
    ));
    if !a.within(1) {
        let dir = output_dir(name);
        compare::write_images(&dir, &both.reference, &both.want, &both.got).unwrap();
        panic!(
            "{name}: the paths disagree: {a}; images in {}",
            dir.display()
        );
    }
    // Ties are rare: a sample within a few millionths of a texel boundary.
    assert!(
        a.alpha_tie_px <= (w * h / 1000) as u64,
        "{name}: {a}: too many alpha ties"
    );
    both
}

/// Pixels whose (first) sample shows a triangle of object `object` of `scene`.
fn pixels_of(scene: &Scene, frame: &fiatlux::Frame, object: usize) -> usize {
    let first: usize = scene.objects[..object]
        .iter()
        .map(|o| o.mesh.triangles.len())
        .sum();
    let range = first as u32..(first + scene.objects[object].mesh.triangles.len()) as u32;
    let n = frame.samples.max(1) as usize;
    frame
        .triangle
        .iter()
        .step_by(n)
        .filter(|t| **t != NO_TRIANGLE && range.contains(t))
        .count()
}

#[test]
fn the_wall_shows_through_the_holes_on_both_paths() {
    let opaque = {
        let mut m = cutout_material(1.0);
        m.cutout = None;
        m
    };
    let solid = wall_and_screen(opaque, camera());
    let cut = wall_and_screen(cutout_material(1.0), camera());
    let solid_frames = check("cutout_solid", &solid, W, H);
    let cut_frames = check("cutout_holes", &cut, W, H);
    for (frame, path) in [(&cut_frames.want, "reference"), (&cut_frames.got, "GPU")] {
        let (wall, screen) = (pixels_of(&cut, frame, 0), pixels_of(&cut, frame, 1));
        let (solid_wall, solid_screen) = (
            pixels_of(&solid, &solid_frames.want, 0),
            pixels_of(&solid, &solid_frames.want, 1),
        );
        // About half the screen's cells are holes: the wall gains what the screen loses.
        let lost = solid_screen - screen;
        assert!(
            lost as f64 > 0.35 * solid_screen as f64 && (lost as f64) < 0.65 * solid_screen as f64,
            "{path}: the screen lost {lost} of {solid_screen} px"
        );
        assert_eq!(
            wall - solid_wall,
            lost,
            "{path}: the wall shows through every hole"
        );
    }
}

#[test]
fn cutouts_agree_with_four_samples_and_repeated_maps() {
    let mut s = wall_and_screen(cutout_material(3.0), camera());
    s.antialias.samples = 4;
    check("cutout_4_samples", &s, W, H);
}

#[test]
fn cutouts_agree_through_the_clipping_pass() {
    // The screen reaches past the near plane: its triangles go through the clipping pass,
    // which marks their raster triangles as cut-outs from the triangle table.
    let near = Camera {
        eye: Vec3::new(0.3, 0.2, 0.5),
        target: Vec3::new(0.0, 0.0, -1.0),
        near: 0.4,
        ..Camera::default()
    };
    let s = wall_and_screen(cutout_material(2.0), near);
    let both = check("cutout_clipped", &s, W, H);
    assert!(both.got.stats.clipped > 0, "nothing was clipped");
    assert!(pixels_of(&s, &both.got, 0) > 0, "no hole shows the wall");
}

#[test]
fn a_constant_alpha_keeps_all_or_nothing() {
    for (alpha, drawn) in [(0.25, false), (0.75, true)] {
        let mut m = Material::matte(Vec3::new(0.9, 0.2, 0.2));
        m.cutout = Some(Cutout { alpha, cutoff: 0.5 });
        let s = wall_and_screen(m, camera());
        let both = check(&format!("cutout_constant_{alpha}"), &s, W, H);
        for frame in [&both.want, &both.got] {
            assert_eq!(pixels_of(&s, frame, 1) > 0, drawn, "alpha {alpha}");
        }
    }
}

#[test]
fn shadow_maps_honour_cutouts() {
    // A cut-out sheet over a floor, lit from above: its holes let light through.
    let scene = |front: Material| {
        let mut s = Scene::new(Camera {
            eye: Vec3::new(0.0, 3.5, 4.0),
            target: Vec3::new(0.0, 0.0, 0.0),
            ..Camera::default()
        });
        s.ambient = Vec3::splat(0.2);
        let floor = s.add_material(Material::matte(Vec3::new(0.7, 0.7, 0.65)));
        s.add_object(procedural::plane(8.0, 8.0, 4), Mat4::IDENTITY, floor);
        let sheet = s.add_material(front);
        s.add_object(
            procedural::plane(2.0, 2.0, 2),
            Mat4::from_translation(Vec3::new(0.0, 1.0, 0.0)),
            sheet,
        );
        s.lights = vec![Light::directional(
            Vec3::new(0.2, -1.0, -0.1),
            Vec3::splat(0.9),
        )];
        s.shadows.set_all(1, true);
        s.shadows.map_size = 512;
        s
    };
    let mut opaque = cutout_material(1.0);
    opaque.cutout = None;
    let solid = check("cutout_shadow_solid", &scene(opaque), W, H);
    let cut = check("cutout_shadow_holes", &scene(cutout_material(1.0)), W, H);
    // The floor's pixels: lit ones in the sheet's shadow are where light came through holes.
    let floor = 0..scene(Material::default()).objects[0].mesh.triangles.len() as u32;
    let brightness = |frame: &fiatlux::Frame| {
        let mut sum = 0.0;
        for (i, t) in frame.triangle.iter().enumerate() {
            if floor.contains(t) {
                let p = frame.color.as_raw()[i * 4..i * 4 + 3].iter();
                sum += p.map(|&c| c as f64).sum::<f64>();
            }
        }
        sum
    };
    for (name, dark, light) in [
        ("reference", &solid.want, &cut.want),
        ("GPU", &solid.got, &cut.got),
    ] {
        let (dark, light) = (brightness(dark), brightness(light));
        assert!(
            light > dark * 1.02,
            "{name}: the floor is no lighter under the cut-out ({light} vs {dark})"
        );
    }
}

#[test]
fn without_texture_coordinates_the_constant_alpha_decides() {
    // The map cannot apply to a mesh without texture coordinates: alpha 1 is kept everywhere.
    let mut s = wall_and_screen(cutout_material(1.0), camera());
    let mut mesh = (*s.objects[1].mesh).clone();
    mesh.uvs.clear();
    s.objects[1].mesh = Arc::new(mesh);
    let both = check("cutout_no_uvs", &s, W, H);
    let mut opaque = wall_and_screen(Material::default(), camera());
    opaque.objects[1].mesh = s.objects[1].mesh.clone();
    let solid = render_both(&mut gpu(), "cutout_no_uvs_solid", &opaque, W, H);
    assert_eq!(
        pixels_of(&s, &both.got, 1),
        pixels_of(&opaque, &solid.got, 1)
    );
}

#[test]
fn lattice_screens_agree_with_shadows_through_their_holes() {
    use fiatlux::scene::presets::{lattice_rows, Screens};
    let s = lattice_rows(6, Screens::Cutout);
    check("cutout_lattice", &s, 480, 270);
}

#[test]
fn a_lone_cutout_object_shows_the_background_through_its_holes() {
    // One object with one material: setup reads the cut-out flag, and fill the material's
    // threshold, from the frame's uniforms instead of the object and material tables.
    let mut s = lit(camera());
    let m = s.add_material(cutout_material(1.0));
    s.add_object(
        procedural::plane(2.4, 2.4, 3),
        Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
        m,
    );
    let cut = check("cutout_alone", &s, W, H);
    s.materials[m].cutout = None;
    let solid = check("cutout_alone_solid", &s, W, H);
    for (path, c, o) in [
        ("reference", &cut.want, &solid.want),
        ("GPU", &cut.got, &solid.got),
    ] {
        let (kept, all) = (c.covered_pixels(), o.covered_pixels());
        assert!(
            kept as f64 > 0.35 * all as f64 && (kept as f64) < 0.65 * all as f64,
            "{path}: {kept} of {all} px kept"
        );
    }
}
