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
//!                // "normals": "average" | "area" | "angle" | { "crease": degrees };
//!                // an OBJ's "bump": "auto" | "height" | "normal"
//!                { "mesh": { "cube": { "size": 1 } }, "normals": { "crease": 30 } },
//!                // One mesh placed several times, stored once.
//!                { "mesh": { "torus": { "major": 1, "minor": 0.3 } },
//!                  "instances": [ { "translate": [2, 0, 0] }, { "scale": 0.5, "material": "red" } ] } ]
//! }
//! ```
//!
//! docs/scene-format.md documents every field, and docs/scene.schema.json is the JSON Schema of
//! the format (generated from the types in `types.rs` by `schema()`, feature `schema`).
//!
//! The module is split by concern: `types` holds the serde types (the format itself), `maps` a
//! material's texture maps, and this file turns a parsed file into a [`Scene`].

mod maps;
#[cfg(test)]
mod tests;
mod types;

use super::texture::{TextureCache, TextureFilter};
use super::{gltf, obj, procedural, Camera, Light, Material, Mesh, Pbr, Scene, Shading};
use crate::{Error, Result};
use glam::{Mat4, Vec3, Vec4};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use types::{
    generated_triangles, placement, BumpFile, CameraFile, LightFile, MeshFile, NormalsFile,
    SceneFile, SceneShadingFile,
};

/// Most triangles the procedural meshes of one scene file may ask for: a file is user input,
/// and `"segments": 1e9` must be an error, not an attempt at a 50 GB mesh.
pub const MAX_GENERATED_TRIANGLES: u64 = 20_000_000;

/// Removes whole-line `//` comments, keeping line numbers for serde's error positions.  What
/// is left of a scene file is plain JSON, which `schema()` (feature `schema`) describes.
pub fn strip_comments(text: &str) -> String {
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

/// Loads a scene description file (see the module docs and docs/scene-format.md).  Returns the
/// scene and the warnings of any OBJ files it loads.  A file that lists several `"cameras"`
/// gives the scene the first; [`load_scene_views`] returns them all.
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
        let diffuse = m.diffuse.map_or(d.diffuse, Vec3::from);
        let shininess = m.shininess.unwrap_or(d.shininess);
        let phong_like = Pbr::from_phong(diffuse, shininess);
        let material = Material {
            name: name.clone(),
            ambient: m.ambient.map_or(d.ambient, Vec3::from),
            diffuse,
            specular: m.specular.map_or(d.specular, Vec3::from),
            shininess,
            pbr: Pbr {
                base_color: m.base_color.map_or(phong_like.base_color, Vec3::from),
                metallic: m.metallic.unwrap_or(0.0),
                roughness: m.roughness.unwrap_or(phong_like.roughness),
                emission: m.emission.map_or(Vec3::ZERO, Vec3::from),
            },
            two_sided: m.two_sided,
            shading: match (
                m.shading.map_or(default_shading, Shading::from),
                m.toon_bands,
            ) {
                (Shading::Toon { .. }, Some(bands)) => Shading::Toon { bands },
                (shading, _) => shading,
            },
            blinn: m.blinn,
            cutout: m.cutout(),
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
                range,
                ..
            } => Light::Point {
                position: position.into(),
                intensity: intensity.into(),
                attenuation: attenuation.into(),
                range,
            },
            LightFile::Spot {
                position,
                direction,
                cutoff_degrees,
                exponent,
                intensity,
                attenuation,
                range,
                ..
            } => Light::Spot {
                position: position.into(),
                direction: direction.into(),
                cutoff: cutoff_degrees.to_radians(),
                exponent,
                intensity: intensity.into(),
                attenuation: attenuation.into(),
                range,
            },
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
            MeshFile::Obj(_) | MeshFile::Gltf(_) => None,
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
        let dir = path.parent().unwrap_or(Path::new("."));
        // (mesh, transform within the file, the file's material) of every mesh the file holds.
        let (meshes, materials): (Vec<FileMesh>, Vec<Material>) = match &o.mesh {
            MeshFile::Obj(relative) => {
                let options = obj::LoadOptions {
                    normals,
                    bump: o.bump.map(BumpFile::reading).unwrap_or_default(),
                };
                let model = obj::load_obj_with(&dir.join(relative), &options)
                    .map_err(|e| err(format!("object {i}: {e}")))?;
                warnings.extend(model.warnings);
                let meshes = model
                    .meshes
                    .into_iter()
                    .map(|(mesh, material)| (Arc::new(mesh), Mat4::IDENTITY, material))
                    .collect();
                (meshes, model.materials)
            }
            MeshFile::Gltf(relative) => {
                if o.bump.is_some() {
                    return Err(err(format!(
                        "object {i}: \"bump\" applies to OBJ files (glTF names its normal maps)"
                    )));
                }
                let options = gltf::GltfOptions {
                    scene: None,
                    normals,
                };
                let model = gltf::load_gltf(&dir.join(relative), &options)
                    .map_err(|e| err(format!("object {i}: {e}")))?;
                warnings.extend(model.warnings);
                let meshes = model
                    .objects
                    .into_iter()
                    .map(|g| (g.mesh, g.transform, g.material))
                    .collect();
                (meshes, model.materials)
            }
            _ => unreachable!("every generated mesh continued above"),
        };
        let base = scene.materials.len();
        if placements.iter().any(|(_, m)| m.is_none()) {
            for mut m in materials {
                m.shading = default_shading;
                scene.materials.push(m);
            }
        }
        for &(t, named) in &placements {
            for (mesh, within, material) in &meshes {
                let t = t * *within;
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

/// A mesh of an OBJ or glTF file: its transform within the file and the file's material.
type FileMesh = (Arc<Mesh>, Mat4, Option<usize>);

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

/// The JSON Schema (draft 2020-12) of scene files, generated from the types the loader
/// deserializes; docs/scene.schema.json is its committed copy.  It describes a file after
/// [`strip_comments`], and like the loader it rejects unknown keys.  What it cannot say is left
/// to the loader: that the materials named exist, that lists are not empty, that a camera is
/// not degenerate, that the scene is within the renderers' limits, and whatever the OBJ and
/// texture files referred to contain.
#[cfg(feature = "schema")]
pub fn schema() -> serde_json::Value {
    serde_json::to_value(schemars::schema_for!(SceneFile))
        .expect("a generated schema is plain JSON")
}
