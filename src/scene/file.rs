//! Scene description files: JSON, with `//` comment lines allowed.
//!
//! ```json
//! {
//!   // Every field but "objects" is optional.
//!   "camera": { "eye": [0, 2, 6], "target": [0, 0.5, 0], "fov_y_degrees": 40 },
//!   "ambient": [0.2, 0.2, 0.2],
//!   "materials": {
//!     "red": { "ambient": [0.2, 0, 0], "diffuse": [0.8, 0.1, 0.1], "specular": [0.5, 0.5, 0.5],
//!              "shininess": 64, "shading": "phong" }
//!   },
//!   "lights": [
//!     { "type": "point", "position": [3, 4, 5], "intensity": [1, 1, 1], "attenuation": [1, 0, 0.01] }
//!   ],
//!   "objects": [ { "mesh": { "sphere": { "radius": 1 } }, "material": "red" },
//!                // "normals": "average" | "area" | "angle" | { "crease": degrees }
//!                { "mesh": { "cube": { "size": 1 } }, "normals": { "crease": 30 } },
//!                // One mesh placed several times, stored once.
//!                { "mesh": { "torus": { "major": 1, "minor": 0.3 } },
//!                  "instances": [ { "translate": [2, 0, 0] }, { "scale": 0.5, "material": "red" } ] } ]
//! }
//! ```
//!
//! The README documents every field.

use super::mesh::NormalKind;
use super::texture::{MapKind, MaterialMaps, TextureCache, TextureFilter, TextureMap};
use super::{obj, procedural, Camera, Light, Material, Mesh, Scene, Shading};
use crate::{Error, Result};
use glam::{EulerRot, Mat4, Quat, Vec3, Vec4};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    camera: Option<CameraFile>,
    /// Several views, each like "camera" (instead of "camera").
    cameras: Option<Vec<CameraFile>>,
    ambient: Option<[f32; 3]>,
    background: Option<[f32; 4]>,
    /// Default shading model of materials that name none; "wireframe" draws the polygon
    /// edges alone (materials keep Phong).
    shading: Option<SceneShadingFile>,
    /// Polygon edges drawn as lines.
    wireframe: Option<WireframeFile>,
    /// How texture maps are filtered: "nearest", "bilinear", "trilinear" (default) or
    /// "anisotropic".
    texture_filter: Option<String>,
    /// Samples per pixel (multi-sample anti-aliasing): 1, 2, 4, 8 or 16.
    samples: Option<u32>,
    /// Shade every sample at its own position instead of once per pixel and triangle.
    sample_shading: Option<bool>,
    #[serde(default)]
    materials: BTreeMap<String, MaterialFile>,
    #[serde(default)]
    lights: Vec<LightFile>,
    /// Shadow-map settings (each field optional; see [`crate::scene::ShadowSettings`]).
    shadow: Option<ShadowFile>,
    objects: Vec<ObjectFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShadowFile {
    map_size: Option<u32>,
    pcf: Option<u32>,
    bias: Option<f32>,
    normal_offset: Option<f32>,
}

/// Any subset of the fields; the others take [`Camera::default`]'s values.
#[derive(Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct CameraFile {
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    up: Option<[f32; 3]>,
    fov_y_degrees: Option<f32>,
    near: Option<f32>,
    far: Option<f32>,
}

impl CameraFile {
    fn camera(&self) -> Camera {
        let d = Camera::default();
        Camera {
            eye: self.eye.map_or(d.eye, Vec3::from),
            target: self.target.map_or(d.target, Vec3::from),
            up: self.up.map_or(d.up, Vec3::from),
            fov_y: self.fov_y_degrees.map_or(d.fov_y, f32::to_radians),
            near: self.near.unwrap_or(d.near),
            far: self.far.unwrap_or(d.far),
        }
    }
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum ShadingFile {
    Flat,
    Gouraud,
    Phong,
    Toon,
}

/// The scene-wide "shading": a surface model or the wireframe alone.
#[derive(Clone, Copy, Deserialize)]
#[serde(untagged)]
enum SceneShadingFile {
    Surface(ShadingFile),
    Wire(WireOnly),
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum WireOnly {
    Wireframe,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WireframeFile {
    /// Line width in pixels (default 1).
    width: Option<f32>,
    /// Line colour (default 0.9 grey).
    color: Option<[f32; 3]>,
    /// Lines alone instead of over the shaded image (default false; true with
    /// "shading": "wireframe").
    alone: Option<bool>,
}

impl From<ShadingFile> for Shading {
    fn from(s: ShadingFile) -> Self {
        match s {
            ShadingFile::Flat => Shading::Flat,
            ShadingFile::Gouraud => Shading::Gouraud,
            ShadingFile::Phong => Shading::Phong,
            ShadingFile::Toon => Shading::Toon { bands: 4 },
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialFile {
    ambient: Option<[f32; 3]>,
    diffuse: Option<[f32; 3]>,
    specular: Option<[f32; 3]>,
    shininess: Option<f32>,
    #[serde(default)]
    two_sided: bool,
    shading: Option<ShadingFile>,
    #[serde(default)]
    blinn: bool,
    /// Levels of toon shading (default 4).
    toon_bands: Option<u32>,
    diffuse_map: Option<MapFile>,
    ambient_map: Option<MapFile>,
    specular_map: Option<MapFile>,
    shininess_map: Option<MapFile>,
    bump_map: Option<MapFile>,
    normal_map: Option<MapFile>,
}

/// A texture map: a file name (relative to the scene file), or the file with options.
#[derive(Deserialize)]
#[serde(untagged)]
enum MapFile {
    File(String),
    Options(MapOptionsFile),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MapOptionsFile {
    file: String,
    scale: Option<[f32; 2]>,
    offset: Option<[f32; 2]>,
    #[serde(default)]
    clamp: bool,
    /// Bump maps: the slope of a height step of 1 per texel (MTL -bm).
    strength: Option<f32>,
}

impl MaterialFile {
    /// The maps named, each loaded relative to `dir` through `cache`; a file that cannot be
    /// used is a warning naming the material, which keeps its colour.
    fn maps(
        &self,
        name: &str,
        dir: &Path,
        cache: &mut TextureCache,
        warnings: &mut Vec<String>,
    ) -> Result<MaterialMaps> {
        let mut maps = MaterialMaps::default();
        let all = [
            &self.diffuse_map,
            &self.ambient_map,
            &self.specular_map,
            &self.shininess_map,
            &self.bump_map,
            &self.normal_map,
        ];
        for (kind, spec) in MapKind::ALL.into_iter().zip(all) {
            let Some(spec) = spec else { continue };
            let (file, options) = match spec {
                MapFile::File(f) => (f, None),
                MapFile::Options(o) => (&o.file, Some(o)),
            };
            let texture = match cache.load(&dir.join(file), warnings) {
                Ok(t) => t,
                Err(e) => {
                    warnings.push(format!(
                        "material `{name}`: \"{}\": {e}; the material keeps its colour",
                        kind.scene_key()
                    ));
                    continue;
                }
            };
            let mut map = TextureMap::new(texture);
            if let Some(o) = options {
                map.scale = o.scale.map_or(map.scale, glam::Vec2::from);
                map.offset = o.offset.map_or(map.offset, glam::Vec2::from);
                map.clamp = o.clamp;
                map.strength = o.strength.unwrap_or(map.strength);
                let finite =
                    map.scale.is_finite() && map.offset.is_finite() && map.strength.is_finite();
                if !finite {
                    return Err(Error::InvalidScene(format!(
                        "material `{name}`: \"{}\" has a non-finite scale, offset or strength",
                        kind.scene_key()
                    )));
                }
            }
            maps.set(kind, Some(map));
        }
        Ok(maps)
    }
}

#[derive(Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
enum LightFile {
    Point {
        position: [f32; 3],
        #[serde(default = "white")]
        intensity: [f32; 3],
        #[serde(default = "no_attenuation")]
        attenuation: [f32; 3],
        /// Whether the light casts shadows.
        #[serde(default)]
        shadows: bool,
    },
    Spot {
        position: [f32; 3],
        direction: [f32; 3],
        cutoff_degrees: f32,
        #[serde(default)]
        exponent: f32,
        #[serde(default = "white")]
        intensity: [f32; 3],
        #[serde(default = "no_attenuation")]
        attenuation: [f32; 3],
        /// Whether the light casts shadows.
        #[serde(default)]
        shadows: bool,
    },
    Directional {
        direction: [f32; 3],
        #[serde(default = "white")]
        intensity: [f32; 3],
        /// Whether the light casts shadows.
        #[serde(default)]
        shadows: bool,
    },
}

fn white() -> [f32; 3] {
    [1.0; 3]
}

fn no_attenuation() -> [f32; 3] {
    [1.0, 0.0, 0.0]
}

#[derive(Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
enum MeshFile {
    Sphere {
        radius: f32,
        #[serde(default = "default_segments")]
        segments: u32,
        #[serde(default = "default_rings")]
        rings: u32,
    },
    Icosphere {
        radius: f32,
        #[serde(default = "default_subdivisions")]
        subdivisions: u32,
    },
    Cube {
        size: f32,
    },
    Plane {
        width: f32,
        depth: f32,
        #[serde(default = "one")]
        segments: u32,
    },
    Torus {
        major: f32,
        minor: f32,
        #[serde(default = "default_segments")]
        segments: u32,
        #[serde(default = "default_rings")]
        sides: u32,
    },
    /// An OBJ file, relative to the scene file.  Its MTL materials are used unless the object
    /// names a material.
    Obj(String),
}

fn default_segments() -> u32 {
    48
}
fn default_rings() -> u32 {
    24
}
fn default_subdivisions() -> u32 {
    3
}
fn one() -> u32 {
    1
}

/// How an object's vertex normals are computed: `"average"`, `"area"`, `"angle"` or
/// `{"crease": degrees}` (serde's external tagging gives exactly these spellings).
#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
enum NormalsFile {
    Average,
    Area,
    Angle,
    Crease(f32),
}

impl NormalsFile {
    /// The kind, or why the file's value is unusable.  `Mesh::compute_normals` would clamp a
    /// crease angle outside 0..=180, but in a hand-written file that is more likely a typo
    /// (radians, a sign) than a wish for flat or fully smooth normals.
    fn kind(self) -> std::result::Result<NormalKind, String> {
        Ok(match self {
            NormalsFile::Average => NormalKind::Average,
            NormalsFile::Area => NormalKind::AreaWeighted,
            NormalsFile::Angle => NormalKind::AngleWeighted,
            NormalsFile::Crease(degrees) if (0.0..=180.0).contains(&degrees) => {
                NormalKind::Crease { degrees }
            }
            NormalsFile::Crease(degrees) => {
                return Err(format!(
                    "crease angle {degrees} must be between 0 and 180 degrees"
                ))
            }
        })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectFile {
    mesh: MeshFile,
    material: Option<String>,
    /// Recompute the normals this way; without it generated meshes keep their analytic
    /// normals and OBJ files their own (see `obj::LoadOptions`).
    normals: Option<NormalsFile>,
    #[serde(default)]
    translate: [f32; 3],
    /// Rotation about x, then y, then z, in degrees.
    #[serde(default)]
    rotate_degrees: [f32; 3],
    #[serde(default = "unit_scale")]
    scale: f32,
    /// Places the mesh once per entry instead of once: each entry's transform applies after
    /// the object's own, and its material (if named) replaces the object's.  The mesh is
    /// loaded or generated once and stored once on the device.
    instances: Option<Vec<InstanceFile>>,
}

/// One placement of an object's mesh.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct InstanceFile {
    material: Option<String>,
    #[serde(default)]
    translate: [f32; 3],
    /// Rotation about x, then y, then z, in degrees.
    #[serde(default)]
    rotate_degrees: [f32; 3],
    #[serde(default = "unit_scale")]
    scale: f32,
}

/// The transform of `translate`, `rotate_degrees` (x, then y, then z) and a uniform `scale`.
fn placement(translate: [f32; 3], rotate_degrees: [f32; 3], scale: f32) -> Mat4 {
    let r = rotate_degrees.map(f32::to_radians);
    Mat4::from_scale_rotation_translation(
        Vec3::splat(scale),
        Quat::from_euler(EulerRot::ZYX, r[2], r[1], r[0]),
        translate.into(),
    )
}

fn unit_scale() -> f32 {
    1.0
}

/// Most triangles the procedural meshes of one scene file may ask for: a file is user input,
/// and `"segments": 1e9` must be an error, not an attempt at a 50 GB mesh.
pub const MAX_GENERATED_TRIANGLES: u64 = 20_000_000;

/// Triangles a procedural mesh will have, computed before building it (saturating).
fn generated_triangles(mesh: &MeshFile) -> u64 {
    let m = |a: u32, b: u32| 2u64.saturating_mul(a as u64).saturating_mul(b as u64);
    match *mesh {
        MeshFile::Sphere {
            segments, rings, ..
        } => m(segments, rings),
        MeshFile::Icosphere { subdivisions, .. } => {
            20u64.saturating_mul(4u64.saturating_pow(subdivisions))
        }
        MeshFile::Cube { .. } => 12,
        MeshFile::Plane { segments, .. } => m(segments, segments),
        MeshFile::Torus {
            segments, sides, ..
        } => m(segments, sides),
        MeshFile::Obj(_) => 0,
    }
}

/// Removes whole-line `//` comments, keeping line numbers for serde's error positions.
fn strip_comments(text: &str) -> String {
    text.lines()
        .map(|l| {
            if l.trim_start().starts_with("//") {
                ""
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Loads a scene description file (see the module docs and the README).  Returns the scene and
/// the warnings of any OBJ files it loads.  A file that lists several `"cameras"` gives the
/// scene the first; [`load_scene_views`] returns them all.
pub fn load_scene(path: &Path) -> Result<(Scene, Vec<String>)> {
    let loaded = load_scene_views(path)?;
    Ok((loaded.scene, loaded.warnings))
}

/// A scene file with all its cameras.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    /// The scene, with the first camera.
    pub scene: Scene,
    /// Every camera of the file, in order: its `"cameras"`, or the one `"camera"` (or the
    /// default camera when it has neither).
    pub cameras: Vec<Camera>,
    /// The warnings of any OBJ files it loads.
    pub warnings: Vec<String>,
}

/// Loads a scene description file like [`load_scene`], keeping every camera it lists.
///
/// ```no_run
/// let loaded = fiatlux::scene::file::load_scene_views("views.json".as_ref())?;
/// for camera in &loaded.cameras {
///     let mut scene = loaded.scene.clone();
///     scene.camera = camera.clone();
///     fiatlux::render(&scene, 320, 180, fiatlux::Backend::Cpu)?;
/// }
/// # Ok::<(), fiatlux::Error>(())
/// ```
pub fn load_scene_views(path: &Path) -> Result<LoadedScene> {
    let err = |message: String| Error::Load {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let file: SceneFile = serde_json::from_str(&strip_comments(&text))
        .map_err(|e| err(format!("line {}: {e}", e.line())))?;
    let mut warnings = Vec::new();
    let cameras: Vec<Camera> = match (&file.camera, &file.cameras) {
        (Some(_), Some(_)) => {
            return Err(err("give either \"camera\" or \"cameras\", not both".into()))
        }
        (None, Some(list)) if list.is_empty() => {
            return Err(err("\"cameras\" lists no camera".into()))
        }
        (None, Some(list)) => list.iter().map(CameraFile::camera).collect(),
        (Some(c), None) => vec![c.camera()],
        (None, None) => vec![Camera::default()],
    };
    for (i, c) in cameras.iter().enumerate() {
        c.validate().map_err(|e| match cameras.len() {
            1 => err(e.to_string()),
            _ => err(format!("camera {i}: {e}")),
        })?;
    }
    let mut scene = Scene::new(cameras[0].clone());
    if let Some(a) = file.ambient {
        scene.ambient = a.into();
    }
    if let Some(b) = file.background {
        scene.background = Vec4::from(b);
    }
    let wire_only = matches!(file.shading, Some(SceneShadingFile::Wire(_)));
    if wire_only || file.wireframe.is_some() {
        let d = super::Wireframe::default();
        let w = file.wireframe.as_ref();
        scene.wireframe = Some(super::Wireframe {
            width: w.and_then(|w| w.width).unwrap_or(d.width),
            color: w.and_then(|w| w.color).map_or(d.color, Vec3::from),
            alone: w.and_then(|w| w.alone).unwrap_or(wire_only),
        });
    }
    let default_shading = match file.shading {
        Some(SceneShadingFile::Surface(s)) => s.into(),
        _ => Shading::default(),
    };
    if let Some(f) = &file.texture_filter {
        scene.texture_filter = TextureFilter::from_name(f).ok_or_else(|| {
            err(format!(
                "\"texture_filter\": `{f}` is none of nearest, bilinear, trilinear, anisotropic"
            ))
        })?;
    }
    if let Some(n) = file.samples {
        crate::raster::check_samples(n).map_err(|e| err(format!("\"samples\": {e}")))?;
        scene.antialias.samples = n;
    }
    scene.antialias.per_sample = file.sample_shading.unwrap_or(false);
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut textures = TextureCache::new();
    let mut names = BTreeMap::new();
    for (name, m) in &file.materials {
        let d = Material::default();
        let maps = m
            .maps(name, &dir, &mut textures, &mut warnings)
            .map_err(|e| err(e.to_string()))?;
        let material = Material {
            name: name.clone(),
            ambient: m.ambient.map_or(d.ambient, Vec3::from),
            diffuse: m.diffuse.map_or(d.diffuse, Vec3::from),
            specular: m.specular.map_or(d.specular, Vec3::from),
            shininess: m.shininess.unwrap_or(d.shininess),
            two_sided: m.two_sided,
            shading: match (
                m.shading.map_or(default_shading, Shading::from),
                m.toon_bands,
            ) {
                (Shading::Toon { .. }, Some(bands)) => Shading::Toon { bands },
                (shading, _) => shading,
            },
            blinn: m.blinn,
            maps,
        };
        names.insert(name.clone(), scene.add_material(material));
    }
    scene.lights = file
        .lights
        .iter()
        .map(|l| match *l {
            LightFile::Point {
                position,
                intensity,
                attenuation,
                ..
            } => Light::point(position.into(), intensity.into(), attenuation.into()),
            LightFile::Spot {
                position,
                direction,
                cutoff_degrees,
                exponent,
                intensity,
                attenuation,
                ..
            } => Light::spot(
                position.into(),
                direction.into(),
                cutoff_degrees.to_radians(),
                exponent,
                intensity.into(),
                attenuation.into(),
            ),
            LightFile::Directional {
                direction,
                intensity,
                ..
            } => Light::directional(direction.into(), intensity.into()),
        })
        .collect();
    scene.shadows.casting = file
        .lights
        .iter()
        .map(|l| match l {
            LightFile::Point { shadows, .. }
            | LightFile::Spot { shadows, .. }
            | LightFile::Directional { shadows, .. } => *shadows,
        })
        .collect();
    if let Some(sh) = &file.shadow {
        let s = &mut scene.shadows;
        s.map_size = sh.map_size.unwrap_or(s.map_size);
        s.pcf = sh.pcf.unwrap_or(s.pcf);
        s.bias = sh.bias.unwrap_or(s.bias);
        s.normal_offset = sh.normal_offset.unwrap_or(s.normal_offset);
    }
    let mut default_material = None;
    let mut budget = MAX_GENERATED_TRIANGLES + 1;
    for (i, o) in file.objects.iter().enumerate() {
        let material = |name: &Option<String>| match name {
            Some(name) => names.get(name).copied().map(Some).ok_or_else(|| {
                err(format!(
                    "object {i} uses material \"{name}\", which is not defined"
                ))
            }),
            None => Ok(None),
        };
        let named = material(&o.material)?;
        let transform = placement(o.translate, o.rotate_degrees, o.scale);
        // (transform, material) of each placement of the mesh.
        let placements: Vec<(Mat4, Option<usize>)> = match &o.instances {
            None => vec![(transform, named)],
            Some(list) if list.is_empty() => {
                return Err(err(format!("object {i} has an empty \"instances\" list")))
            }
            Some(list) => list
                .iter()
                .map(|p| {
                    let t = placement(p.translate, p.rotate_degrees, p.scale) * transform;
                    Ok((t, material(&p.material)?.or(named)))
                })
                .collect::<Result<_>>()?,
        };
        let normals = o
            .normals
            .map(NormalsFile::kind)
            .transpose()
            .map_err(|e| err(format!("object {i}: {e}")))?;
        let mut fallback = |scene: &mut Scene| {
            *default_material.get_or_insert_with(|| {
                scene.add_material(Material {
                    shading: default_shading,
                    ..Material::default()
                })
            })
        };
        budget = budget.saturating_sub(generated_triangles(&o.mesh));
        if budget == 0 {
            return Err(err(format!(
                "object {i}: the generated meshes would exceed {MAX_GENERATED_TRIANGLES} triangles \
                 (lower segments, rings, sides or subdivisions)"
            )));
        }
        let generated: Option<Mesh> = match o.mesh {
            MeshFile::Sphere {
                radius,
                segments,
                rings,
            } => Some(procedural::uv_sphere(radius, segments, rings)),
            MeshFile::Icosphere {
                radius,
                subdivisions,
            } => Some(procedural::icosphere(radius, subdivisions)),
            MeshFile::Cube { size } => Some(procedural::cube(size)),
            MeshFile::Plane {
                width,
                depth,
                segments,
            } => Some(procedural::plane(width, depth, segments)),
            MeshFile::Torus {
                major,
                minor,
                segments,
                sides,
            } => Some(procedural::torus(major, minor, segments, sides)),
            MeshFile::Obj(_) => None,
        };
        if let Some(mut mesh) = generated {
            if let Some(kind) = normals {
                mesh.compute_normals(kind);
            }
            let mesh = Arc::new(mesh);
            for &(t, m) in &placements {
                let m = m.unwrap_or_else(|| fallback(&mut scene));
                no_uv_warning(&scene, i, &mesh, m, &mut warnings);
                scene.add_instance(&mesh, t, m);
            }
            // One warning per object and material, however many placements.
            warnings.dedup();
            continue;
        }
        let MeshFile::Obj(relative) = &o.mesh else {
            unreachable!("every generated mesh continued above")
        };
        let obj_path = path.parent().unwrap_or(Path::new(".")).join(relative);
        let model = obj::load_obj_with(&obj_path, &obj::LoadOptions { normals })
            .map_err(|e| err(format!("object {i}: {e}")))?;
        warnings.extend(model.warnings);
        let base = scene.materials.len();
        if placements.iter().any(|(_, m)| m.is_none()) {
            for mut m in model.materials {
                m.shading = default_shading;
                scene.materials.push(m);
            }
        }
        let meshes: Vec<_> = model
            .meshes
            .into_iter()
            .map(|(mesh, material)| (Arc::new(mesh), material))
            .collect();
        for &(t, named) in &placements {
            for (mesh, material) in &meshes {
                let m = match (named, *material) {
                    (Some(m), _) => m,
                    (None, Some(k)) => base + k,
                    (None, None) => fallback(&mut scene),
                };
                if named.is_some() {
                    no_uv_warning(&scene, i, mesh, m, &mut warnings);
                }
                scene.add_instance(mesh, t, m);
            }
        }
        warnings.dedup();
    }
    scene.validate().map_err(|e| err(e.to_string()))?;
    Ok(LoadedScene {
        scene,
        cameras,
        warnings,
    })
}

/// Warns when object `i`'s material `m` has texture maps but `mesh` no texture coordinates.
fn no_uv_warning(scene: &Scene, i: usize, mesh: &Mesh, m: usize, warnings: &mut Vec<String>) {
    let material = &scene.materials[m];
    if material.maps.any() && mesh.uvs.is_empty() {
        warnings.push(format!(
            "object {i} has no texture coordinates: the texture maps of material `{}` are not used on it",
            material.name
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::normals::tests::corner_normals;
    use crate::scene::obj::test_files::TempDir;

    /// Writes `files` into a fresh temporary folder and loads `scene.json` from it.
    fn load(files: &[(&str, &str)]) -> Result<(Scene, Vec<String>)> {
        load_views(files).map(|l| (l.scene, l.warnings))
    }

    /// Like [`load`], with every camera.
    fn load_views(files: &[(&str, &str)]) -> Result<LoadedScene> {
        let dir = TempDir::new("scene");
        for (name, text) in files {
            dir.write(name, text);
        }
        load_scene_views(&dir.0.join("scene.json"))
    }

    #[test]
    fn objects_choose_how_normals_are_computed() {
        let scene = r#"{ "objects": [
            { "mesh": { "cube": { "size": 2 } } },
            { "mesh": { "cube": { "size": 2 } }, "normals": "angle" },
            { "mesh": { "cube": { "size": 2 } }, "normals": { "crease": 30 } },
            { "mesh": { "sphere": { "radius": 1 } }, "normals": "area" },
            { "mesh": { "sphere": { "radius": 1 } }, "normals": "average" },
            { "mesh": { "obj": "fold.obj" }, "normals": { "crease": 45 } },
            { "mesh": { "obj": "fold.obj" } }
        ] }"#;
        // Two triangles folded by 90 degrees, with normals given in the file.
        let fold = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 1 1\n\
                    f 1//1 2//1 3//1\nf 2//1 1//1 4//1\n";
        let (scene, _) = load(&[("scene.json", scene), ("fold.obj", fold)]).unwrap();
        let meshes: Vec<&Mesh> = scene.objects.iter().map(|o| &*o.mesh).collect();
        let analytic = procedural::cube(2.0);
        // Without "normals", the analytic face normals; "angle" smooths the corners.
        assert_eq!(meshes[0].normals, analytic.normals);
        for (p, n) in meshes[1].positions.iter().zip(&meshes[1].normals) {
            assert!((*n - p.signum().normalize()).length() < 1e-6, "{p}: {n}");
        }
        // A 30 degree crease gives the analytic normals back.
        assert_eq!(corner_normals(meshes[2]), corner_normals(&analytic));
        for sphere in &meshes[3..5] {
            for (p, n) in sphere.positions.iter().zip(&sphere.normals) {
                assert!(n.dot(p.normalize()) > 0.98, "{p}: {n}");
            }
        }
        // OBJ: the crease replaces the file's normals and splits the fold ...
        assert_eq!(meshes[5].positions.len(), 6);
        assert_eq!(
            corner_normals(meshes[5]),
            [[Vec3::Z; 3], [Vec3::Y; 3]].concat()
        );
        // ... which are kept without "normals".
        let given = Vec3::new(0.0, 1.0, 1.0).normalize();
        assert!(meshes[6]
            .normals
            .iter()
            .all(|n| (*n - given).length() < 1e-6));
    }

    #[test]
    fn instances_share_one_mesh_and_compose_their_transforms() {
        let scene = r#"{ "materials": { "red": { "diffuse": [1, 0, 0] }, "blue": { "diffuse": [0, 0, 1] } },
            "objects": [
            { "mesh": { "sphere": { "radius": 1 } }, "material": "red", "translate": [0, 1, 0],
              "instances": [ {}, { "translate": [5, 0, 0], "material": "blue" },
                             { "scale": 2, "rotate_degrees": [0, 90, 0] } ] },
            { "mesh": { "obj": "fold.obj" }, "instances": [ { "translate": [0, 0, -3] }, {} ] }
        ] }"#;
        let fold = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 4 2\n";
        let (s, _) = load(&[("scene.json", scene), ("fold.obj", fold)]).unwrap();
        assert_eq!(s.objects.len(), 5);
        assert!(Arc::ptr_eq(&s.objects[0].mesh, &s.objects[2].mesh));
        assert!(Arc::ptr_eq(&s.objects[3].mesh, &s.objects[4].mesh));
        let at = |k: usize| s.objects[k].transform.transform_point3(Vec3::ZERO);
        assert!(at(0).abs_diff_eq(Vec3::new(0.0, 1.0, 0.0), 1e-6));
        assert!(at(1).abs_diff_eq(Vec3::new(5.0, 1.0, 0.0), 1e-6));
        // The instance's transform applies after the object's: scaled by 2 about the origin.
        assert!(at(2).abs_diff_eq(Vec3::new(0.0, 2.0, 0.0), 1e-5));
        assert!(at(3).abs_diff_eq(Vec3::new(0.0, 0.0, -3.0), 1e-6));
        let name = |k: usize| s.materials[s.objects[k].material].name.as_str();
        assert_eq!((name(0), name(1), name(2)), ("red", "blue", "red"));
        for (bad, expected) in [
            (r#""instances": []"#, "empty \"instances\" list"),
            (
                r#""instances": [ { "material": "green" } ]"#,
                "\"green\", which is not defined",
            ),
            (r#""instances": [ { "spin": 1 } ]"#, "unknown field"),
        ] {
            let scene = format!(
                r#"{{ "objects": [ {{ "mesh": {{ "cube": {{ "size": 1 }} }}, {bad} }} ] }}"#
            );
            let e = load(&[("scene.json", &scene)]).unwrap_err().to_string();
            assert!(e.contains(expected), "{bad}: {e}");
        }
    }

    #[test]
    fn bad_normals_are_errors() {
        for (normals, expected) in [
            (r#"{ "crease": 200 }"#, "crease angle 200"),
            (r#"{ "crease": -1 }"#, "crease angle -1"),
            (r#""smooth""#, "unknown variant"),
            (r#"{ "crease": "30" }"#, "invalid type"),
        ] {
            let scene = format!(
                r#"{{ "objects": [ {{ "mesh": {{ "cube": {{ "size": 1 }} }}, "normals": {normals} }} ] }}"#
            );
            let e = load(&[("scene.json", &scene)]).unwrap_err().to_string();
            assert!(e.contains(expected), "{normals}: {e}");
        }
    }

    #[test]
    fn cameras_and_lights_take_defaults_for_missing_fields() {
        let (scene, _) = load(&[(
            "scene.json",
            r#"{ "camera": { "eye": [0, 1, 4] },
                 "lights": [ { "type": "point", "position": [1, 2, 3] },
                             { "type": "directional", "direction": [0, -1, 0] } ],
                 "objects": [ { "mesh": { "cube": { "size": 1 } } } ] }"#,
        )])
        .unwrap();
        let expect = Camera {
            eye: Vec3::new(0.0, 1.0, 4.0),
            ..Camera::default()
        };
        assert_eq!(scene.camera.eye, expect.eye);
        assert_eq!(scene.camera.target, expect.target);
        assert_eq!(
            (scene.camera.near, scene.camera.far),
            (expect.near, expect.far)
        );
        assert!((scene.camera.fov_y - expect.fov_y).abs() < 1e-6);
        assert_eq!(
            scene.lights,
            [
                Light::point(Vec3::new(1.0, 2.0, 3.0), Vec3::ONE, Vec3::X),
                Light::directional(-Vec3::Y, Vec3::ONE)
            ]
        );
    }

    #[test]
    fn several_cameras() {
        let cube = r#""objects": [ { "mesh": { "cube": { "size": 1 } } } ]"#;
        let text = format!(
            r#"{{ "cameras": [ {{ "eye": [0, 0, 5] }}, {{ "eye": [5, 0, 0], "fov_y_degrees": 30 }} ], {cube} }}"#
        );
        let loaded = load_views(&[("scene.json", &text)]).unwrap();
        assert_eq!(loaded.cameras.len(), 2);
        assert_eq!(loaded.scene.camera, loaded.cameras[0]);
        assert_eq!(loaded.cameras[1].eye, Vec3::new(5.0, 0.0, 0.0));
        let one = load_views(&[("scene.json", &format!("{{ {cube} }}"))]).unwrap();
        assert_eq!(one.cameras, [Camera::default()]);
        for (cameras, expected) in [
            (r#""camera": {}, "cameras": [{}]"#, "not both"),
            (r#""cameras": []"#, "no camera"),
            (r#""cameras": [{}, { "eye": [0, 0, 0] }]"#, "camera 1"),
        ] {
            let text = format!("{{ {cameras}, {cube} }}");
            let e = load_views(&[("scene.json", &text)])
                .unwrap_err()
                .to_string();
            assert!(e.contains(expected), "{cameras}: {e}");
        }
    }

    #[test]
    fn texture_maps_from_the_scene_file() {
        let dir = TempDir::new("maps");
        image::RgbImage::from_pixel(3, 2, image::Rgb([10, 20, 30]))
            .save(dir.0.join("t.png"))
            .unwrap();
        dir.write(
            "scene.json",
            r#"{
  "texture_filter": "nearest",
  "materials": {
    "a": { "diffuse_map": "t.png", "bump_map": { "file": "t.png", "scale": [2, 3], "offset": [0.5, 0], "clamp": true, "strength": 0.25 } },
    "b": { "normal_map": "nowhere.png" }
  },
  "objects": [
    { "mesh": { "plane": { "width": 1, "depth": 1 } }, "material": "a" },
    { "mesh": { "icosphere": { "radius": 1 } }, "material": "a" },
    { "mesh": { "cube": { "size": 1 } }, "material": "b" }
  ]
}"#,
        );
        let loaded = load_scene_views(&dir.0.join("scene.json")).unwrap();
        let s = &loaded.scene;
        assert_eq!(s.texture_filter, TextureFilter::Nearest);
        let a = s.materials.iter().find(|m| m.name == "a").unwrap();
        let kd = a.maps.get(MapKind::Diffuse).unwrap();
        let bump = a.maps.get(MapKind::Bump).unwrap();
        assert!(
            std::sync::Arc::ptr_eq(&kd.texture, &bump.texture),
            "one file, one texture"
        );
        assert_eq!((kd.scale, kd.clamp), (glam::Vec2::ONE, false));
        assert_eq!(
            (bump.scale, bump.offset, bump.clamp, bump.strength),
            (
                glam::Vec2::new(2.0, 3.0),
                glam::Vec2::new(0.5, 0.0),
                true,
                0.25
            )
        );
        let b = s.materials.iter().find(|m| m.name == "b").unwrap();
        assert!(!b.maps.any());
        let w = loaded.warnings.join("\n");
        assert!(
            w.contains("material `b`") && w.contains("nowhere.png"),
            "{w}"
        );
        assert!(w.contains("object 1 has no texture coordinates"), "{w}");
        // A filter that does not exist is an error naming the key.
        let e = load(&[(
            "scene.json",
            r#"{ "texture_filter": "cubic", "objects": [] }"#,
        )])
        .unwrap_err()
        .to_string();
        assert!(e.contains("texture_filter"), "{e}");
    }

    #[test]
    fn samples_and_sample_shading() {
        let (s, _) = load(&[(
            "scene.json",
            r#"{ "samples": 4, "sample_shading": true, "objects": [] }"#,
        )])
        .unwrap();
        assert_eq!(s.antialias.samples, 4);
        assert!(s.antialias.per_sample);
        let (s, _) = load(&[("scene.json", r#"{ "objects": [] }"#)]).unwrap();
        assert_eq!(s.antialias, crate::scene::Antialias::default());
        // A count not offered is an error naming the key and the counts offered.
        let e = load(&[("scene.json", r#"{ "samples": 3, "objects": [] }"#)])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("\"samples\"") && e.contains("1, 2, 4, 8, 16") && !e.contains('\n'),
            "{e}"
        );
        for bad in [
            r#""samples": -1"#,
            r#""samples": 4.5"#,
            r#""sample_shading": 1"#,
        ] {
            let text = format!("{{ {bad}, \"objects\": [] }}");
            assert!(load(&[("scene.json", &text)]).is_err(), "{bad}");
        }
    }
}
