//! The scenes of the shadow tests, shared by the library's differential tests
//! (tests/shadows.rs) and the command line's tests against exact ray-cast shadows
//! (cli/tests/shadow_error.rs).
#![allow(dead_code)]

use fiatlux::scene::{procedural, Camera, Light, Material, Scene};
use glam::{Mat4, Vec3};

/// Image size of the shadow tests.
pub const W: u32 = 200;
/// Image height of the shadow tests.
pub const H: u32 = 150;

/// A matte floor 8 wide at y = 0, a plastic sphere of radius 0.7 whose lowest point is at
/// height `gap` (0: touching the floor), lit by `light` (which casts shadows, 512-texel maps)
/// and an ambient term.
pub fn floor_and_sphere(light: Light, gap: f32) -> Scene {
    let mut s = Scene::new(Camera {
        eye: Vec3::new(0.0, 3.5, 5.0),
        target: Vec3::new(0.0, 0.3, 0.0),
        up: Vec3::Y,
        fov_y: 45f32.to_radians(),
        near: 0.1,
        far: 50.0,
        ortho_half_height: None,
    });
    s.ambient = Vec3::splat(0.2);
    let floor = s.add_material(Material::matte(Vec3::new(0.7, 0.7, 0.65)));
    let ball = s.add_material(Material::plastic(Vec3::new(0.8, 0.2, 0.1)));
    s.add_object(procedural::plane(8.0, 8.0, 4), Mat4::IDENTITY, floor);
    s.add_object(
        procedural::uv_sphere(0.7, 48, 24),
        Mat4::from_translation(Vec3::new(0.0, 0.7 + gap, 0.0)),
        ball,
    );
    s.lights = vec![light];
    s.shadows.set_all(1, true);
    s.shadows.map_size = 512;
    s
}

/// A spot light from above, aimed at the floor's centre.
pub fn spot() -> Light {
    Light::spot(
        Vec3::new(1.5, 4.0, 1.0),
        Vec3::new(-1.5, -4.0, -1.0),
        0.6,
        2.0,
        Vec3::splat(1.2),
        Vec3::X,
    )
}

/// A directional light from above, at a slant.
pub fn directional() -> Light {
    Light::directional(Vec3::new(-1.0, -2.0, -0.7), Vec3::splat(0.9))
}

/// A point light above the scene, beside the sphere.
pub fn point() -> Light {
    Light::point(
        Vec3::new(1.2, 2.2, 0.8),
        Vec3::splat(1.3),
        Vec3::new(1.0, 0.0, 0.02),
    )
}

/// [`floor_and_sphere`] lit by [`point`] with a cube beside the sphere, the light between
/// them: its shadows fall through several cube faces.
pub fn point_and_cube() -> Scene {
    let mut s = floor_and_sphere(point(), 0.4);
    let m = s.add_material(Material::matte(Vec3::new(0.2, 0.4, 0.8)));
    s.add_object(
        procedural::cube(0.8),
        Mat4::from_translation(Vec3::new(2.3, 0.4, 1.4)),
        m,
    );
    s
}

/// The floor of [`floor_and_sphere`] under [`directional`] light with an open, two-sided
/// sheet tilted over it, seen partly from below: it casts a shadow whichever side faces the
/// light, and its back receives none from itself.
pub fn two_sided_sheet() -> Scene {
    let mut s = floor_and_sphere(directional(), 0.4);
    s.objects.truncate(1);
    let m = s.add_material(Material {
        two_sided: true,
        ..Material::plastic(Vec3::new(0.3, 0.8, 0.3))
    });
    s.add_object(
        procedural::plane(1.6, 1.6, 2),
        Mat4::from_translation(Vec3::new(0.0, 1.0, 0.5)) * Mat4::from_rotation_x(2.6),
        m,
    );
    s
}
