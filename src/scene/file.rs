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
//!   "objects": [ { "mesh": { "sphere": { "radius": 1 } }, "material": "red" } ]
//! }
//! ```
//!
//! The README documents every field.

use super::{obj, procedural, Camera, Light, Material, Mesh, Scene, Shading};
use crate::{Error, Result};
use glam::{EulerRot, Mat4, Quat, Vec3, Vec4};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    #[serde(default)]
    camera: CameraFile,
    ambient: Option<[f32; 3]>,
    background: Option<[f32; 4]>,
    /// Default shading model of materials that name none.
    shading: Option<ShadingFile>,
    #[serde(default)]
    materials: BTreeMap<String, MaterialFile>,
    #[serde(default)]
    lights: Vec<LightFile>,
    objects: Vec<ObjectFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    eye: [f32; 3],
    target: [f32; 3],
    up: [f32; 3],
    fov_y_degrees: f32,
    near: f32,
    far: f32,
}

impl Default for CameraFile {
    fn default() -> Self {
        let c = Camera::default();
        CameraFile {
            eye: c.eye.into(),
            target: c.target.into(),
            up: c.up.into(),
            fov_y_degrees: c.fov_y.to_degrees(),
            near: c.near,
            far: c.far,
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
}

#[derive(Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
enum LightFile {
    Point {
        position: [f32; 3],
        intensity: [f32; 3],
        #[serde(default = "no_attenuation")]
        attenuation: [f32; 3],
    },
    Spot {
        position: [f32; 3],
        direction: [f32; 3],
        cutoff_degrees: f32,
        #[serde(default)]
        exponent: f32,
        intensity: [f32; 3],
        #[serde(default = "no_attenuation")]
        attenuation: [f32; 3],
    },
    Directional {
        direction: [f32; 3],
        intensity: [f32; 3],
    },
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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectFile {
    mesh: MeshFile,
    material: Option<String>,
    #[serde(default)]
    translate: [f32; 3],
    /// Rotation about x, then y, then z, in degrees.
    #[serde(default)]
    rotate_degrees: [f32; 3],
    #[serde(default = "unit_scale")]
    scale: f32,
}

fn unit_scale() -> f32 {
    1.0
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
/// the warnings of any OBJ files it loads.
pub fn load_scene(path: &Path) -> Result<(Scene, Vec<String>)> {
    let err = |message: String| Error::Load {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let file: SceneFile = serde_json::from_str(&strip_comments(&text))
        .map_err(|e| err(format!("line {}: {e}", e.line())))?;
    let mut warnings = Vec::new();
    let c = &file.camera;
    let mut scene = Scene::new(Camera {
        eye: c.eye.into(),
        target: c.target.into(),
        up: c.up.into(),
        fov_y: c.fov_y_degrees.to_radians(),
        near: c.near,
        far: c.far,
    });
    if let Some(a) = file.ambient {
        scene.ambient = a.into();
    }
    if let Some(b) = file.background {
        scene.background = Vec4::from(b);
    }
    let default_shading = file.shading.map(Shading::from).unwrap_or_default();
    let mut names = BTreeMap::new();
    for (name, m) in &file.materials {
        let d = Material::default();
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
            } => Light::point(position.into(), intensity.into(), attenuation.into()),
            LightFile::Spot {
                position,
                direction,
                cutoff_degrees,
                exponent,
                intensity,
                attenuation,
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
            } => Light::directional(direction.into(), intensity.into()),
        })
        .collect();
    let mut default_material = None;
    for (i, o) in file.objects.iter().enumerate() {
        let named = match &o.material {
            Some(name) => Some(*names.get(name).ok_or_else(|| {
                err(format!(
                    "object {i} uses material \"{name}\", which is not defined"
                ))
            })?),
            None => None,
        };
        let r = o.rotate_degrees.map(f32::to_radians);
        let transform = Mat4::from_scale_rotation_translation(
            Vec3::splat(o.scale),
            Quat::from_euler(EulerRot::ZYX, r[2], r[1], r[0]),
            o.translate.into(),
        );
        let mut fallback = |scene: &mut Scene| {
            *default_material.get_or_insert_with(|| {
                scene.add_material(Material {
                    shading: default_shading,
                    ..Material::default()
                })
            })
        };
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
        if let Some(mesh) = generated {
            let m = named.unwrap_or_else(|| fallback(&mut scene));
            scene.add_object(mesh, transform, m);
            continue;
        }
        let MeshFile::Obj(relative) = &o.mesh else {
            unreachable!("every generated mesh continued above")
        };
        let obj_path = path.parent().unwrap_or(Path::new(".")).join(relative);
        let model = obj::load_obj(&obj_path)?;
        warnings.extend(model.warnings);
        let base = scene.materials.len();
        if named.is_none() {
            for mut m in model.materials {
                m.shading = default_shading;
                scene.materials.push(m);
            }
        }
        for (mesh, material) in model.meshes {
            let m = match (named, material) {
                (Some(m), _) => m,
                (None, Some(k)) => base + k,
                (None, None) => fallback(&mut scene),
            };
            scene.add_object(mesh, transform, m);
        }
    }
    scene.validate().map_err(|e| err(e.to_string()))?;
    Ok((scene, warnings))
}
