//! The pbr shading model (glTF 2.0's metallic-roughness BRDF): the reference's equation against
//! an independent evaluation of the specification's Appendix B on an exact sphere, and the GPU
//! against the reference on a grid of metals and dielectrics under every light type.

mod common;

use fiatlux::reference::Illumination;
use fiatlux::scene::{procedural, Camera, Light, Material, Pbr, Scene, Shading};
use glam::{DVec3, Mat4, Vec3};
use std::f64::consts::PI;

/// A pbr material of base colour `base`.
fn pbr(base: Vec3, metallic: f32, roughness: f32) -> Material {
    Material {
        shading: Shading::Pbr,
        ambient: base * 0.2,
        pbr: Pbr {
            base_color: base,
            metallic,
            roughness,
            emission: Vec3::ZERO,
        },
        ..Material::default()
    }
}

/// The lights of the checks: a point, a spot and a directional light.
fn lights() -> Vec<Light> {
    vec![
        // Its range ends just beyond the sphere: the window's fall shows across it.
        Light::point(
            Vec3::new(2.0, 3.0, 3.0),
            Vec3::new(1.0, 0.9, 0.8),
            Vec3::new(1.0, 0.05, 0.02),
        )
        .with_range(5.0),
        Light::spot(
            Vec3::new(-2.0, 3.0, 2.0),
            Vec3::new(0.5, -1.0, -0.5),
            0.7,
            4.0,
            Vec3::splat(0.8),
            Vec3::new(1.0, 0.1, 0.0),
        ),
        Light::directional(Vec3::new(1.0, -1.0, -1.0), Vec3::splat(0.4)),
    ]
}

/// Appendix B of the glTF 2.0 specification, written from its text and not from the
/// renderers: f = mix(dielectric_brdf, metal_brdf, metallic) with
/// dielectric_brdf = fresnel_mix(0.04, diffuse_brdf, specular_brdf) and
/// metal_brdf = conductor_fresnel(base, specular_brdf), the GGX distribution and Smith's
/// height-correlated masking-shadowing G2 = 1 / (1 + Lambda(l) + Lambda(v)) with
/// Lambda = (sqrt(1 + alpha^2 tan^2) - 1) / 2, V = G2 / (4 |N.L| |N.V|).  Returns the
/// outgoing radiance pi f (N.L) E per unit of the light's I_p (the project's convention).
fn appendix_b(base: DVec3, metallic: f64, roughness: f64, n: DVec3, l: DVec3, v: DVec3) -> DVec3 {
    let alpha = roughness * roughness;
    let h = (l + v).normalize();
    let (nl, nv, nh, vh, lh) = (n.dot(l), n.dot(v), n.dot(h), v.dot(h), l.dot(h));
    let heaviside = |x: f64| if x > 0.0 { 1.0 } else { 0.0 };
    let d = alpha * alpha * heaviside(nh) / (PI * (nh * nh * (alpha * alpha - 1.0) + 1.0).powi(2));
    let lambda = |c: f64| {
        let c2 = c * c;
        let tan2 = (1.0 - c2) / c2;
        ((1.0 + alpha * alpha * tan2).sqrt() - 1.0) / 2.0
    };
    let g2 = heaviside(lh) * heaviside(vh) / (1.0 + lambda(nl.abs()) + lambda(nv.abs()));
    let visibility = g2 / (4.0 * nl.abs() * nv.abs());
    let specular_brdf = visibility * d;
    let diffuse_brdf = base / PI;
    let schlick = (1.0 - vh.abs()).powi(5);
    let metal = specular_brdf * (base + (DVec3::ONE - base) * schlick);
    let fresnel = 0.04 + (1.0 - 0.04) * schlick;
    let dielectric = diffuse_brdf * (1.0 - fresnel) + DVec3::splat(specular_brdf * fresnel);
    let f = dielectric * (1.0 - metallic) + metal * metallic;
    f * PI * nl
}

/// KHR_lights_punctual's range window at distance `d`: clamp(1 - (d / r)^4, 0, 1)^2.
fn window(d: f64, range: Option<f32>) -> f64 {
    range.map_or(1.0, |r| {
        let x = d / r as f64;
        (1.0 - x * x * x * x).clamp(0.0, 1.0).powi(2)
    })
}

/// The whole equation at point `p` with normal `n` for `m`, independently: ambient plus every
/// light's term with its attenuation and spot falloff, clamped.
fn expected(scene: &Scene, m: &Material, p: DVec3, n: DVec3) -> [f64; 3] {
    let eye = scene.camera.eye.as_dvec3();
    let v = (eye - p).normalize();
    let base = m.pbr.base_color.as_dvec3();
    let mut c = scene.ambient.as_dvec3() * m.ambient.as_dvec3() + m.pbr.emission.as_dvec3();
    for light in &scene.lights {
        let (l, f, intensity) = match *light {
            Light::Directional {
                direction,
                intensity,
            } => (-direction.as_dvec3().normalize(), 1.0, intensity),
            Light::Point {
                position,
                intensity,
                attenuation,
                range,
            } => {
                let to = position.as_dvec3() - p;
                let d = to.length();
                let a = attenuation.as_dvec3();
                let f = window(d, range) / (a.x + a.y * d + a.z * d * d);
                (to / d, f, intensity)
            }
            Light::Spot {
                position,
                direction,
                cutoff,
                exponent,
                intensity,
                attenuation,
                range,
            } => {
                let to = position.as_dvec3() - p;
                let d = to.length();
                let l = to / d;
                let cos = (-l).dot(direction.as_dvec3().normalize());
                if cos < (cutoff as f64).cos() {
                    continue;
                }
                let a = attenuation.as_dvec3();
                let f =
                    cos.powf(exponent as f64) * window(d, range) / (a.x + a.y * d + a.z * d * d);
                (l, f, intensity)
            }
        };
        if n.dot(l) <= 0.0 {
            continue;
        }
        let r = appendix_b(base, m.pbr.metallic as f64, m.pbr.roughness as f64, n, l, v);
        c += r * f * intensity.as_dvec3();
    }
    c.to_array().map(|x| x.clamp(0.0, 1.0))
}

#[test]
fn the_equation_matches_appendix_b_on_an_exact_sphere() {
    // Every pixel of a 128 x 128 view of the unit sphere: the ray's exact hit point and normal,
    // for metalness 0 .. 1 and roughness 0.1 .. 1, under three light types.
    let camera = Camera {
        eye: Vec3::new(0.3, 0.8, 4.0),
        target: Vec3::ZERO,
        fov_y: 40f32.to_radians(),
        ..Camera::default()
    };
    let mut scene = Scene::new(camera);
    scene.lights = lights();
    scene.ambient = Vec3::splat(0.1);
    let illumination = Illumination::new(&scene);
    let (w, h) = (128u32, 128u32);
    let inverse = scene.view_projection(w, h).as_dmat4().inverse();
    let eye = scene.camera.eye.as_dvec3();
    let mut worst = 0.0f64;
    let mut points = 0;
    for metallic in [0.0f32, 0.25, 0.5, 0.75, 1.0] {
        for roughness in [0.1f32, 0.3, 0.5, 0.8, 1.0] {
            let m = pbr(Vec3::new(0.9, 0.6, 0.2), metallic, roughness);
            for y in 0..h {
                for x in 0..w {
                    let ndc = glam::DVec4::new(
                        (x as f64 + 0.5) / w as f64 * 2.0 - 1.0,
                        (y as f64 + 0.5) / h as f64 * 2.0 - 1.0,
                        0.0,
                        1.0,
                    );
                    let near = inverse * ndc;
                    let dir = (near.truncate() / near.w - eye).normalize();
                    // |eye + t dir| = 1.
                    let b = eye.dot(dir);
                    let disc = b * b - (eye.length_squared() - 1.0);
                    if disc <= 0.0 {
                        continue;
                    }
                    let p = eye + dir * (-b - disc.sqrt());
                    let n = p.normalize();
                    let got = illumination.at(&m, p, n);
                    let want = expected(&scene, &m, p, n);
                    for k in 0..3 {
                        worst = worst.max((got[k] - want[k]).abs());
                    }
                    points += 1;
                }
            }
        }
    }
    eprintln!("{points} points: largest difference {:.3e} (of 1)", worst);
    assert!(points > 100_000);
    assert!(
        worst * 255.0 <= 1.0,
        "largest difference {worst} exceeds 1/255"
    );
    assert!(
        worst < 1e-9,
        "the two evaluations should agree to rounding: {worst}"
    );
}

#[test]
fn metals_and_dielectrics_alike_on_both_renderers() {
    // 5 x 4 spheres: metalness across, roughness down, with emission on one and two-sided
    // floor, under the three light types; then the same with 4 samples and shadows.
    let camera = Camera {
        eye: Vec3::new(0.0, 2.5, 9.0),
        target: Vec3::new(0.0, 0.0, 0.0),
        ..Camera::default()
    };
    let mut s = Scene::new(camera);
    s.lights = lights();
    s.ambient = Vec3::splat(0.1);
    let sphere = std::sync::Arc::new(procedural::uv_sphere(0.45, 32, 16));
    for (j, roughness) in [0.03f32, 0.25, 0.5, 1.0].into_iter().enumerate() {
        for i in 0..5 {
            let mut m = pbr(Vec3::new(0.95, 0.64, 0.54), i as f32 / 4.0, roughness);
            if i == 4 && j == 3 {
                m.pbr.emission = Vec3::new(0.3, 0.1, 0.0);
            }
            let m = s.add_material(m);
            let at = Vec3::new(i as f32 * 1.1 - 2.2, j as f32 * 1.1 - 1.6, 0.0);
            s.add_instance(&sphere, Mat4::from_translation(at), m);
        }
    }
    let floor = s.add_material(Material {
        two_sided: true,
        ..pbr(Vec3::new(0.5, 0.5, 0.55), 0.0, 0.6)
    });
    s.add_object(
        procedural::plane(10.0, 10.0, 4),
        Mat4::from_translation(Vec3::new(0.0, -2.2, 0.0)),
        floor,
    );
    let mut gpu = common::gpu();
    let a = common::check_with(&mut gpu, "pbr_grid", &s, 320, 240, common::Bounds::USUAL).agreement;
    assert!(a.colour_px > 10_000, "{a}");
    s.antialias.samples = 4;
    s.shadows.set(0, true);
    s.shadows.set(2, true);
    common::check_with(
        &mut gpu,
        "pbr_grid_4spp_shadows",
        &s,
        320,
        240,
        common::Bounds::USUAL,
    );
}
