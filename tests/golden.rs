//! Golden images of canonical scenes.  The CPU reference must reproduce each image in
//! tests/golden/ byte for byte; the GPU path is held to the reference by the differential
//! bounds.  `FIATLUX_BLESS=1 cargo test --test golden` rewrites the images (review them by eye).

mod common;

use common::lecture;
use fiatlux::reference::Reference;
use fiatlux::scene::{procedural, Camera, Light, Material, Scene, Shading, Wireframe};
use glam::{Mat4, Vec3};
use std::path::PathBuf;

const W: u32 = 240;
const H: u32 = 135;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Renders `scene` with the reference, compares it with tests/golden/<name>.png exactly, then
/// checks the GPU against the reference.
fn golden(name: &str, scene: &Scene) {
    let frame = Reference::new(scene, W, H).unwrap().render();
    let path = root().join("tests/golden").join(format!("{name}.png"));
    if std::env::var("FIATLUX_BLESS").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        frame.color.save(&path).unwrap();
    }
    let want = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with FIATLUX_BLESS=1)", path.display()))
        .to_rgba8();
    if want.as_raw() != frame.color.as_raw() {
        let dir = common::output_dir(&format!("golden_{name}"));
        std::fs::create_dir_all(&dir).unwrap();
        frame.color.save(dir.join("reference.png")).unwrap();
        panic!(
            "{name}: the reference no longer matches {}; new image in {}",
            path.display(),
            dir.display()
        );
    }
    common::check(name, scene, W, H);
}

#[test]
fn lecture_sequence_wireframe_ambient_diffuse_specular() {
    for step in ["wireframe", "ambient", "diffuse", "specular"] {
        golden(&format!("lecture_{step}"), &lecture(step));
    }
}

#[test]
fn specular_coefficient_sweep() {
    for ks in [0.0f32, 0.3, 0.9] {
        let mut s = lecture("specular");
        for m in &mut s.materials {
            m.specular = Vec3::splat(ks);
        }
        golden(&format!("ks_{ks:.1}"), &s);
    }
}

#[test]
fn shininess_sweep() {
    for n in [2.0f32, 20.0, 200.0] {
        let mut s = lecture("specular");
        for m in &mut s.materials {
            m.shininess = n;
        }
        golden(&format!("n_{n}"), &s);
    }
}

/// A Cornell box: a closed room of two-sided walls (red left, green right, white floor, back
/// and ceiling) with a tall and a short block, lit by one point light under the ceiling
/// (shadows from it if `shadows`), seen through the open front.
fn cornell_box(shadows: bool) -> Scene {
    use std::f32::consts::{FRAC_PI_2, PI};
    let mut s = Scene::new(Camera {
        eye: Vec3::new(0.0, 0.0, 3.6),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y: 38f32.to_radians(),
        near: 0.1,
        far: 20.0,
        ortho_half_height: None,
    });
    s.ambient = Vec3::splat(0.15);
    s.background = glam::Vec4::new(0.0, 0.0, 0.0, 1.0);
    let wall = |s: &mut Scene, c: Vec3| {
        let mut m = Material::matte(c);
        m.two_sided = true;
        s.add_material(m)
    };
    let white = wall(&mut s, Vec3::new(0.75, 0.75, 0.72));
    let red = wall(&mut s, Vec3::new(0.75, 0.12, 0.1));
    let green = wall(&mut s, Vec3::new(0.15, 0.6, 0.15));
    let blocks = s.add_material(Material::plastic(Vec3::new(0.8, 0.8, 0.75)));
    let side = |t: Vec3, r: Mat4| Mat4::from_translation(t) * r;
    let walls = [
        (side(-Vec3::Y, Mat4::IDENTITY), white),
        (side(Vec3::Y, Mat4::from_rotation_x(PI)), white),
        (side(-Vec3::Z, Mat4::from_rotation_x(FRAC_PI_2)), white),
        (side(-Vec3::X, Mat4::from_rotation_z(-FRAC_PI_2)), red),
        (side(Vec3::X, Mat4::from_rotation_z(FRAC_PI_2)), green),
    ];
    for (t, m) in walls {
        s.add_object(procedural::plane(2.0, 2.0, 4), t, m);
    }
    s.add_object(
        procedural::cube(1.0),
        Mat4::from_translation(Vec3::new(-0.35, -0.4, -0.3))
            * Mat4::from_rotation_y(0.3)
            * Mat4::from_scale(Vec3::new(0.55, 1.2, 0.55)),
        blocks,
    );
    s.add_object(
        procedural::cube(0.6),
        Mat4::from_translation(Vec3::new(0.4, -0.7, 0.35)) * Mat4::from_rotation_y(-0.3),
        blocks,
    );
    s.lights = vec![Light::point(
        Vec3::new(0.0, 0.8, 0.2),
        Vec3::splat(1.2),
        Vec3::new(1.0, 0.0, 0.25),
    )];
    s.shadows.set_all(1, shadows);
    s
}

#[test]
fn shadows_beside_their_shadowless_versions() {
    golden("lecture_shadows", &lecture("shadows"));
    golden("cornell_point", &cornell_box(false));
    golden("cornell_point_shadows", &cornell_box(true));
}

#[test]
fn each_light_type() {
    let lights = [
        (
            "point",
            Light::point(
                Vec3::new(-3.0, 4.0, 4.0),
                Vec3::ONE,
                Vec3::new(1.0, 0.0, 0.01),
            ),
        ),
        (
            "spot",
            common::lecture_spot(Vec3::splat(1.4), Vec3::new(1.0, 0.0, 0.0)),
        ),
        (
            "directional",
            Light::directional(Vec3::new(1.0, -1.5, -1.0), Vec3::splat(0.9)),
        ),
    ];
    for (name, light) in lights {
        let mut s = lecture("specular");
        s.lights = vec![light];
        golden(&format!("light_{name}"), &s);
    }
}

#[test]
fn each_shading_model() {
    for shading in Shading::ALL {
        let mut s = lecture("specular");
        for m in &mut s.materials {
            m.shading = shading;
        }
        golden(&format!("shading_{}", shading.name()), &s);
    }
}

#[test]
fn gouraud_against_phong_on_a_coarse_sphere() {
    for shading in [Shading::Gouraud, Shading::Phong] {
        let mut s = lecture("specular");
        s.objects.truncate(1);
        s.objects[0].mesh = fiatlux::scene::procedural::uv_sphere(0.9, 10, 6).into();
        for m in &mut s.materials {
            m.shading = shading;
            m.shininess = 80.0;
        }
        golden(&format!("coarse_sphere_{}", shading.name()), &s);
    }
}

#[test]
fn wireframe_over_each_shading_model() {
    for shading in [Shading::Flat, Shading::Phong] {
        let mut s = lecture("specular");
        for m in &mut s.materials {
            m.shading = shading;
        }
        s.wireframe = Some(Wireframe {
            width: 1.0,
            color: Vec3::ZERO,
            alone: false,
        });
        golden(&format!("wireframe_over_{}", shading.name()), &s);
    }
}

mod textured {
    //! Textured scenes (docs/textures.md), with procedural textures except Spot's.
    use super::golden;
    use crate::common::{lit, shared_mesh};
    use fiatlux::scene::texture::{Texture, TextureCache};
    use fiatlux::scene::{procedural, Camera, MapKind, Material, Scene, TextureFilter, TextureMap};
    use glam::{Mat4, Vec2, Vec3};
    use std::sync::Arc;

    /// A `side` x `side` texture whose texel (x, y) is `f(x / side, y / side)`.
    fn texture(side: u32, f: impl Fn(f32, f32) -> [u8; 4]) -> Arc<Texture> {
        let mut texels = Vec::new();
        for y in 0..side {
            for x in 0..side {
                texels.push(f(
                    (x as f32 + 0.5) / side as f32,
                    (y as f32 + 0.5) / side as f32,
                ));
            }
        }
        Arc::new(
            Texture::from_rgba("procedural", side, side, texels)
                .unwrap()
                .0,
        )
    }

    fn checker_floor(filter: TextureFilter) -> Scene {
        let mut s = lit(Camera {
            eye: Vec3::new(0.0, 0.6, 3.0),
            target: Vec3::new(0.0, 0.3, -4.0),
            far: 300.0,
            ..Camera::default()
        });
        s.texture_filter = filter;
        let board = texture(64, |u, v| {
            if ((u * 8.0) as u32 + (v * 8.0) as u32).is_multiple_of(2) {
                [235, 235, 235, 255]
            } else {
                [30, 30, 40, 255]
            }
        });
        let mut m = Material::matte(Vec3::ONE);
        m.maps.set(
            MapKind::Diffuse,
            Some(TextureMap {
                scale: Vec2::splat(20.0),
                ..TextureMap::new(board)
            }),
        );
        let m = s.add_material(m);
        s.add_object(
            procedural::plane(200.0, 200.0, 16),
            Mat4::from_translation(Vec3::new(0.0, 0.0, -95.0)),
            m,
        );
        s
    }

    #[test]
    fn checkerboard_floor_nearest_against_trilinear() {
        for filter in [TextureFilter::Nearest, TextureFilter::Trilinear] {
            golden(
                &format!("checker_{}", filter.name()),
                &checker_floor(filter),
            );
        }
    }

    #[test]
    fn bump_mapped_sphere() {
        let mut s = lit(Camera::default());
        // Round dimples on a grid: the height falls towards each cell's centre.
        let dimples = texture(128, |u, v| {
            let (cu, cv) = ((u * 16.0).fract() - 0.5, (v * 8.0).fract() - 0.5);
            let r = (cu * cu + cv * cv).sqrt();
            let h = if r < 0.35 { r / 0.35 } else { 1.0 };
            let g = (h * 255.0) as u8;
            [g, g, g, 255]
        });
        let mut m = Material::plastic(Vec3::new(0.85, 0.55, 0.2));
        m.maps.set(
            MapKind::Bump,
            Some(TextureMap {
                strength: 1.5,
                ..TextureMap::new(dimples)
            }),
        );
        let m = s.add_material(m);
        s.add_object(procedural::uv_sphere(1.5, 96, 48), Mat4::IDENTITY, m);
        golden("bump_sphere", &s);
    }

    #[test]
    fn normal_mapped_plane() {
        let mut s = lit(Camera {
            eye: Vec3::new(0.0, 3.0, 3.0),
            target: Vec3::ZERO,
            ..Camera::default()
        });
        // Domes: tangent-space normals of a hemisphere in each cell, flat between.
        let domes = texture(128, |u, v| {
            let (cu, cv) = ((u * 4.0).fract() - 0.5, (v * 4.0).fract() - 0.5);
            let (x, y) = (cu / 0.4, -cv / 0.4);
            let r2 = x * x + y * y;
            let n = if r2 < 1.0 {
                Vec3::new(x, y, (1.0 - r2).sqrt())
            } else {
                Vec3::Z
            };
            let c = (n * 0.5 + 0.5) * 255.0;
            [c.x as u8, c.y as u8, c.z as u8, 255]
        });
        let mut m = Material::plastic(Vec3::new(0.3, 0.55, 0.85));
        m.maps.set(MapKind::Normal, Some(TextureMap::new(domes)));
        let m = s.add_material(m);
        s.add_object(procedural::plane(4.0, 4.0, 1), Mat4::IDENTITY, m);
        golden("normal_plane", &s);
    }

    #[test]
    fn spot_with_its_texture() {
        let (Some(obj), Some(png)) = (
            shared_mesh("spot/spot_triangulated.obj"),
            shared_mesh("spot/spot_texture.png"),
        ) else {
            return;
        };
        let (mut s, _) = Scene::from_obj(&obj, super::W as f32 / super::H as f32).unwrap();
        // Seen from the front and her side, with the coat turned towards the camera.
        for o in &mut s.objects {
            o.transform = Mat4::from_rotation_y(0.6) * o.transform;
        }
        s.camera.eye = s.camera.target
            + (s.camera.eye - s.camera.target).length() * Vec3::new(-0.5, 0.25, -1.0).normalize();
        let texture = TextureCache::new().load(&png, &mut Vec::new()).unwrap();
        for m in &mut s.materials {
            m.maps
                .set(MapKind::Diffuse, Some(TextureMap::new(texture.clone())));
        }
        golden("spot_textured", &s);
    }
}

#[test]
fn anti_aliased_at_4_and_16_samples() {
    // The lecture's specular scene: the silhouettes and the floor's far edge are where the
    // samples show.
    for samples in [4, 16] {
        let mut s = lecture("specular");
        s.antialias.samples = samples;
        golden(&format!("lecture_specular_{samples}x"), &s);
    }
}
