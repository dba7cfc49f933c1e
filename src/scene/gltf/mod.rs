//! glTF 2.0 loading: `.gltf` with external or embedded (`data:` URI) buffers, and `.glb`.
//!
//! The `gltf` crate parses the JSON and the binary container and checks that every index in
//! the document refers to something that exists.  Everything it leaves unchecked, and that a
//! hostile file could use to make it read out of bounds, is checked here before any data is
//! read: each bufferView lies inside its buffer, each accessor inside its bufferView, each
//! attribute has the component type and size the specification prescribes, indices lie below
//! the vertex count, the node graph is a forest.  A parser panic that still gets through is
//! caught and reported as an error, never passed on.
//!
//! What is read, and how it maps onto the project's scene model:
//! - **Nodes** of the default scene (or the one chosen), with TRS or matrix transforms
//!   composed down the hierarchy.  A mesh used by several nodes is stored once and placed as
//!   instances.  A node whose world transform mirrors (negative determinant) gets the
//!   primitive with its winding reversed, as the specification asks, stored once more.
//! - **Primitives** of mode TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN (strips and fans are
//!   converted with the specification's vertex order); POINTS and LINES* are skipped with one
//!   warning.  Indices of u8, u16 or u32, or none.  Triangles that repeat an index (strip
//!   restarts) are dropped.
//! - **Attributes**: POSITION; NORMAL (without it, flat normals, as the specification
//!   requires: vertices are split where faces meet at more than [`FLAT_CREASE_DEGREES`]);
//!   TEXCOORD_0 (float, or normalized u8/u16), with v flipped into the project's convention
//!   (v = 0 at the bottom of the image).  TANGENT is not read: normal maps take their
//!   tangent frame from each triangle's texture coordinates, as for OBJ, which agrees with
//!   MikkTSpace on meshes whose UV layout is not sheared.  COLOR_0, TEXCOORD_1, joints,
//!   weights and morph targets are ignored with one warning each.
//! - **Materials**: see [`metallic_roughness`] for the rule that maps metallic-roughness
//!   factors onto the lecture's Phong coefficients; baseColorTexture multiplies k_d and k_a,
//!   normalTexture is a tangent-space normal map, a metallicRoughnessTexture scales the
//!   factors by its mean (with a warning), emissiveFactor is the emission.  alphaMode MASK
//!   is a cut-out ([`super::Cutout`]) of the base colour's alpha at alphaCutoff; BLEND is cut
//!   at 0.5 the same way, with a warning.  Occlusion and emissive textures are not applied yet
//!   (one warning each).
//!   `doubleSided` is the project's two-sided flag.
//! - **Samplers**: REPEAT, CLAMP_TO_EDGE and MIRRORED_REPEAT per axis ([`super::Wrap`]).  Filters
//!   are the scene's [`super::TextureFilter`], not the sampler's.
//!   KHR_texture_transform's offset, rotation and scale apply.
//! - **KHR_lights_punctual**: point, spot and directional lights with I_p = colour x
//!   intensity / pi (glTF's intensities are photometric and its diffuse BRDF is k_d / pi,
//!   the lecture's diffuse term k_d I_p (N.L)); inverse-square falloff times the range window
//!   ([`Light::with_range`]); a spot's smooth falloff becomes the exponent that halves the
//!   intensity midway between its inner and outer angles (`nodes.rs`).
//! - **Cameras**: perspective and orthographic ([`GltfCamera`]); the image's aspect ratio is
//!   used, not the camera's `aspectRatio` or `xmag`.
//! - **Extensions**: a file that *requires* an extension other than KHR_lights_punctual and
//!   KHR_texture_transform is refused with one line naming it; optional ones that are not
//!   read get one warning listing them.
//!
//! Animations and skins are not played: a file renders in its rest pose.

mod data;
mod material;
mod nodes;
mod primitive;

pub use material::metallic_roughness;
pub use nodes::{GltfCamera, GltfProjection};

use super::mesh::NormalKind;
use super::{Light, Material, Mesh};
use crate::{Error, Result};
use ::gltf::mesh::Semantic;
use data::{check_views, read_buffers};
use glam::Mat4;
use material::{convert_material, Textures};
use nodes::{convert_camera, convert_light};
use primitive::Loader;
use std::collections::BTreeSet;
use std::panic::AssertUnwindSafe;
use std::path::Path;
use std::sync::Arc;

/// Extensions a file may require: the ones this loader reads.
pub const SUPPORTED_REQUIRED: [&str; 2] = ["KHR_lights_punctual", "KHR_texture_transform"];

/// Faces of a mesh without NORMAL that meet at more than this angle get separate vertices
/// (flat shading, as the specification requires).  Not 0: faces that are coplanar up to
/// rounding must share their vertices, or a flat quad would be split along its diagonal.
pub const FLAT_CREASE_DEGREES: f32 = 0.5;

/// Largest specular exponent [`metallic_roughness`] gives (roughness near 0): a highlight
/// this narrow is already below a pixel on most surfaces.
pub const MAX_SHININESS: f32 = 2048.0;

/// What [`load_gltf`] does beyond parsing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GltfOptions {
    /// Which of the file's scenes to load: `None` for its default scene (the first one when
    /// it names none).
    pub scene: Option<usize>,
    /// `None`: the file's normals, flat normals where a primitive has none.  `Some(kind)`:
    /// every mesh's normals computed with `kind`.
    pub normals: Option<NormalKind>,
}

/// One mesh placed by a node.
#[derive(Clone, Debug)]
pub struct GltfObject {
    /// The geometry, shared by every node that places the same primitive with the same
    /// handedness.
    pub mesh: Arc<Mesh>,
    /// The node's world transform.
    pub transform: Mat4,
    /// Index into [`GltfModel::materials`]; `None` for the specification's default material
    /// (use [`Material::default`]).
    pub material: Option<usize>,
}

/// Everything [`load_gltf`] read from a file.
#[derive(Clone, Debug, Default)]
pub struct GltfModel {
    /// Every mesh primitive placed by a node of the scene, in node order (depth first).
    pub objects: Vec<GltfObject>,
    /// The file's materials, in file order (a primitive's material index is the file's).
    pub materials: Vec<Material>,
    /// The scene's KHR_lights_punctual lights, placed by their nodes.
    pub lights: Vec<Light>,
    /// The scene's cameras, placed by their nodes, in node order.
    pub cameras: Vec<GltfCamera>,
    /// Problems that did not stop loading, one sentence each.
    pub warnings: Vec<String>,
}

impl GltfModel {
    /// Total number of triangles over all placed objects.
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangles.len()).sum()
    }
}

/// Whether the file at `path` is glTF: a `.gltf` or `.glb` extension (any case), or a file
/// that starts with the binary container's magic `glTF`.
pub fn is_gltf(path: &Path) -> bool {
    let by_name = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
    by_name || {
        use std::io::Read;
        let mut magic = [0u8; 4];
        std::fs::File::open(path)
            .and_then(|mut f| f.read_exact(&mut magic))
            .is_ok_and(|_| &magic == b"glTF")
    }
}

/// Loads a glTF 2.0 file (`.gltf` or `.glb`) with the buffers and images it refers to
/// (relative to its folder, found as [`super::asset_path::find`] finds MTL maps).
///
/// Errors are [`Error::Load`] with one line saying what is wrong and where (which buffer,
/// accessor, primitive or node): an unreadable or malformed file, a truncated binary chunk, a
/// buffer that is missing or shorter than declared, data out of bounds, indices out of range,
/// a cycle in the node graph, a required extension that is not supported, or no triangles.
/// An image that cannot be read only loses its maps, with a warning.
///
/// ```no_run
/// use fiatlux::scene::gltf::{load_gltf, GltfOptions};
/// let model = load_gltf("Duck.glb".as_ref(), &GltfOptions::default())?;
/// println!("{} triangles, {} materials", model.triangle_count(), model.materials.len());
/// # Ok::<(), fiatlux::Error>(())
/// ```
pub fn load_gltf(path: &Path, options: &GltfOptions) -> Result<GltfModel> {
    let fail = |message: String| Error::Load {
        path: path.to_path_buf(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    match std::panic::catch_unwind(AssertUnwindSafe(|| load_bytes(&bytes, &dir, options))) {
        Ok(loaded) => loaded.map_err(fail),
        Err(_) => Err(fail("the glTF parser failed on this file".into())),
    }
}

/// [`load_gltf`] on the file's bytes, resolving references against `dir`.
fn load_bytes(
    bytes: &[u8],
    dir: &Path,
    options: &GltfOptions,
) -> std::result::Result<GltfModel, String> {
    let first = bytes.iter().copied().find(|b| !b.is_ascii_whitespace());
    if !bytes.starts_with(b"glTF") && first != Some(b'{') {
        return Err("not a glTF 2.0 file (neither the binary container nor JSON)".into());
    }
    let invalid = |e: ::gltf::Error| format!("not a valid glTF 2.0 file: {e}");
    let ::gltf::Gltf { document, blob } =
        ::gltf::Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    // The crate's validation reads each primitive's POSITION accessor (for its min and max)
    // before it has checked that the accessor exists: check that first.
    let json = document.as_json();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = ::gltf::json::validation::Checked::Valid(Semantic::Positions);
            if let Some(index) = primitive.attributes.get(&position) {
                if index.value() >= json.accessors.len() {
                    return Err(format!(
                        "mesh {m} primitive {p}: POSITION names accessor {}, but the file has {}",
                        index.value(),
                        json.accessors.len()
                    ));
                }
            }
        }
    }
    let document = ::gltf::Document::from_json(document.into_json()).map_err(invalid)?;
    let mut warnings = Vec::new();
    check_extensions(&document, &mut warnings)?;
    let buffers = read_buffers(&document, blob, dir, &mut warnings)?;
    check_views(&document, &buffers)?;

    let scene = match options.scene {
        Some(i) => document.scenes().nth(i).ok_or_else(|| {
            format!(
                "has {} scene(s); scene {i} does not exist",
                document.scenes().len()
            )
        })?,
        None => match document
            .default_scene()
            .or_else(|| document.scenes().next())
        {
            Some(s) => s,
            None => return Err("has no scene to render".into()),
        },
    };

    let mut loader = Loader::new(&buffers, options, warnings);
    let mut model = GltfModel::default();
    let mut textures = Textures::new(document.as_json(), dir, &buffers);
    model.materials = document
        .materials()
        .map(|m| convert_material(&m, &mut textures, &mut loader.warnings))
        .collect();
    loader.warnings.append(&mut textures.warnings);

    // Depth first over the scene's trees; a node met twice means the graph is not a forest.
    let mut seen = BTreeSet::new();
    let mut stack: Vec<(::gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        if !seen.insert(node.index()) {
            return Err(format!(
                "node {} is reached twice: the node graph has a cycle or a node with two parents",
                node.index()
            ));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(format!("node {} has a non-finite transform", node.index()));
        }
        if let Some(mesh) = node.mesh() {
            loader.place_mesh(&mesh, world, &mut model.objects)?;
        }
        if let Some(camera) = node.camera() {
            model.cameras.push(convert_camera(&camera, world));
        }
        if let Some(light) = node.light() {
            model.lights.push(convert_light(&light, world));
        }
        let children: Vec<_> = node.children().collect();
        for child in children.into_iter().rev() {
            stack.push((child, world));
        }
    }
    if model.objects.is_empty() {
        return Err("the scene has no triangles".into());
    }
    if document.animations().len() > 0 || document.skins().len() > 0 {
        loader
            .warnings
            .push("animations and skins are not played: the file renders in its rest pose".into());
    }
    model.warnings = loader.warnings;
    dedup_keep_order(&mut model.warnings);
    Ok(model)
}

/// Removes repeated warnings, keeping the first of each.
fn dedup_keep_order(warnings: &mut Vec<String>) {
    let mut seen = std::collections::HashSet::new();
    warnings.retain(|w| seen.insert(w.clone()));
}

/// Refuses required extensions that are not read; one warning for optional ones.
fn check_extensions(
    document: &::gltf::Document,
    warnings: &mut Vec<String>,
) -> std::result::Result<(), String> {
    if let Some(name) = document
        .extensions_required()
        .find(|e| !SUPPORTED_REQUIRED.contains(e))
    {
        return Err(format!(
            "requires the extension {name}, which fiatlux does not support"
        ));
    }
    let ignored: Vec<&str> = document
        .extensions_used()
        .filter(|e| !SUPPORTED_REQUIRED.contains(e))
        .collect();
    if !ignored.is_empty() {
        warnings.push(format!(
            "ignores the optional extension(s) {}",
            ignored.join(", ")
        ));
    }
    Ok(())
}
