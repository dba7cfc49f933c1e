//! A scene built in code: procedural meshes, materials with each shading model, and one light
//! of each kind (ambient, point, spot, directional), rendered with the compute path.
//!
//! ```sh
//! cargo run --release --example custom_scene -- [OUT.png]
//! ```

use fiatlux::glam::{Mat4, Quat, Vec3, Vec4};
use fiatlux::scene::{procedural, Camera, Light, Material, Scene, Shading};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "custom_scene.png".into());

    let mut scene = Scene::new(Camera {
        eye: Vec3::new(0.0, 2.5, 7.0),
        target: Vec3::new(0.0, 0.5, 0.0),
        ..Camera::default()
    });
    scene.ambient = Vec3::splat(0.25);
    scene.background = Vec4::new(0.05, 0.05, 0.08, 1.0);

    let floor = scene.add_material(Material::matte(Vec3::new(0.6, 0.6, 0.6)));
    let phong = scene.add_material(Material::plastic(Vec3::new(0.8, 0.2, 0.15)));
    let gouraud = scene.add_material(Material {
        shading: Shading::Gouraud,
        ..Material::metal(Vec3::new(0.9, 0.75, 0.3))
    });
    let toon = scene.add_material(Material {
        shading: Shading::Toon { bands: 4 },
        ..Material::plastic(Vec3::new(0.2, 0.5, 0.9))
    });
    let flat = scene.add_material(Material {
        shading: Shading::Flat,
        ..Material::matte(Vec3::new(0.3, 0.8, 0.35))
    });

    scene.add_object(procedural::plane(8.0, 8.0, 8), Mat4::IDENTITY, floor);
    scene.add_object(
        procedural::uv_sphere(0.7, 48, 24),
        Mat4::from_translation(Vec3::new(-1.8, 0.7, 0.0)),
        phong,
    );
    scene.add_object(
        procedural::torus(0.55, 0.2, 48, 24),
        Mat4::from_scale_rotation_translation(
            Vec3::ONE,
            Quat::from_rotation_x(1.0),
            Vec3::new(0.0, 0.75, 0.0),
        ),
        gouraud,
    );
    scene.add_object(
        procedural::icosphere(0.6, 2),
        Mat4::from_translation(Vec3::new(1.8, 0.6, 0.0)),
        toon,
    );
    scene.add_object(
        procedural::cube(0.8),
        Mat4::from_translation(Vec3::new(0.0, 0.4, 1.8)),
        flat,
    );

    // Point: attenuation 1 / (1 + 0.05 d^2).
    scene.lights.push(Light::point(
        Vec3::new(-3.0, 4.0, 3.0),
        Vec3::new(1.0, 0.95, 0.9),
        Vec3::new(1.0, 0.0, 0.05),
    ));
    // Spot: a 25-degree cone pointing down at the torus, soft falloff exponent 8.
    scene.lights.push(Light::spot(
        Vec3::new(0.0, 5.0, 0.5),
        Vec3::new(0.0, -1.0, -0.1),
        25f32.to_radians(),
        8.0,
        Vec3::splat(1.2),
        Vec3::new(1.0, 0.0, 0.0),
    ));
    // Directional: a cool fill light from the right, no attenuation.
    scene.lights.push(Light::directional(
        Vec3::new(-1.0, -1.0, -0.5),
        Vec3::new(0.3, 0.35, 0.5),
    ));

    let mut gpu = fiatlux::gpu::GpuRenderer::new()?;
    let frame = gpu.render(&scene, 800, 450)?;
    frame.color.save(&out)?;
    println!(
        "{} triangles, {} pixels shaded, GPU {:.2} ms -> {out}",
        frame.stats.triangles_in,
        frame.stats.pixels_shaded,
        frame.stats.gpu_ms.unwrap_or(f64::NAN)
    );
    Ok(())
}
