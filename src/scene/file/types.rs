//! The serde types of a scene file: its format, one type per JSON object, and the small
//! conversions of their values into the scene's.  With the feature `schema` they also derive
//! the JSON Schema (docs/scene.schema.json), so the schema cannot drift from what the loader
//! accepts.

use super::super::mesh::NormalKind;
use super::super::{Camera, Shading};
use glam::{EulerRot, Mat4, Quat, Vec3};
use serde::Deserialize;
use std::collections::BTreeMap;

/// A fiatlux scene file (after its whole-line `//` comments are removed): camera, lights,
/// materials and objects.  Every key but "objects" is optional, and unknown keys are errors.
#[derive(Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[cfg_attr(
    feature = "schema",
    schemars(
        title = "fiatlux scene file",
        // The loader refuses a file with both; a schema states it as "not both required".
        extend("not" = { "required": ["camera", "cameras"] })
    )
)]
#[serde(deny_unknown_fields)]
pub(super) struct SceneFile {
    /// The camera (one view); each field optional.
    pub(super) camera: Option<CameraFile>,
    /// Several views, each like "camera" (instead of "camera").
    pub(super) cameras: Option<Vec<CameraFile>>,
    /// Ambient light I_a per RGB channel (default 0.2 each).
    pub(super) ambient: Option<[f32; 3]>,
    /// RGBA of the pixels no triangle covers (default [0.05, 0.05, 0.08, 1]).
    pub(super) background: Option<[f32; 4]>,
    /// Default shading model of materials that name none; "wireframe" draws the polygon
    /// edges alone (materials keep Phong).
    pub(super) shading: Option<SceneShadingFile>,
    /// Polygon edges drawn as lines.
    pub(super) wireframe: Option<WireframeFile>,
    /// How texture maps are filtered: "nearest", "bilinear", "trilinear" (default) or
    /// "anisotropic".
    // A string rather than an enum, so that the loader's error names the key and the filters;
    // the schema lists them all the same.
    #[cfg_attr(
        feature = "schema",
        schemars(extend("enum" = ["nearest", "bilinear", "trilinear", "anisotropic", null]))
    )]
    pub(super) texture_filter: Option<String>,
    /// Samples per pixel (multi-sample anti-aliasing): 1, 2, 4, 8 or 16.
    #[cfg_attr(feature = "schema", schemars(extend("enum" = [1, 2, 4, 8, 16, null])))]
    pub(super) samples: Option<u32>,
    /// Shade every sample at its own position instead of once per pixel and triangle.
    pub(super) sample_shading: Option<bool>,
    /// Materials by name, for the objects' "material".
    #[serde(default)]
    pub(super) materials: BTreeMap<String, MaterialFile>,
    /// Light sources, besides the ambient light.
    #[serde(default)]
    pub(super) lights: Vec<LightFile>,
    /// Shadow-map settings of the lights that cast shadows.
    pub(super) shadow: Option<ShadowFile>,
    /// The objects: a mesh each, placed once or once per instance.
    pub(super) objects: Vec<ObjectFile>,
}

#[derive(Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub(super) struct ShadowFile {
    /// Side of each shadow map in texels (default 1024).
    pub(super) map_size: Option<u32>,
    /// Side of the percentage-closer filter's kernel in texels, odd, at most 7; 1 is no
    /// filtering (default 3).
    pub(super) pcf: Option<u32>,
    /// Depth bias towards the light, in texels (default 1).
    pub(super) bias: Option<f32>,
    /// Offset of the point looked up along its normal, in texels (default 1).
    pub(super) normal_offset: Option<f32>,
}

/// A pinhole camera.  A missing field takes the default camera's: eye [0, 0, 5], target
/// [0, 0, 0], up [0, 1, 0], fov_y_degrees 45, near 0.1, far 100.
#[derive(Default, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(default, deny_unknown_fields)]
pub(super) struct CameraFile {
    /// Position of the eye.
    pub(super) eye: Option<[f32; 3]>,
    /// The point looked at.
    pub(super) target: Option<[f32; 3]>,
    /// The up direction (not parallel to the view).
    pub(super) up: Option<[f32; 3]>,
    /// Vertical field of view in degrees, between 0 and 180.
    pub(super) fov_y_degrees: Option<f32>,
    /// Distance of the near plane, above 0.
    pub(super) near: Option<f32>,
    /// Distance of the far plane, beyond the near plane.
    pub(super) far: Option<f32>,
    /// An orthographic camera: half the height of its view volume in world units (above 0);
    /// "fov_y_degrees" is then unused.  Absent: perspective.
    pub(super) ortho_half_height: Option<f32>,
}

impl CameraFile {
    pub(super) fn camera(&self) -> Camera {
        let d = Camera::default();
        Camera {
            eye: self.eye.map_or(d.eye, Vec3::from),
            target: self.target.map_or(d.target, Vec3::from),
            up: self.up.map_or(d.up, Vec3::from),
            fov_y: self.fov_y_degrees.map_or(d.fov_y, f32::to_radians),
            near: self.near.unwrap_or(d.near),
            far: self.far.unwrap_or(d.far),
            ortho_half_height: self.ortho_half_height,
        }
    }
}

/// A surface shading model: "flat" (once per triangle), "gouraud" (per vertex), "phong" (per
/// pixel), "toon" (Phong quantised into bands) or "pbr" (the metallic-roughness BRDF per
/// pixel).
#[derive(Clone, Copy, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "lowercase")]
pub(super) enum ShadingFile {
    Flat,
    Gouraud,
    Phong,
    Toon,
    Pbr,
}

/// The scene-wide "shading": a surface model, or "wireframe" for the polygon edges alone.
#[derive(Clone, Copy, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(untagged)]
pub(super) enum SceneShadingFile {
    Surface(ShadingFile),
    Wire(WireOnly),
}

#[derive(Clone, Copy, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "lowercase")]
pub(super) enum WireOnly {
    Wireframe,
}

#[derive(Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub(super) struct WireframeFile {
    /// Line width in pixels (default 1).
    pub(super) width: Option<f32>,
    /// Line colour (default 0.9 grey).
    pub(super) color: Option<[f32; 3]>,
    /// Lines alone instead of over the shaded image (default false; true with
    /// "shading": "wireframe").
    pub(super) alone: Option<bool>,
}

impl From<ShadingFile> for Shading {
    fn from(s: ShadingFile) -> Self {
        match s {
            ShadingFile::Flat => Shading::Flat,
            ShadingFile::Gouraud => Shading::Gouraud,
            ShadingFile::Phong => Shading::Phong,
            ShadingFile::Toon => Shading::Toon { bands: 4 },
            ShadingFile::Pbr => Shading::Pbr,
        }
    }
}

#[derive(Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub(super) struct MaterialFile {
    /// k_a per RGB channel (default 0.2 each).
    pub(super) ambient: Option<[f32; 3]>,
    /// k_d per RGB channel (default 0.8 each).
    pub(super) diffuse: Option<[f32; 3]>,
    /// k_s per RGB channel (default 0.3 each).
    pub(super) specular: Option<[f32; 3]>,
    /// The specular exponent n (default 32).
    pub(super) shininess: Option<f32>,
    /// Draw back faces, lit with the negated normal, instead of culling them.
    #[serde(default)]
    pub(super) two_sided: bool,
    /// This material's shading model (default: the scene's "shading", else Phong).
    pub(super) shading: Option<ShadingFile>,
    /// The half vector's (N·H)^n instead of (R·V)^n.
    #[serde(default)]
    pub(super) blinn: bool,
    /// Levels of toon shading (default 4).
    pub(super) toon_bands: Option<u32>,
    /// "pbr" shading: the base colour (default: "diffuse", or its default).
    pub(super) base_color: Option<[f32; 3]>,
    /// "pbr" shading: metalness in [0, 1] (default 0).
    pub(super) metallic: Option<f32>,
    /// "pbr" shading: perceptual roughness in [0, 1] (default: the roughness whose lobe has
    /// the "shininess", (2 / (n + 2))^(1/4)).
    pub(super) roughness: Option<f32>,
    /// "pbr" shading: emitted radiance per RGB channel (default 0).
    pub(super) emission: Option<[f32; 3]>,
    /// Multiplies k_d per channel.
    pub(super) diffuse_map: Option<MapFile>,
    /// Multiplies k_a per channel.
    pub(super) ambient_map: Option<MapFile>,
    /// Multiplies k_s per channel.
    pub(super) specular_map: Option<MapFile>,
    /// Multiplies the shininess n by its red channel.
    pub(super) shininess_map: Option<MapFile>,
    /// A height map (red channel) that perturbs the normal (Blinn's bump mapping).
    pub(super) bump_map: Option<MapFile>,
    /// A tangent-space normal map (OpenGL convention) that replaces the normal.
    pub(super) normal_map: Option<MapFile>,
    /// A cut-out's alpha: its alpha channel, or the red channel of an image without one.
    /// Where "alpha" times it is below "alpha_cutoff" the surface has a hole.
    pub(super) alpha_map: Option<MapFile>,
    /// A cut-out's constant alpha, multiplying the map's (default 1).
    pub(super) alpha: Option<f32>,
    /// The threshold of a cut-out (default 0.5 when "alpha_map" or "alpha" is given).
    pub(super) alpha_cutoff: Option<f32>,
}

/// A texture map: a file name (relative to the scene file), or the file with options.
#[derive(Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(untagged)]
pub(super) enum MapFile {
    File(String),
    Options(MapOptionsFile),
}

#[derive(Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub(super) struct MapOptionsFile {
    /// The image file (PNG, JPEG, TGA or BMP), relative to the scene file.
    pub(super) file: String,
    /// Texture coordinates become uv * scale + offset (default [1, 1]).
    pub(super) scale: Option<[f32; 2]>,
    /// See "scale" (default [0, 0]).
    pub(super) offset: Option<[f32; 2]>,
    /// Clamp to the edge texels instead of repeating.
    #[serde(default)]
    pub(super) clamp: bool,
    /// Bump maps: the slope of a height step of 1 per texel (MTL -bm).
    pub(super) strength: Option<f32>,
}

#[derive(Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub(super) enum LightFile {
    /// A point light.
    Point {
        /// Its position.
        position: [f32; 3],
        /// I_p per RGB channel (default [1, 1, 1]).
        #[serde(default = "white")]
        intensity: [f32; 3],
        /// [a, b, c] of f_att = 1 / (a + b d + c d²) (default [1, 0, 0]).
        #[serde(default = "no_attenuation")]
        attenuation: [f32; 3],
        /// The distance beyond which it gives no light: f_att is multiplied by
        /// clamp(1 - (d / range)^4, 0, 1)^2 (default: no limit).
        range: Option<f32>,
        /// Whether the light casts shadows.
        #[serde(default)]
        shadows: bool,
    },
    /// A spot light: a cone around its direction.
    Spot {
        /// Its position.
        position: [f32; 3],
        /// The cone's axis.
        direction: [f32; 3],
        /// The cone's half-angle in degrees.
        cutoff_degrees: f32,
        /// The falloff (s·v_s)^exponent towards the cone's edge (default 0).
        #[serde(default)]
        exponent: f32,
        /// I_p per RGB channel (default [1, 1, 1]).
        #[serde(default = "white")]
        intensity: [f32; 3],
        /// [a, b, c] of f_att = 1 / (a + b d + c d²) (default [1, 0, 0]).
        #[serde(default = "no_attenuation")]
        attenuation: [f32; 3],
        /// The distance beyond which it gives no light, as for point lights (default: no limit).
        range: Option<f32>,
        /// Whether the light casts shadows.
        #[serde(default)]
        shadows: bool,
    },
    /// A directional light, without attenuation.
    Directional {
        /// The direction the light travels in.
        direction: [f32; 3],
        /// I_p per RGB channel (default [1, 1, 1]).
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
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub(super) enum MeshFile {
    /// A UV sphere centred at the origin.
    Sphere {
        radius: f32,
        #[serde(default = "default_segments")]
        segments: u32,
        #[serde(default = "default_rings")]
        rings: u32,
    },
    /// A subdivided icosahedron: 20 * 4^subdivisions triangles.
    Icosphere {
        radius: f32,
        #[serde(default = "default_subdivisions")]
        subdivisions: u32,
    },
    /// A cube of side "size", centred at the origin.
    Cube { size: f32 },
    /// A plane in x-z, facing +y, of segments x segments quads.
    Plane {
        width: f32,
        depth: f32,
        #[serde(default = "one")]
        segments: u32,
    },
    /// A torus around the y axis: radius "major" of the ring, "minor" of the tube.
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
    /// A glTF 2.0 file (.gltf or .glb), relative to the scene file: every mesh its default
    /// scene places, with the nodes' transforms under the object's own.  Its materials are
    /// used unless the object names one; its cameras and lights are not (the scene file's
    /// are).
    Gltf(String),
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

/// How an object's vertex normals are recomputed: "average" (plain average of the adjacent
/// face normals), "area" (area-weighted), "angle" (angle-weighted) or {"crease": degrees}.
#[derive(Clone, Copy, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
// serde's external tagging gives exactly these spellings.
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub(super) enum NormalsFile {
    Average,
    Area,
    Angle,
    /// Edges sharper than this many degrees (0 to 180) keep separate normals.
    Crease(#[cfg_attr(feature = "schema", schemars(range(min = 0, max = 180)))] f32),
}

/// How `bump` / `map_Bump` images are read (see `ObjectFile::bump`).
#[derive(Clone, Copy, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub(super) enum BumpFile {
    Auto,
    Height,
    Normal,
}

impl BumpFile {
    /// The loader's reading.
    pub(super) fn reading(self) -> crate::scene::obj::BumpReading {
        use crate::scene::obj::BumpReading;
        match self {
            BumpFile::Auto => BumpReading::Auto,
            BumpFile::Height => BumpReading::Height,
            BumpFile::Normal => BumpReading::Normal,
        }
    }
}

impl NormalsFile {
    /// The kind, or why the file's value is unusable.  `Mesh::compute_normals` would clamp a
    /// crease angle outside 0..=180, but in a hand-written file that is more likely a typo
    /// (radians, a sign) than a wish for flat or fully smooth normals.
    pub(super) fn kind(self) -> std::result::Result<NormalKind, String> {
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
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub(super) struct ObjectFile {
    /// The mesh: a procedural one or an OBJ file.
    pub(super) mesh: MeshFile,
    /// A material of "materials" (default: an OBJ's own MTL materials, else a default one).
    pub(super) material: Option<String>,
    /// Recompute the vertex normals this way; without it procedural meshes keep their
    /// analytic normals and OBJ files their own (computed, angle-weighted, where they have
    /// none).
    pub(super) normals: Option<NormalsFile>,
    /// How an OBJ file's `bump` / `map_Bump` images are read: "auto" (a normal map when the
    /// image looks like one, the default), "height" (the MTL specification's reading) or
    /// "normal" (a tangent-space normal map, as Blender writes them).
    pub(super) bump: Option<BumpFile>,
    /// Translation, applied last.
    #[serde(default)]
    pub(super) translate: [f32; 3],
    /// Rotation about x, then y, then z, in degrees.
    #[serde(default)]
    pub(super) rotate_degrees: [f32; 3],
    /// Uniform scale (default 1).
    #[serde(default = "unit_scale")]
    pub(super) scale: f32,
    /// Places the mesh once per entry instead of once: each entry's transform applies after
    /// the object's own, and its material (if named) replaces the object's.  The mesh is
    /// loaded or generated once and stored once on the device.
    pub(super) instances: Option<Vec<InstanceFile>>,
}

/// One placement of an object's mesh.
#[derive(Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub(super) struct InstanceFile {
    /// Replaces the object's material.
    pub(super) material: Option<String>,
    /// Translation, applied last.
    #[serde(default)]
    pub(super) translate: [f32; 3],
    /// Rotation about x, then y, then z, in degrees.
    #[serde(default)]
    pub(super) rotate_degrees: [f32; 3],
    /// Uniform scale (default 1).
    #[serde(default = "unit_scale")]
    pub(super) scale: f32,
}

/// The transform of `translate`, `rotate_degrees` (x, then y, then z) and a uniform `scale`.
pub(super) fn placement(translate: [f32; 3], rotate_degrees: [f32; 3], scale: f32) -> Mat4 {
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

/// Triangles a procedural mesh will have, computed before building it (saturating).
pub(super) fn generated_triangles(mesh: &MeshFile) -> u64 {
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
        MeshFile::Obj(_) | MeshFile::Gltf(_) => 0,
    }
}
