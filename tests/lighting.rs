//! Every light type and shading model, GPU against the CPU reference (same bounds as the
//! other differential tests: identical coverage, visibility up to ties, colour within 1/255).

mod common;

use common::Bounds;

use fiatlux::scene::{procedural, Camera, Light, Material, Scene, Shading};
use glam::Vec3;

/// A coarse sphere over a floor, with the given lights and shading model.
fn scene(lights: Vec<Light>, shading: Shading, blinn: bool) -> Scene {
    let camera = Camera {
        eye: Vec3::new(0.0, 1.5, 5.0),
        target: Vec3::new(0.0, 0.3, 0.0),
        ..Camera::default()
    };
    let mut s = Scene::new(camera);
    s.ambient = Vec3::splat(0.15);
    let with = |m: Material| Material {
        shading,
        blinn,
        ..m
    };
    common::add_placed(
        &mut s,
        procedural::uv_sphere(1.0, 16, 8),
        Vec3::new(0.0, 0.5, 0.0),
        with(Material::plastic(common::BALL)),
    );
    common::add_floor(&mut s, 8.0, with(Material::matte(common::FLOOR)));
    s.lights = lights;
    s
}

fn point() -> Light {
    Light::point(
        Vec3::new(2.0, 3.0, 3.0),
        Vec3::new(1.0, 0.9, 0.8),
        Vec3::new(1.0, 0.05, 0.02),
    )
}

#[test]
fn ambient_only() {
    common::check(
        "ambient_only",
        &scene(vec![], Shading::Phong, false),
        320,
        240,
    );
}

#[test]
fn point_light() {
    common::check(
        "point_light",
        &scene(vec![point()], Shading::Phong, false),
        320,
        240,
    );
}

#[test]
fn spot_light() {
    let spot = Light::spot(
        Vec3::new(0.0, 4.0, 1.0),
        Vec3::new(0.0, -1.0, -0.2),
        25f32.to_radians(),
        8.0,
        Vec3::splat(1.5),
        Vec3::new(1.0, 0.0, 0.0),
    );
    let s = scene(vec![spot], Shading::Phong, false);
    let mut gpu = common::gpu();
    common::check_with(&mut gpu, "spot_light", &s, 320, 240, Bounds::USUAL);
    // The cone lights the floor under it and leaves the far corners to ambient light.
    let f = gpu.render(&s, 320, 240).unwrap();
    let lum = |x: u32, y: u32| {
        f.color.get_pixel(x, y).0[..3]
            .iter()
            .map(|&c| c as u32)
            .sum::<u32>()
    };
    assert!(lum(160, 225) > lum(5, 235) + 30, "spot cone not visible");
}

#[test]
fn directional_light() {
    let sun = Light::directional(Vec3::new(-1.0, -2.0, -1.0), Vec3::new(0.9, 0.9, 0.8));
    common::check(
        "directional_light",
        &scene(vec![sun], Shading::Phong, false),
        320,
        240,
    );
}

#[test]
fn every_shading_model_with_every_light() {
    let lights = vec![
        point(),
        Light::spot(
            Vec3::new(-2.0, 3.0, 2.0),
            Vec3::new(0.5, -1.0, -0.5),
            0.5,
            4.0,
            Vec3::splat(0.8),
            Vec3::new(1.0, 0.1, 0.0),
        ),
        Light::directional(Vec3::new(1.0, -1.0, -1.0), Vec3::splat(0.4)),
    ];
    let mut gpu = common::gpu();
    for shading in Shading::ALL {
        for blinn in [false, true] {
            let name = format!("{}{}", shading.name(), if blinn { "_blinn" } else { "" });
            common::check_with(
                &mut gpu,
                &name,
                &scene(lights.clone(), shading, blinn),
                320,
                240,
                Bounds::USUAL,
            );
        }
    }
}

#[test]
fn flat_shading_gives_one_colour_per_triangle() {
    let s = scene(vec![point()], Shading::Flat, false);
    let f = common::gpu().render(&s, 320, 240).unwrap();
    let mut colour_of = std::collections::HashMap::new();
    for (i, &t) in f.triangle.iter().enumerate() {
        if t == fiatlux::abi::NO_TRIANGLE {
            continue;
        }
        let c = f.color.as_raw()[i * 4..i * 4 + 4].to_vec();
        assert_eq!(
            colour_of.entry(t).or_insert_with(|| c.clone()),
            &c,
            "triangle {t}"
        );
    }
    assert!(colour_of.len() > 50);
}

#[test]
fn gouraud_misses_the_highlight_that_phong_catches() {
    // A light whose highlight falls inside a large triangle of a coarse sphere.
    let light = vec![Light::point(
        Vec3::new(0.3, 2.0, 4.0),
        Vec3::ONE,
        Vec3::new(1.0, 0.0, 0.0),
    )];
    let mut gpu = common::gpu();
    let mut peak = |shading| {
        let mut s = scene(light.clone(), shading, false);
        s.materials[0].shininess = 200.0;
        let f = gpu.render(&s, 320, 240).unwrap();
        f.color.pixels().map(|p| p.0[1] as u32).max().unwrap()
    };
    let (phong, gouraud) = (peak(Shading::Phong), peak(Shading::Gouraud));
    eprintln!("brightest green: phong {phong}, gouraud {gouraud}");
    assert!(phong > gouraud + 20, "phong {phong} vs gouraud {gouraud}");
}

#[test]
fn hundreds_of_lights_without_rebuilding_shaders() {
    let lights: Vec<Light> = (0..300)
        .map(|i| {
            let a = i as f32 * 0.37;
            Light::point(
                Vec3::new(4.0 * a.cos(), 1.0 + (i % 7) as f32 * 0.5, 4.0 * a.sin()),
                Vec3::splat(0.01),
                Vec3::new(1.0, 0.0, 0.05),
            )
        })
        .collect();
    let mut gpu = common::gpu();
    common::check_with(
        &mut gpu,
        "few_lights",
        &scene(lights[..3].to_vec(), Shading::Phong, false),
        160,
        120,
        Bounds::USUAL,
    );
    common::check_with(
        &mut gpu,
        "300_lights",
        &scene(lights, Shading::Phong, false),
        160,
        120,
        Bounds::USUAL,
    );
}

#[test]
fn lights_with_a_range_fade_to_nothing_at_it() {
    // A point and a spot light whose ranges end inside the scene: the window
    // clamp(1 - (d/r)^4, 0, 1)^2 falls across the floor on both renderers, and beyond the
    // ranges only the ambient term is left.
    let lights = vec![
        point().with_range(4.5),
        Light::spot(
            Vec3::new(-2.0, 3.0, 2.0),
            Vec3::new(0.5, -1.0, -0.5),
            0.6,
            2.0,
            Vec3::splat(0.8),
            Vec3::new(1.0, 0.0, 0.0),
        )
        .with_range(4.0),
    ];
    let mut gpu = common::gpu();
    for shading in [Shading::Phong, Shading::Pbr] {
        let s = scene(lights.clone(), shading, false);
        let both = common::check_with(
            &mut gpu,
            &format!("range_{}", shading.name()),
            &s,
            320,
            240,
            Bounds::USUAL,
        );
        // Somewhere on the floor every light is out of reach: there the colour is ambient only.
        let ambient = scene(vec![], shading, false);
        let dark = fiatlux::reference::render(&ambient, 320, 240).unwrap();
        let same = both
            .want
            .color
            .pixels()
            .zip(dark.color.pixels())
            .zip(&both.want.triangle)
            .filter(|((a, b), &t)| t != fiatlux::abi::NO_TRIANGLE && a == b)
            .count();
        assert!(same > 1000, "{same} covered pixels beyond every range");
    }
}
