//! Ready-made scenes: the default scene, and framing and lighting for a loaded mesh.

use super::*;

/// The default light rig for a mesh framed by [`Scene::from_obj`]: a key, a fill and a rim
/// light placed around the bounding sphere, attenuated so that they are ~1 at the surface.
pub fn light_rig(center: Vec3, radius: f32, view_dir: Vec3) -> Vec<Light> {
    let back = -view_dir.normalize();
    let side = back.cross(Vec3::Y).normalize_or(Vec3::X);
    let att = Vec3::new(1.0, 0.0, 0.1 / (radius * radius));
    vec![
        Light::point(
            center + (back * 2.0 + side * 1.5 + Vec3::Y * 2.0) * radius,
            Vec3::new(1.0, 0.95, 0.9) * 1.6,
            att,
        ),
        Light::point(
            center + (back * 2.0 - side * 2.0 + Vec3::Y * 0.5) * radius,
            Vec3::new(0.6, 0.65, 0.8) * 0.9,
            att,
        ),
        Light::point(
            center + (-back * 2.5 + Vec3::Y * 1.5) * radius,
            Vec3::splat(0.8),
            att,
        ),
    ]
}

impl Scene {
    /// The built-in default scene: a plastic sphere, a metal-like torus and a matte cube on a
    /// matte floor, under ambient light and three point lights.
    pub fn default_scene() -> Scene {
        let camera = Camera {
            eye: Vec3::new(0.0, 2.2, 6.5),
            target: Vec3::new(0.0, 0.4, 0.0),
            up: Vec3::Y,
            fov_y: 40f32.to_radians(),
            near: 0.1,
            far: 50.0,
        };
        let mut s = Scene::new(camera);
        s.ambient = Vec3::splat(0.25);
        let floor = s.add_material(Material::matte(Vec3::new(0.55, 0.55, 0.5)));
        let red = s.add_material(Material::plastic(Vec3::new(0.85, 0.12, 0.1)));
        let gold = s.add_material(Material::metal(Vec3::new(1.0, 0.78, 0.34)));
        let blue = s.add_material(Material::matte(Vec3::new(0.2, 0.35, 0.8)));
        s.add_object(
            procedural::plane(12.0, 12.0, 8),
            Mat4::from_translation(Vec3::new(0.0, -0.6, 0.0)),
            floor,
        );
        s.add_object(
            procedural::uv_sphere(0.8, 64, 32),
            Mat4::from_translation(Vec3::new(-1.6, 0.2, 0.0)),
            red,
        );
        s.add_object(
            procedural::torus(0.7, 0.25, 64, 24),
            Mat4::from_translation(Vec3::new(0.6, 0.1, -0.4))
                * Mat4::from_rotation_x(1.1)
                * Mat4::from_rotation_z(0.3),
            gold,
        );
        s.add_object(
            procedural::cube(0.9),
            Mat4::from_translation(Vec3::new(1.9, -0.15, 0.9)) * Mat4::from_rotation_y(0.6),
            blue,
        );
        let att = Vec3::new(1.0, 0.02, 0.01);
        s.lights = vec![
            Light::point(Vec3::new(-3.0, 4.0, 4.0), Vec3::new(1.0, 0.95, 0.85), att),
            Light::point(Vec3::new(4.0, 3.0, 2.0), Vec3::new(0.45, 0.5, 0.7), att),
            Light::point(Vec3::new(0.0, 2.5, -4.0), Vec3::splat(0.5), att),
        ];
        s
    }

    /// Loads an OBJ (+ MTL) file and frames it: the camera looks at the mesh's bounding sphere
    /// and [`light_rig`] lights it.  Returns the scene and the loader's warnings.  Normals are
    /// as [`obj::load_obj`] gives them: the file's own, else angle-weighted (use
    /// [`obj::load_obj_with`] and build the scene yourself for another [`obj::LoadOptions`]).
    ///
    /// ```no_run
    /// let (scene, warnings) = fiatlux::scene::Scene::from_obj("bunny.obj".as_ref(), 16.0 / 9.0)?;
    /// # Ok::<(), fiatlux::Error>(())
    /// ```
    pub fn from_obj(path: &std::path::Path, aspect: f32) -> Result<(Scene, Vec<String>)> {
        let model = obj::load_obj(path)?;
        let mut scene = Scene::new(Camera::default());
        scene.materials = model.materials;
        let default_material = scene.add_material(Material::default());
        for (mesh, material) in model.meshes {
            scene.add_object(mesh, Mat4::IDENTITY, material.unwrap_or(default_material));
        }
        let (center, radius) = scene.bounding_sphere().ok_or_else(|| Error::Load {
            path: path.to_path_buf(),
            message: "no vertices".into(),
        })?;
        let dir = views::MESH_VIEW_DIRECTION;
        scene.camera = Camera::framing(center, radius, dir, aspect);
        scene.lights = light_rig(center, radius, dir);
        Ok((scene, model.warnings))
    }
}
