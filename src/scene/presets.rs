//! Ready-made scenes: the default scene, framing and lighting for a loaded mesh, and the
//! procedural scenes of the benchmark: a grid of spheres ([`sphere_grid`]), a triangle soup
//! ([`triangle_soup`]), the icosphere of its sweep ([`sweep_scene`]), the scene of its ablation
//! ([`away_scene`]), the torus of its scaling ([`scaling_torus`], cut into
//! many objects by [`split_torus`]), the textured scenes of its
//! filter comparison ([`checker_floor`], [`textured_sphere`]), the cut-out screens of its
//! alpha-test cost ([`lattice_rows`]) and the ring of lights that
//! replaces a scene's own ([`ring_lights`]).  They are plain scene descriptions, built from
//! nothing but code, so the tests use them as fixtures without the benchmark (which lives in
//! the command line's crate, with the scenes read from files).

use super::texture::Texture;
use super::*;
use glam::Vec2;
use std::sync::Arc;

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
            ortho_half_height: None,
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

    /// Loads a glTF 2.0 file ([`gltf::load_gltf`]) as a scene: its objects, materials and
    /// lights.  The camera is the file's camera `camera` (`None`: its first camera), or, when
    /// the file has none, one that frames the scene as [`Scene::from_obj`] does; without
    /// lights in the file, [`light_rig`] lights it.  Returns the scene and the loader's
    /// warnings, and whether the lights are the rig (not the file's own).  An index past the
    /// file's cameras is an error, as is a camera the scene's validation refuses.
    ///
    /// ```no_run
    /// use fiatlux::scene::{gltf::GltfOptions, Scene};
    /// let (scene, warnings, rig) =
    ///     Scene::from_gltf("Duck.glb".as_ref(), 4.0 / 3.0, &GltfOptions::default(), None)?;
    /// # Ok::<(), fiatlux::Error>(())
    /// ```
    pub fn from_gltf(
        path: &std::path::Path,
        aspect: f32,
        options: &gltf::GltfOptions,
        camera: Option<usize>,
    ) -> Result<(Scene, Vec<String>, bool)> {
        let fail = |message: String| Error::Load {
            path: path.to_path_buf(),
            message,
        };
        let model = gltf::load_gltf(path, options)?;
        let mut scene = Scene::new(Camera::default());
        scene.materials = model.materials;
        let mut default_material = None;
        for o in model.objects {
            let m = match o.material {
                Some(m) => m,
                None => {
                    *default_material.get_or_insert_with(|| scene.add_material(Material::default()))
                }
            };
            scene.add_instance(&o.mesh, o.transform, m);
        }
        scene
            .frame_bounding_sphere(views::MESH_VIEW_DIRECTION, aspect)
            .ok_or_else(|| fail("no vertices".into()))?;
        let rig = model.lights.is_empty();
        if !rig {
            scene.lights = model.lights;
        }
        let chosen = match camera {
            Some(i) => Some(model.cameras.get(i).ok_or_else(|| {
                fail(format!(
                    "has {} camera(s); camera {i} does not exist",
                    model.cameras.len()
                ))
            })?),
            None => model.cameras.first(),
        };
        if let Some(c) = chosen {
            scene.camera = c.camera(scene.bounds());
        }
        scene.validate().map_err(|e| fail(e.to_string()))?;
        Ok((scene, model.warnings, rig))
    }

    /// Loads a mesh file as a framed and lit scene: glTF ([`gltf::is_gltf`]) with
    /// [`Scene::from_gltf`] and its defaults, anything else as OBJ with [`Scene::from_obj`].
    pub fn from_mesh_file(path: &std::path::Path, aspect: f32) -> Result<(Scene, Vec<String>)> {
        if gltf::is_gltf(path) {
            Scene::from_gltf(path, aspect, &Default::default(), None).map(|(s, w, _)| (s, w))
        } else {
            Scene::from_obj(path, aspect)
        }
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

/// The direction the benchmark's procedural scenes are framed from (with
/// [`Scene::frame_bounding_sphere`]): steeper from above than [`Scene::from_obj`]'s.
const SET_VIEW_DIR: Vec3 = Vec3::new(0.0, -0.35, -1.0);

/// 8 x 8 icospheres (level 3, 64 instances of one mesh) on a grid in four plastic colours,
/// framed for an image of aspect `aspect`: the benchmark's scene of many small objects.
///
/// ```
/// let scene = fiatlux::scene::presets::sphere_grid(16.0 / 9.0);
/// assert_eq!((scene.objects.len(), scene.triangle_count()), (64, 64 * 1280));
/// ```
pub fn sphere_grid(aspect: f32) -> Scene {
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
    s
}

/// 100,000 independent two-sided triangles facing every way (seeded), framed for an image of
/// aspect `aspect`: the benchmark's scene of unstructured geometry.
///
/// ```
/// let scene = fiatlux::scene::presets::triangle_soup(16.0 / 9.0);
/// assert_eq!(scene.triangle_count(), 100_000);
/// ```
pub fn triangle_soup(aspect: f32) -> Scene {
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
    s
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

/// The torus of [`scaling_torus`] cut into `objects` objects of contiguous triangle ranges,
/// each with its own vertices (relative to its own centre) and transform (the torus's tilt
/// times a translation to that centre), and `materials` plastic materials of different
/// colours assigned in turn: the same surface and lights as the one-object torus, for
/// measuring what many objects and materials cost against one.  `objects` and `materials` are
/// clamped to at least 1, `objects` to at most the torus's triangle count.
///
/// ```
/// use fiatlux::scene::presets::{scaling_torus, split_torus};
/// let one = scaling_torus(10_000, 1.0);
/// let split = split_torus(10_000, 64, 16, 1.0);
/// assert_eq!((split.objects.len(), split.materials.len()), (64, 16));
/// assert_eq!(split.triangle_count(), one.triangle_count());
/// ```
pub fn split_torus(triangles: u64, objects: usize, materials: usize, aspect: f32) -> Scene {
    let whole = scaling_torus(triangles, aspect);
    let mut s = Scene::new(whole.camera);
    s.lights = whole.lights.clone();
    s.ambient = whole.ambient;
    let tilt = whole.objects[0].transform;
    let mesh = &whole.objects[0].mesh;
    let materials: Vec<usize> = (0..materials.max(1))
        .map(|i| {
            // Hues around the colour wheel, so that the parts are told apart in an image.
            let h = i as f32 / materials.max(1) as f32 * std::f32::consts::TAU;
            let c = Vec3::new(h.cos(), (h + 2.1).cos(), (h + 4.2).cos()) * 0.3 + 0.55;
            s.add_material(Material::plastic(c))
        })
        .collect();
    let n = mesh.triangles.len();
    let parts = objects.clamp(1, n.max(1));
    for p in 0..parts {
        let range = p * n / parts..(p + 1) * n / parts;
        let mut remap = std::collections::HashMap::new();
        let mut part = Mesh::default();
        for i in range {
            let tri = mesh.triangles[i].map(|v| {
                *remap.entry(v).or_insert_with(|| {
                    part.positions.push(mesh.positions[v as usize]);
                    part.normals.push(mesh.normals[v as usize]);
                    if let Some(&uv) = mesh.uvs.get(v as usize) {
                        part.uvs.push(uv);
                    }
                    part.positions.len() as u32 - 1
                })
            });
            part.triangles.push(tri);
            if let Some(&edges) = mesh.polygon_edges.get(i) {
                part.polygon_edges.push(edges);
            }
        }
        let centre = part.positions.iter().copied().sum::<Vec3>() / part.positions.len() as f32;
        for q in &mut part.positions {
            *q -= centre;
        }
        s.add_object(
            part,
            tilt * Mat4::from_translation(centre),
            materials[p % materials.len()],
        );
    }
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
        ortho_half_height: None,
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

/// A checkerboard of `cells` x `cells` squares, `side` texels a side, dark and light grey.
pub fn checker_texture(side: u32, cells: u32) -> Arc<Texture> {
    let mut texels = Vec::with_capacity((side * side) as usize);
    for y in 0..side {
        for x in 0..side {
            let dark = (x * cells / side + y * cells / side) % 2 == 1;
            texels.push(if dark {
                [30, 30, 40, 255]
            } else {
                [235, 235, 225, 255]
            });
        }
    }
    Arc::new(
        Texture::from_rgba("checker", side, side, texels)
            .expect("a well-formed texture")
            .0,
    )
}

/// An empty scene seen by `camera` under the textured scenes' lights: a point light and a
/// directional one, with a strong ambient term.
fn textures_lit(camera: Camera) -> Scene {
    let mut s = Scene::new(camera);
    s.ambient = Vec3::splat(0.3);
    s.lights = vec![
        Light::point(Vec3::new(-4.0, 6.0, 6.0), Vec3::splat(0.9), Vec3::X),
        Light::directional(Vec3::new(0.3, -1.0, -0.4), Vec3::splat(0.4)),
    ];
    s
}

/// A checkerboard plane 200 units a side receding to the horizon (every mip level from 0 to
/// the top), `filter`ed; without `textured` the same plane in one colour.
///
/// ```
/// use fiatlux::scene::{presets::checker_floor, TextureFilter};
/// let scene = checker_floor(TextureFilter::Trilinear, true);
/// assert!(scene.materials[0].maps.get(fiatlux::scene::MapKind::Diffuse).is_some());
/// ```
pub fn checker_floor(filter: TextureFilter, textured: bool) -> Scene {
    let mut s = textures_lit(Camera {
        eye: Vec3::new(0.0, 0.6, 3.0),
        target: Vec3::new(0.0, 0.3, -4.0),
        far: 300.0,
        ..Camera::default()
    });
    s.texture_filter = filter;
    let mut m = Material::matte(Vec3::ONE);
    if textured {
        m.maps.set(
            MapKind::Diffuse,
            Some(TextureMap {
                scale: Vec2::splat(25.0),
                ..TextureMap::new(checker_texture(256, 8))
            }),
        );
    }
    let m = s.add_material(m);
    s.add_object(
        procedural::plane(200.0, 200.0, 16),
        Mat4::from_translation(Vec3::new(0.0, 0.0, -95.0)),
        m,
    );
    s
}

/// A sphere with a fine checkerboard, `filter`ed; without `textured` in one colour.
pub fn textured_sphere(filter: TextureFilter, textured: bool) -> Scene {
    let mut s = textures_lit(Camera::default());
    s.texture_filter = filter;
    let mut m = Material::plastic(Vec3::ONE);
    if textured {
        m.maps.set(
            MapKind::Diffuse,
            Some(TextureMap::new(checker_texture(512, 48))),
        );
    }
    let m = s.add_material(m);
    s.add_object(
        procedural::uv_sphere(1.6, 96, 48),
        Mat4::from_rotation_x(0.4),
        m,
    );
    s
}

/// A lattice mask of `cells` x `cells` holes, `side` texels a side: bars of alpha 255 a third
/// of a cell wide, holes of alpha 0, and a ramp of two texels between them, so that a cut-out's
/// threshold moves its edges.  The colour is a leaf green.
pub fn lattice_texture(side: u32, cells: u32) -> Arc<Texture> {
    let cell = (side / cells).max(1);
    let bar = cell / 3;
    let alpha = |t: u32| -> u8 {
        let d = t % cell;
        match d {
            _ if d < bar => 255,
            _ if d < bar + 2 => 170 - 85 * (d - bar) as u8,
            _ => 0,
        }
    };
    let mut texels = Vec::with_capacity((side * side) as usize);
    for y in 0..side {
        for x in 0..side {
            texels.push([70, 140, 60, alpha(x).max(alpha(y))]);
        }
    }
    Arc::new(
        Texture::from_rgba("lattice", side, side, texels)
            .expect("a well-formed texture")
            .0,
    )
}

/// Which screens of [`lattice_rows`] are cut-outs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Screens {
    /// None: the scene has no cut-out (the alpha test is compiled out).
    Opaque,
    /// Only a small extra screen, off to the side: the alpha-tested variant of fill runs, the
    /// big screens take the untested path within it.
    OneSmall,
    /// Every screen.
    Cutout,
}

/// `rows` upright screens, 6 wide and 3 high, one behind another over a floor, with a
/// [`lattice_texture`] (60% holes) as their alpha map where `screens` says so, lit by a
/// shadow-casting directional light: a scene of depth complexity where the alpha test runs on
/// most samples.
///
/// ```
/// use fiatlux::scene::presets::{lattice_rows, Screens};
/// assert!(lattice_rows(3, Screens::Cutout).materials.iter().any(|m| m.cutout.is_some()));
/// assert!(lattice_rows(3, Screens::Opaque).materials.iter().all(|m| m.cutout.is_none()));
/// ```
pub fn lattice_rows(rows: u32, screens: Screens) -> Scene {
    let mut s = Scene::new(Camera {
        eye: Vec3::new(0.8, 1.6, 5.0),
        target: Vec3::new(0.0, 1.2, 0.0),
        far: 100.0,
        ..Camera::default()
    });
    s.ambient = Vec3::splat(0.25);
    s.lights = vec![
        Light::directional(Vec3::new(-0.3, -1.0, -0.5), Vec3::splat(0.8)),
        Light::point(Vec3::new(3.0, 4.0, 6.0), Vec3::splat(0.4), Vec3::X),
    ];
    s.shadows.set(0, true);
    let floor = s.add_material(Material::matte(Vec3::new(0.6, 0.55, 0.45)));
    s.add_object(procedural::plane(20.0, 20.0, 4), Mat4::IDENTITY, floor);
    let screen = |cut: bool| {
        let mut m = Material::plastic(Vec3::ONE);
        m.two_sided = true;
        m.maps.set(
            MapKind::Diffuse,
            Some(TextureMap {
                scale: Vec2::new(4.0, 2.0),
                ..TextureMap::new(lattice_texture(256, 8))
            }),
        );
        if cut {
            m.maps
                .set(MapKind::Alpha, m.maps.get(MapKind::Diffuse).cloned());
            m.cutout = Some(Cutout::at(0.5));
        }
        m
    };
    let big = s.add_material(screen(screens == Screens::Cutout));
    let upright = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
    let mesh = Arc::new(procedural::plane(6.0, 3.0, 2));
    for k in 0..rows {
        let at = Vec3::new(0.15 * k as f32, 1.5, -1.2 * k as f32);
        s.add_instance(&mesh, Mat4::from_translation(at) * upright, big);
    }
    if screens == Screens::OneSmall {
        let small = s.add_material(screen(true));
        let at =
            Mat4::from_translation(Vec3::new(-3.6, 0.3, 1.0)) * Mat4::from_scale(Vec3::splat(0.1));
        s.add_object(procedural::plane(6.0, 3.0, 2), at * upright, small);
    }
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
