//! Ready-made scenes: the default scene, framing and lighting for a loaded mesh, and the
//! scenes of the benchmark: its default set ([`default_set`], built by [`load`]), the icosphere
//! of its sweep ([`sweep_scene`]), the scene of its ablation ([`away_scene`]), the torus of its scaling
//! ([`scaling_torus`]) and the ring of
//! lights that replaces a scene's own ([`ring_lights`]).  They are plain scene descriptions,
//! so the tests use them as fixtures without the benchmark.

use super::*;
use std::path::{Path, PathBuf};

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
        // The key light casts shadows.
        s.shadows.set(0, true);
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
        scene
            .frame_bounding_sphere(views::MESH_VIEW_DIRECTION, aspect)
            .ok_or_else(|| Error::Load {
                path: path.to_path_buf(),
                message: "no vertices".into(),
            })?;
        Ok((scene, model.warnings))
    }

    /// Frames the scene's bounding sphere for an image of aspect `aspect`: the camera looks at
    /// it along `view_dir` (from eye to centre, [`Camera::framing`]) and [`light_rig`] lights
    /// it.  Returns the sphere, or `None`, leaving the scene as it is, when it has no vertices.
    ///
    /// ```
    /// use fiatlux::scene::{procedural, Camera, Material, Scene};
    /// let mut scene = Scene::new(Camera::default());
    /// let m = scene.add_material(Material::default());
    /// scene.add_object(procedural::cube(2.0), glam::Mat4::IDENTITY, m);
    /// let (center, _) = scene.frame_bounding_sphere(-glam::Vec3::Z, 16.0 / 9.0).unwrap();
    /// assert_eq!(scene.camera.target, center);
    /// assert_eq!(scene.lights.len(), 3);
    /// ```
    pub fn frame_bounding_sphere(&mut self, view_dir: Vec3, aspect: f32) -> Option<(Vec3, f32)> {
        let (center, radius) = self.bounding_sphere()?;
        self.camera = Camera::framing(center, radius, view_dir, aspect);
        self.lights = light_rig(center, radius, view_dir);
        Some((center, radius))
    }
}

/// Where a scene of the set comes from.
#[derive(Clone, Debug)]
pub enum SceneSource {
    /// [`Scene::default_scene`].
    Default,
    /// 8 x 8 icospheres (level 3) on a grid.
    SphereGrid,
    /// 100,000 independent two-sided triangles.
    TriangleSoup,
    /// An OBJ or scene file.
    File(PathBuf),
}

/// A scene of the benchmark set and the resolution it is rendered at.
#[derive(Clone, Debug)]
pub struct SceneSpec {
    /// Name in the records.
    pub name: String,
    /// Where it comes from.
    pub source: SceneSource,
    /// Default image size.
    pub size: (u32, u32),
}

impl SceneSpec {
    /// A mesh or scene file, named after its file stem, rendered at `size` by default.
    pub fn file(path: &Path, size: (u32, u32)) -> SceneSpec {
        SceneSpec {
            name: path.file_stem().map_or_else(
                || path.display().to_string(),
                |s| s.to_string_lossy().into_owned(),
            ),
            source: SceneSource::File(path.to_path_buf()),
            size,
        }
    }
}

/// The shared meshes of the default set, relative to the crate root, with their names and
/// sizes.  The bunny is the one scene rendered at 1920x1080, so the set stays well under 10
/// minutes on a 2-core machine.
pub(crate) const SHARED_MESHES: [(&str, &str, (u32, u32)); 3] = [
    (
        "stanford-bunny",
        "../shared/meshes/stanford_bunny/stanford-bunny.obj",
        (1920, 1080),
    ),
    (
        "armadillo",
        "../shared/meshes/armadillo_remeshed/armadillo.obj",
        (1280, 720),
    ),
    (
        "spot",
        "../shared/meshes/spot/spot_triangulated.obj",
        (1280, 720),
    ),
];

/// The default set: three procedural scenes, and those shared meshes that are present.
pub fn default_set() -> Vec<SceneSpec> {
    let hd = (1280, 720);
    let mut set = vec![
        SceneSpec {
            name: "default".into(),
            source: SceneSource::Default,
            size: hd,
        },
        SceneSpec {
            name: "sphere-grid".into(),
            source: SceneSource::SphereGrid,
            size: hd,
        },
        SceneSpec {
            name: "triangle-soup".into(),
            source: SceneSource::TriangleSoup,
            size: hd,
        },
    ];
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (name, relative, size) in SHARED_MESHES {
        let path = root.join(relative);
        if path.exists() {
            set.push(SceneSpec {
                name: name.into(),
                source: SceneSource::File(path),
                size,
            });
        }
    }
    set
}

/// The direction the procedural scenes of the default set are framed from (with
/// [`Scene::frame_bounding_sphere`]): steeper from above than [`Scene::from_obj`]'s.
const SET_VIEW_DIR: Vec3 = Vec3::new(0.0, -0.35, -1.0);

/// Builds the scene of `spec` for an image of aspect `aspect`; returns it with any warnings.
pub fn load(spec: &SceneSpec, aspect: f32) -> Result<(Scene, Vec<String>)> {
    match &spec.source {
        SceneSource::Default => Ok((Scene::default_scene(), Vec::new())),
        SceneSource::SphereGrid => {
            let mut s = Scene::new(Camera::default());
            let colours = [
                Vec3::new(0.85, 0.2, 0.15),
                Vec3::new(0.2, 0.6, 0.85),
                Vec3::new(0.9, 0.75, 0.3),
                Vec3::new(0.3, 0.8, 0.4),
            ];
            let materials: Vec<usize> = colours
                .iter()
                .map(|&c| s.add_material(Material::plastic(c)))
                .collect();
            // One mesh, 64 instances: stored once on the device.
            let sphere = std::sync::Arc::new(procedural::icosphere(0.45, 3));
            for j in 0..8 {
                for i in 0..8 {
                    let at = Vec3::new(i as f32 - 3.5, 0.0, j as f32 - 3.5);
                    s.add_instance(
                        &sphere,
                        Mat4::from_translation(at),
                        materials[(i + j) % materials.len()],
                    );
                }
            }
            s.frame_bounding_sphere(SET_VIEW_DIR, aspect);
            Ok((s, Vec::new()))
        }
        SceneSource::TriangleSoup => {
            let mut s = Scene::new(Camera::default());
            // Random orientations: two-sided, or half of them would be culled.
            let m = s.add_material(Material {
                two_sided: true,
                ..Material::plastic(Vec3::new(0.7, 0.5, 0.9))
            });
            s.add_object(
                procedural::triangle_soup(100_000, 7, 6.0, 0.08),
                Mat4::IDENTITY,
                m,
            );
            s.frame_bounding_sphere(SET_VIEW_DIR, aspect);
            Ok((s, Vec::new()))
        }
        SceneSource::File(path) => {
            let is_obj = path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("obj"));
            if is_obj {
                Scene::from_obj(path, aspect)
            } else {
                file::load_scene(path)
            }
        }
    }
}

/// `n` point lights on a ring around `scene`'s bounding sphere, on the camera's side of it:
/// at 2.5 radii from the centre, tilted 40 degrees towards the eye, attenuated so that they
/// are ~1 at the surface, with a total intensity that saturates nothing.
pub fn ring_lights(scene: &Scene, n: u32) -> Vec<Light> {
    let (center, radius) = scene
        .bounding_sphere()
        .unwrap_or((scene.camera.target, 1.0));
    let toward_eye = (scene.camera.eye - center).normalize_or(Vec3::Z);
    let u = toward_eye.any_orthonormal_vector();
    let v = toward_eye.cross(u);
    let intensity = Vec3::splat((2.4 / n.max(1) as f32).min(1.2));
    let attenuation = Vec3::new(1.0, 0.0, 0.1 / (radius * radius));
    let (s, c) = 40f32.to_radians().sin_cos();
    (0..n)
        .map(|k| {
            let angle = std::f32::consts::TAU * (k as f32 + 0.25) / n as f32;
            let around = u * angle.cos() + v * angle.sin();
            let dir = (around * c + toward_eye * s).normalize();
            Light::point(center + dir * (2.5 * radius), intensity, attenuation)
        })
        .collect()
}

/// Radius of the benchmark sweep's sphere, at the origin ([`sweep_scene`]).
pub const SWEEP_RADIUS: f64 = 1.0;

/// The scene of the benchmark's sweep: an icosphere of subdivision `level` (20 * 4^level
/// triangles) and radius [`SWEEP_RADIUS`] at the origin, in one material with `shading`, lit
/// by two point lights, or with `Some(n)` by `n` [`ring_lights`].
///
/// ```
/// use fiatlux::scene::{presets::sweep_scene, Shading};
/// let scene = sweep_scene(2, Shading::Gouraud, Some(3));
/// assert_eq!((scene.triangle_count(), scene.lights.len()), (320, 3));
/// ```
pub fn sweep_scene(level: u32, shading: Shading, lights: Option<u32>) -> Scene {
    let mut s = Scene::new(Camera {
        eye: Vec3::new(0.0, 1.2, 3.6),
        target: Vec3::ZERO,
        fov_y: 40f32.to_radians(),
        near: 0.5,
        far: 10.0,
        ..Camera::default()
    });
    let m = s.add_material(Material {
        shading,
        ..Material::plastic(Vec3::new(0.85, 0.3, 0.15))
    });
    s.add_object(
        procedural::icosphere(SWEEP_RADIUS as f32, level),
        Mat4::IDENTITY,
        m,
    );
    s.lights = match lights {
        Some(n) => ring_lights(&s, n),
        None => vec![
            Light::point(
                Vec3::new(3.0, 4.0, 4.0),
                Vec3::splat(0.9),
                Vec3::new(1.0, 0.0, 0.01),
            ),
            Light::point(
                Vec3::new(-4.0, 1.0, 2.0),
                Vec3::new(0.3, 0.35, 0.5),
                Vec3::new(1.0, 0.0, 0.01),
            ),
        ],
    };
    s
}

/// The torus of the benchmark's scaling run with about `triangles` triangles (at least 144):
/// `2 * segments * sides` with twice as many segments around the ring as sides around the
/// tube, tilted towards the camera and framed like the procedural scenes of the default set
/// for an image of aspect `aspect`, in one plastic material under [`light_rig`].
///
/// ```
/// let scene = fiatlux::scene::presets::scaling_torus(10_000, 16.0 / 9.0);
/// assert_eq!(scene.triangle_count(), 10_000);
/// ```
pub fn scaling_torus(triangles: u64, aspect: f32) -> Scene {
    let sides =
        ((triangles as f64 / 4.0).sqrt().round() as u32).clamp(6, procedural::MAX_SEGMENTS / 2);
    let mut s = Scene::new(Camera::default());
    let m = s.add_material(Material::plastic(Vec3::new(0.75, 0.45, 0.2)));
    s.add_object(
        procedural::torus(1.0, 0.35, 2 * sides, sides),
        Mat4::from_rotation_x(0.6),
        m,
    );
    s.frame_bounding_sphere(SET_VIEW_DIR, aspect);
    s
}

/// A scene with most of its work for the culling skips: the camera stands in the middle of a
/// ring of 32 detailed one-sided objects (UV spheres and tori, 72,192 triangles), of which
/// only those ahead, about a fifth, are in view; the rest are beside or behind it and culled
/// whole by their bounding spheres, those at the edge of the view partly by triangle.  Of the
/// objects in view, the back halves face away.  Lit by a point light above the camera and a
/// directional light.
///
/// ```
/// let scene = fiatlux::scene::presets::away_scene();
/// assert_eq!(scene.objects.len(), 32);
/// assert!(scene.materials.iter().all(|m| !m.two_sided));
/// ```
pub fn away_scene() -> Scene {
    let mut s = Scene::new(Camera {
        eye: Vec3::new(0.0, 0.8, 0.0),
        target: Vec3::new(0.0, 0.0, -8.0),
        up: Vec3::Y,
        fov_y: 40f32.to_radians(),
        near: 0.1,
        far: 40.0,
    });
    s.ambient = Vec3::splat(0.2);
    let materials = [
        s.add_material(Material::plastic(Vec3::new(0.85, 0.2, 0.15))),
        s.add_material(Material::plastic(Vec3::new(0.2, 0.55, 0.85))),
        s.add_material(Material::metal(Vec3::new(1.0, 0.78, 0.34))),
        s.add_material(Material::plastic(Vec3::new(0.3, 0.8, 0.4))),
    ];
    let sphere = procedural::uv_sphere(1.0, 48, 24);
    let torus = procedural::torus(0.75, 0.3, 48, 24);
    const OBJECTS: usize = 32;
    for k in 0..OBJECTS {
        // Angle 0 is straight ahead (-z); no object sits exactly on the view axis.
        let angle = std::f32::consts::TAU * (k as f32 + 0.5) / OBJECTS as f32;
        let distance = if k % 2 == 0 { 7.0 } else { 10.0 };
        let at = Vec3::new(angle.sin() * distance, 0.0, -angle.cos() * distance);
        let (mesh, transform) = if (k / 2) % 2 == 0 {
            (sphere.clone(), Mat4::from_translation(at))
        } else {
            // Tilted so that the camera sees into the ring at a slant.
            let t = Mat4::from_translation(at)
                * Mat4::from_rotation_y(-angle)
                * Mat4::from_rotation_x(1.0 + 0.1 * k as f32);
            (torus.clone(), t)
        };
        s.add_object(mesh, transform, materials[k % materials.len()]);
    }
    s.lights = vec![
        Light::point(
            Vec3::new(0.0, 4.0, 1.0),
            Vec3::new(1.0, 0.95, 0.9),
            Vec3::new(1.0, 0.0, 0.005),
        ),
        Light::directional(Vec3::new(-0.4, -1.0, -0.3), Vec3::splat(0.45)),
    ];
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_lights_face_the_camera_and_scale() {
        let s = Scene::default_scene();
        let (c, r) = s.bounding_sphere().unwrap();
        let lights = ring_lights(&s, 4);
        assert_eq!(lights.len(), 4);
        let toward = (s.camera.eye - c).normalize();
        for l in &lights {
            let Light::Point {
                position,
                intensity,
                ..
            } = l
            else {
                panic!("point lights expected")
            };
            assert!(((*position - c).length() - 2.5 * r).abs() < 1e-3 * r);
            assert!((*position - c).normalize().dot(toward) > 0.6);
            assert!((intensity.x - 0.6).abs() < 1e-6);
        }
        assert_eq!(ring_lights(&s, 0).len(), 0);
    }
}
