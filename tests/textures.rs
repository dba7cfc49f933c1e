//! Texture maps: the GPU path against the CPU reference's own f64 sampler, for each map kind
//! and each filter, on procedural meshes and procedural textures.  Bound: within 2/255 per
//! channel on at least 99.8% of the covered pixels (the mip-level choice, f32 against f64,
//! and texel boundaries hit in one and missed in the other are where they may differ).

mod common;

use common::{gpu, lit, output_dir, render_both, say};
use fiatlux::scene::texture::Texture;
use fiatlux::scene::{
    procedural, Camera, MapKind, Material, Scene, TextureFilter, TextureMap, Wrap,
};
use glam::{Mat4, Vec2, Vec3};
use std::sync::Arc;

/// A checkerboard of `cells` x `cells` squares over a `w` x `h` image (non-power-of-two sides
/// on purpose), two colours.
fn checker(w: u32, h: u32, cells: u32, a: [u8; 4], b: [u8; 4]) -> Arc<Texture> {
    let mut texels = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let odd = (x * cells / w + y * cells / h) % 2 == 1;
            texels.push(if odd { a } else { b });
        }
    }
    Arc::new(Texture::from_rgba("checker", w, h, texels).unwrap().0)
}

/// A smooth pattern of bumps: heights 0..255 in every channel.
fn bumps(w: u32, h: u32) -> Arc<Texture> {
    let mut texels = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let (u, v) = (x as f32 / w as f32, y as f32 / h as f32);
            let z = 0.5
                + 0.25
                    * ((u * 6.0 * std::f32::consts::TAU).sin()
                        + (v * 4.0 * std::f32::consts::TAU).sin());
            let g = (z * 255.0).round() as u8;
            texels.push([g, g, g, 255]);
        }
    }
    Arc::new(Texture::from_rgba("bumps", w, h, texels).unwrap().0)
}

/// A tangent-space normal map of ridges along v: normals tilted back and forth along u.
fn ridges(w: u32, h: u32) -> Arc<Texture> {
    let mut texels = Vec::with_capacity((w * h) as usize);
    for _ in 0..h {
        for x in 0..w {
            let a = (x as f32 / w as f32 * 5.0 * std::f32::consts::TAU).sin() * 0.6;
            let n = Vec3::new(a.sin(), 0.2 * a.cos(), a.cos()).normalize();
            let c = (n * 0.5 + 0.5) * 255.0;
            texels.push([c.x.round() as u8, c.y.round() as u8, c.z.round() as u8, 255]);
        }
    }
    Arc::new(Texture::from_rgba("ridges", w, h, texels).unwrap().0)
}

fn map(texture: &Arc<Texture>, scale: f32) -> TextureMap {
    TextureMap {
        scale: Vec2::splat(scale),
        ..TextureMap::new(texture.clone())
    }
}

/// A plane receding towards the horizon (mip levels from 0 to the top) and a sphere, both
/// with `material`.
fn floor_and_sphere(material: Material, filter: TextureFilter) -> Scene {
    let mut s = lit(Camera {
        eye: Vec3::new(0.0, 1.2, 4.0),
        target: Vec3::new(0.0, 0.3, -2.0),
        far: 200.0,
        ..Camera::default()
    });
    s.texture_filter = filter;
    let m = s.add_material(material);
    s.add_object(
        procedural::plane(60.0, 60.0, 8),
        Mat4::from_translation(Vec3::new(0.0, -0.5, -25.0)),
        m,
    );
    s.add_object(
        procedural::uv_sphere(0.8, 48, 24),
        Mat4::from_translation(Vec3::new(0.6, 0.4, 0.5)),
        m,
    );
    s
}

/// The pixels of `frame` (rendered from the scene of `reference`) whose mip level the
/// trilinear or anisotropic filter could choose differently in f32: a textured pixel counts
/// when, for one of its maps, λ lies within 1e-3 of an integer inside the pyramid, so that
/// floor(λ) flips under a relative error of the derivatives far above f32 rounding.  Trilinear
/// blending is continuous across levels, so such pixels differ only slightly.
fn mip_level_boundary_pixels(
    reference: &fiatlux::reference::Reference,
    frame: &fiatlux::Frame,
) -> u64 {
    let width = frame.color.width();
    let near = |(lod, top): (f64, f64)| {
        lod > -1e-3 && lod < top + 1e-3 && (lod - lod.round()).abs() < 1e-3
    };
    let mut count = 0;
    for (i, &t) in frame.triangle.iter().enumerate() {
        if t == fiatlux::NO_TRIANGLE {
            continue;
        }
        let pixel = i as u32 / frame.samples.max(1);
        let (x, y) = (pixel % width, pixel / width);
        count += u64::from(reference.mip_levels(t, x, y).into_iter().any(near));
    }
    count
}

/// Renders on both paths and checks coverage and the colour bound; returns the share of
/// covered pixels within 2/255.
fn check_textured(name: &str, scene: &Scene, w: u32, h: u32) -> f64 {
    let both = render_both(&mut gpu(), name, scene, w, h);
    let (want, got, a) = (&both.want, &both.got, &both.agreement);
    let covered = want.covered_pixels();
    let off = want.colour_differences(got, 2);
    let share = 1.0 - off as f64 / covered.max(1) as f64;
    let levels = mip_level_boundary_pixels(&both.reference, got);
    say(&format!(
        "{name} {w}x{h} ({}): {covered} px covered, {off} beyond 2/255 ({:.3}% within), {a}; \
         {} px with a mip level within 1e-3 of a level boundary",
        scene.texture_filter.name(),
        share * 100.0,
        levels
    ));
    if a.coverage_px != 0 || a.visibility_px != 0 || share < 0.998 || covered == 0 {
        let dir = output_dir(name);
        fiatlux::compare::write_images(&dir, &both.reference, want, got).expect("write images");
        panic!("{name}: GPU and reference disagree: {a}, {off} of {covered} px beyond 2/255; images in {}", dir.display());
    }
    share
}

#[test]
fn diffuse_map_each_filter() {
    let tex = checker(96, 80, 8, [230, 40, 30, 255], [240, 230, 200, 255]);
    for filter in TextureFilter::ALL {
        let mut m = Material::plastic(Vec3::ONE);
        m.maps.set(MapKind::Diffuse, Some(map(&tex, 6.0)));
        check_textured(
            &format!("tex_diffuse_{}", filter.name()),
            &floor_and_sphere(m, filter),
            320,
            240,
        );
    }
}

#[test]
fn ambient_specular_and_shininess_maps() {
    let tex = checker(64, 64, 4, [255, 255, 255, 255], [60, 120, 200, 255]);
    for kind in [MapKind::Ambient, MapKind::Specular, MapKind::Shininess] {
        let mut m = Material::plastic(Vec3::new(0.6, 0.5, 0.3));
        m.ambient = Vec3::splat(0.6);
        m.maps.set(kind, Some(map(&tex, 2.0)));
        check_textured(
            &format!("tex_{kind:?}"),
            &floor_and_sphere(m, TextureFilter::Trilinear),
            320,
            240,
        );
    }
}

#[test]
fn clamped_mirrored_and_offset_maps() {
    // Every wrap mode, the same on both axes and different on each, with coordinates that
    // run several periods beyond [0, 1] in both directions.
    let tex = checker(33, 17, 3, [20, 200, 60, 255], [250, 250, 250, 255]);
    for (name, wrap) in [
        ("clamped", [Wrap::Clamp; 2]),
        ("mirrored", [Wrap::Mirror; 2]),
        ("mirror_clamp", [Wrap::Mirror, Wrap::Clamp]),
        ("repeat_mirror", [Wrap::Repeat, Wrap::Mirror]),
    ] {
        let mut m = Material::plastic(Vec3::ONE);
        m.maps.set(
            MapKind::Diffuse,
            Some(TextureMap {
                scale: Vec2::new(3.0, -2.0),
                offset: Vec2::new(-1.0, 0.25),
                wrap,
                ..TextureMap::new(tex.clone())
            }),
        );
        for filter in [
            TextureFilter::Nearest,
            TextureFilter::Bilinear,
            TextureFilter::Anisotropic,
        ] {
            check_textured(
                &format!("tex_{name}_{}", filter.name()),
                &floor_and_sphere(m.clone(), filter),
                320,
                240,
            );
        }
    }
}

#[test]
fn bump_map() {
    let mut m = Material::plastic(Vec3::new(0.8, 0.7, 0.5));
    m.maps.set(
        MapKind::Bump,
        Some(TextureMap {
            strength: 4.0,
            ..map(&bumps(128, 96), 1.0)
        }),
    );
    check_textured(
        "tex_bump",
        &floor_and_sphere(m, TextureFilter::Trilinear),
        320,
        240,
    );
}

#[test]
fn normal_map() {
    let mut m = Material::plastic(Vec3::new(0.5, 0.7, 0.8));
    m.maps
        .set(MapKind::Normal, Some(map(&ridges(100, 50), 2.0)));
    for filter in [TextureFilter::Nearest, TextureFilter::Trilinear] {
        check_textured(
            &format!("tex_normal_{}", filter.name()),
            &floor_and_sphere(m.clone(), filter),
            320,
            240,
        );
    }
}

#[test]
fn diffuse_specular_and_normal_maps_together() {
    let mut m = Material::plastic(Vec3::ONE);
    m.maps.set(
        MapKind::Diffuse,
        Some(map(
            &checker(64, 48, 6, [200, 60, 40, 255], [240, 240, 240, 255]),
            3.0,
        )),
    );
    m.maps
        .set(MapKind::Specular, Some(map(&bumps(50, 50), 3.0)));
    m.maps.set(MapKind::Normal, Some(map(&ridges(64, 64), 3.0)));
    check_textured(
        "tex_all",
        &floor_and_sphere(m, TextureFilter::Anisotropic),
        320,
        240,
    );
}

#[test]
fn meshes_without_texture_coordinates_keep_the_colour() {
    // An icosphere has no texture coordinates: its maps do not apply, on either path.
    let mut s = lit(Camera::default());
    let mut m = Material::plastic(Vec3::new(0.3, 0.6, 0.9));
    m.maps.set(
        MapKind::Diffuse,
        Some(map(
            &checker(8, 8, 2, [255, 0, 0, 255], [0, 255, 0, 255]),
            1.0,
        )),
    );
    let textured = s.add_material(m.clone());
    s.add_object(procedural::icosphere(1.2, 3), Mat4::IDENTITY, textured);
    let plain = {
        let mut p = s.clone();
        p.materials[0].maps = Default::default();
        p
    };
    check_textured("tex_no_uvs", &s, 160, 120);
    let a = fiatlux::reference::render(&s, 160, 120).unwrap();
    let b = fiatlux::reference::render(&plain, 160, 120).unwrap();
    assert!(
        a.color == b.color,
        "the reference applied a map without texture coordinates"
    );
    let mut r = gpu();
    let g = r.render(&s, 160, 120).unwrap();
    let h = r.render(&plain, 160, 120).unwrap();
    assert!(
        g.color == h.color,
        "the GPU applied a map without texture coordinates"
    );
}

#[test]
fn textured_obj_with_diffuse_specular_and_normal_maps() {
    // The tinyrenderer head: map_Kd, map_Ks and a tangent-space normal map from its MTL file.
    let Some(path) = common::shared_mesh("african_head/african_head_textured.obj") else {
        return;
    };
    let (mut scene, _) = Scene::from_obj(&path, 1.0).expect("load the textured head");
    let m = &scene.materials[0];
    for kind in [MapKind::Diffuse, MapKind::Specular, MapKind::Normal] {
        assert!(m.maps.get(kind).is_some(), "{kind:?} map missing");
    }
    for filter in [TextureFilter::Trilinear, TextureFilter::Anisotropic] {
        scene.texture_filter = filter;
        check_textured(&format!("tex_head_{}", filter.name()), &scene, 400, 400);
    }
}

#[test]
fn texels_beyond_one_binding_are_reached_by_address() {
    // 6000 x 6000 texels and their pyramid are 192 MB: more than lavapipe's 128 MiB binding.
    let side = 6000;
    let mut renderer = gpu();
    let binding = renderer.device().max_storage_buffer_range;
    if (side * side * 4) as u64 <= binding {
        eprintln!("skipping: this device's bindings hold the texture");
        return;
    }
    let texels = (0..side * side)
        .map(|i| {
            let (x, y) = (i % side, i / side);
            if (x / 500 + y / 500) % 2 == 0 {
                [220, 60, 40, 255]
            } else {
                [240, 240, 220, 255]
            }
        })
        .collect();
    let tex = Arc::new(Texture::from_rgba("large", side, side, texels).unwrap().0);
    let mut m = Material::plastic(Vec3::ONE);
    m.maps.set(MapKind::Diffuse, Some(map(&tex, 1.0)));
    let scene = floor_and_sphere(m, TextureFilter::Trilinear);
    let both = render_both(&mut renderer, "tex_large", &scene, 160, 120);
    assert!(
        renderer.last_frame_addressed(),
        "the large texture ran bound"
    );
    let off = both.want.colour_differences(&both.got, 2);
    assert!(
        both.agreement.coverage_px == 0 && off * 500 <= both.want.covered_pixels(),
        "{}: {off} px beyond 2/255",
        both.agreement
    );
    // With a budget below the texels, the scene is refused before anything is allocated.
    renderer.set_memory_budget(Some(64 << 20));
    let e = renderer.render(&scene, 160, 120).unwrap_err().to_string();
    assert!(e.contains("MiB"), "{e}");
}
