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
//!   factors by its mean (with a warning), emissiveFactor is the emission.  Occlusion and
//!   emissive textures, and alpha modes other than OPAQUE, are not applied yet (one warning
//!   each).
//!   `doubleSided` is the project's two-sided flag.
//! - **Samplers**: REPEAT, CLAMP_TO_EDGE and MIRRORED_REPEAT per axis ([`Wrap`]).  Filters
//!   are the scene's [`super::TextureFilter`], not the sampler's.
//!   KHR_texture_transform's offset and scale apply; a rotation is ignored with a warning.
//! - **KHR_lights_punctual**: see [`convert_light`].
//! - **Cameras**: perspective and orthographic ([`GltfCamera`]); the image's aspect ratio is
//!   used, not the camera's `aspectRatio` or `xmag`.
//! - **Extensions**: a file that *requires* an extension other than KHR_lights_punctual and
//!   KHR_texture_transform is refused with one line naming it; optional ones that are not
//!   read get one warning listing them.
//!
//! Animations and skins are not played: a file renders in its rest pose.

use super::mesh::NormalKind;
use super::texture::{MapKind, Texture, TextureCache, TextureMap, Wrap};
use super::{asset_path, Camera, Light, Material, Mesh, Pbr, Shading};
use crate::{Error, Result};
use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::mesh::{Mode, Semantic};
use ::gltf::texture::WrappingMode;
use glam::{Mat4, Vec2, Vec3};
use std::collections::{BTreeSet, HashMap};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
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

/// A camera as a node places it.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfCamera {
    /// The camera's name in the file, or `camera N`.
    pub name: String,
    /// World position of the eye.
    pub eye: Vec3,
    /// Unit viewing direction (the node's -Z).
    pub forward: Vec3,
    /// Up direction (the node's +Y).
    pub up: Vec3,
    /// The projection.
    pub projection: GltfProjection,
}

/// A glTF camera's projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GltfProjection {
    /// Perspective: vertical field of view in radians, near and (optional) far distance.
    Perspective {
        /// Vertical field of view in radians.
        yfov: f32,
        /// Near plane distance.
        znear: f32,
        /// Far plane distance; `None` for an infinite projection.
        zfar: Option<f32>,
    },
    /// Orthographic: half the width and height of the view volume, near and far.
    Orthographic {
        /// Half the view volume's width.
        xmag: f32,
        /// Half the view volume's height.
        ymag: f32,
        /// Near plane distance.
        znear: f32,
        /// Far plane distance.
        zfar: f32,
    },
}

impl GltfCamera {
    /// The project's camera for this one.  `bounds` (the scene's world box) sets the far
    /// plane of an infinite projection: just beyond the box corner farthest along the view.
    /// An orthographic camera keeps `ymag` as its half-height; its `xmag` gives way to the
    /// image's aspect ratio, as a perspective camera's `aspectRatio` does.
    pub fn camera(&self, bounds: Option<(Vec3, Vec3)>) -> std::result::Result<Camera, String> {
        match self.projection {
            GltfProjection::Perspective { yfov, znear, zfar } => {
                let far = zfar.unwrap_or_else(|| {
                    let reach = bounds.map_or(0.0, |(lo, hi)| {
                        (0..8)
                            .map(|k| {
                                let corner = Vec3::new(
                                    if k & 1 == 0 { lo.x } else { hi.x },
                                    if k & 2 == 0 { lo.y } else { hi.y },
                                    if k & 4 == 0 { lo.z } else { hi.z },
                                );
                                (corner - self.eye).dot(self.forward)
                            })
                            .fold(0.0f32, f32::max)
                    });
                    (reach * 1.01).max(znear * 2.0)
                });
                Ok(Camera {
                    eye: self.eye,
                    target: self.eye + self.forward,
                    up: self.up,
                    fov_y: yfov,
                    near: znear,
                    far,
                    ortho_half_height: None,
                })
            }
            GltfProjection::Orthographic {
                ymag, znear, zfar, ..
            } => Ok(Camera {
                eye: self.eye,
                target: self.eye + self.forward,
                up: self.up,
                near: znear,
                far: zfar,
                ortho_half_height: Some(ymag),
                ..Camera::default()
            }),
        }
    }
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
/// (relative to its folder, found as [`asset_path::find`] finds MTL maps).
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

    let mut loader = Loader {
        buffers: &buffers,
        options,
        meshes: HashMap::new(),
        warnings,
    };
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

/// Decodes `%XX` escapes of a relative URI (glTF URIs are percent-encoded); `None` when an
/// escape is malformed or the result is not UTF-8.
fn percent_decode(uri: &str) -> Option<String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// Where a relative URI points, found as MTL maps are; the second value is a warning when
/// the file used is not the one written.
fn resolve_uri(dir: &Path, uri: &str) -> std::result::Result<(PathBuf, Option<String>), String> {
    let decoded = percent_decode(uri).ok_or_else(|| format!("URI `{uri}` is malformed"))?;
    if decoded.contains(':') && !decoded.starts_with("file:") {
        return Err(format!(
            "URI `{uri}` uses a scheme other than data: or a relative path"
        ));
    }
    let relative = decoded
        .strip_prefix("file://")
        .or_else(|| decoded.strip_prefix("file:"))
        .unwrap_or(&decoded);
    Ok(asset_path::find(dir, relative))
}

/// Every buffer's bytes: the binary chunk, a data URI or a file.
fn read_buffers(
    document: &::gltf::Document,
    mut blob: Option<Vec<u8>>,
    dir: &Path,
    warnings: &mut Vec<String>,
) -> std::result::Result<Vec<Vec<u8>>, String> {
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            ::gltf::buffer::Source::Bin => blob
                .take()
                .ok_or_else(|| format!("buffer {i} refers to a binary chunk the file lacks"))?,
            ::gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                ::gltf::buffer::Data::from_source(buffer.source(), None)
                    .map_err(|e| format!("buffer {i}: its data URI cannot be decoded: {e}"))?
                    .0
            }
            ::gltf::buffer::Source::Uri(uri) => {
                let (path, note) = resolve_uri(dir, uri).map_err(|e| format!("buffer {i}: {e}"))?;
                warnings.extend(note.map(|n| format!("buffer {i}: {n}")));
                std::fs::read(&path)
                    .map_err(|e| format!("buffer {i}: cannot read {}: {e}", path.display()))?
            }
        };
        if data.len() < buffer.length() {
            return Err(format!(
                "buffer {i} has {} bytes but declares {}: the file is truncated",
                data.len(),
                buffer.length()
            ));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// Every bufferView lies inside its buffer.
fn check_views(
    document: &::gltf::Document,
    buffers: &[Vec<u8>],
) -> std::result::Result<(), String> {
    for view in document.views() {
        let len = buffers[view.buffer().index()].len() as u128;
        let end = view.offset() as u128 + view.length() as u128;
        if end > len {
            return Err(format!(
                "bufferView {} (bytes {}..{end}) lies outside buffer {} ({len} bytes)",
                view.index(),
                view.offset(),
                view.buffer().index()
            ));
        }
    }
    Ok(())
}

/// Checks that accessor `a` can be read as `what` (its allowed types) without reading out of
/// bounds: its elements lie inside its bufferView, and so do a sparse part's.
fn check_accessor(
    a: &::gltf::Accessor,
    what: &str,
    dimensions: Dimensions,
    types: &[DataType],
) -> std::result::Result<(), String> {
    let i = a.index();
    if a.dimensions() != dimensions || !types.contains(&a.data_type()) {
        return Err(format!(
            "accessor {i} ({what}) is {:?} of {:?}; the specification requires {dimensions:?} of {types:?}",
            a.dimensions(),
            a.data_type()
        ));
    }
    if a.count() == 0 {
        return Err(format!("accessor {i} ({what}) has no elements"));
    }
    // In u128: a count or stride from the file must not overflow the arithmetic.
    let element = a.size() as u64;
    let fits = |offset: usize, stride: u64, count: u64, view: &::gltf::buffer::View| {
        offset as u128 + stride as u128 * (count as u128 - 1) + element as u128
            <= view.length() as u128
    };
    match a.view() {
        Some(view) => {
            let stride = view.stride().map_or(element, |s| s as u64);
            if stride < element || !fits(a.offset(), stride, a.count() as u64, &view) {
                return Err(format!(
                    "accessor {i} ({what}): {} elements of {element} bytes (stride {stride}) from byte {} do not fit bufferView {} ({} bytes)",
                    a.count(),
                    a.offset(),
                    view.index(),
                    view.length()
                ));
            }
        }
        None if a.sparse().is_none() => {
            return Err(format!(
                "accessor {i} ({what}) has neither a bufferView nor sparse data"
            ))
        }
        None => {}
    }
    if let Some(sparse) = a.sparse() {
        let n = sparse.count() as u64;
        let indices = sparse.indices();
        let values = sparse.values();
        let index_size = match indices.index_type() {
            ::gltf::accessor::sparse::IndexType::U8 => 1,
            ::gltf::accessor::sparse::IndexType::U16 => 2,
            ::gltf::accessor::sparse::IndexType::U32 => 4,
        };
        let fits_view = |offset: usize, size: u64, view: ::gltf::buffer::View| {
            offset as u128 + n as u128 * size as u128 <= view.length() as u128
        };
        let ok = n >= 1
            && n <= a.count() as u64
            && fits_view(indices.offset(), index_size, indices.view())
            && fits_view(values.offset(), element, values.view());
        if !ok {
            return Err(format!(
                "accessor {i} ({what}): its sparse part does not fit its bufferViews"
            ));
        }
    }
    Ok(())
}

/// What the node walk keeps: the buffers, the options, and the meshes built so far.
struct Loader<'a> {
    buffers: &'a [Vec<u8>],
    options: &'a GltfOptions,
    /// By (mesh, primitive, mirrored): the built mesh, `None` for a primitive that is not
    /// triangles.
    meshes: HashMap<(usize, usize, bool), Option<Arc<Mesh>>>,
    warnings: Vec<String>,
}

impl Loader<'_> {
    /// Places every triangle primitive of `mesh` with `world`.
    fn place_mesh(
        &mut self,
        mesh: &::gltf::Mesh,
        world: Mat4,
        objects: &mut Vec<GltfObject>,
    ) -> std::result::Result<(), String> {
        let mirrored = world.determinant() < 0.0;
        for primitive in mesh.primitives() {
            let key = (mesh.index(), primitive.index(), mirrored);
            let built = match self.meshes.get(&key) {
                Some(built) => built.clone(),
                None => {
                    let built = self
                        .primitive_mesh(&primitive, mirrored)
                        .map_err(|e| {
                            format!("mesh {} primitive {}: {e}", mesh.index(), primitive.index())
                        })?
                        .map(Arc::new);
                    self.meshes.insert(key, built.clone());
                    built
                }
            };
            if let Some(mesh) = built {
                objects.push(GltfObject {
                    mesh,
                    transform: world,
                    material: primitive.material().index(),
                });
            }
        }
        Ok(())
    }

    /// The mesh of one primitive, with its winding reversed when `mirrored`; `None` for
    /// points and lines.
    fn primitive_mesh(
        &mut self,
        primitive: &::gltf::Primitive,
        mirrored: bool,
    ) -> std::result::Result<Option<Mesh>, String> {
        let mode = primitive.mode();
        if matches!(
            mode,
            Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
        ) {
            self.warnings.push(format!(
                "primitives of mode {mode:?} are not drawn (only triangles are)"
            ));
            return Ok(None);
        }
        let positions = primitive
            .get(&Semantic::Positions)
            .ok_or("has no POSITION attribute")?;
        check_accessor(&positions, "POSITION", Dimensions::Vec3, &[DataType::F32])?;
        let count = positions.count();
        let same_count = |a: &::gltf::Accessor, what: &str| {
            if a.count() == count {
                Ok(())
            } else {
                Err(format!(
                    "{what} has {} elements for {count} positions",
                    a.count()
                ))
            }
        };
        let normals = primitive.get(&Semantic::Normals);
        if let Some(a) = &normals {
            check_accessor(a, "NORMAL", Dimensions::Vec3, &[DataType::F32])?;
            same_count(a, "NORMAL")?;
        }
        let uvs = primitive.get(&Semantic::TexCoords(0));
        if let Some(a) = &uvs {
            check_accessor(
                a,
                "TEXCOORD_0",
                Dimensions::Vec2,
                &[DataType::F32, DataType::U8, DataType::U16],
            )?;
            same_count(a, "TEXCOORD_0")?;
        }
        if let Some(a) = primitive.indices() {
            check_accessor(
                &a,
                "indices",
                Dimensions::Scalar,
                &[DataType::U8, DataType::U16, DataType::U32],
            )?;
        }
        for (semantic, _) in primitive.attributes() {
            let ignored = match semantic {
                Semantic::Colors(_) => Some("vertex colours (COLOR_n)"),
                Semantic::TexCoords(n) if n > 0 => {
                    Some("second texture coordinates (TEXCOORD_1 and up)")
                }
                Semantic::Joints(_) | Semantic::Weights(_) => Some("skinning attributes"),
                _ => None,
            };
            if let Some(what) = ignored {
                self.warnings.push(format!("{what} are ignored"));
            }
        }
        if primitive.morph_targets().len() > 0 {
            self.warnings.push("morph targets are ignored".into());
        }

        let reader = primitive.reader(|b| self.buffers.get(b.index()).map(Vec::as_slice));
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or("POSITION cannot be read")?
            .map(Vec3::from)
            .collect();
        if let Some(k) = positions.iter().position(|p| !p.is_finite()) {
            return Err(format!("vertex {k} has a non-finite position"));
        }
        let order: Vec<u32> = match reader.read_indices() {
            Some(indices) => indices.into_u32().collect(),
            None => (0..count as u32).collect(),
        };
        if let Some(&bad) = order.iter().find(|&&k| k as usize >= count) {
            return Err(format!("index {bad} is out of range for {count} vertices"));
        }
        let mut triangles = assemble(mode, &order);
        triangles.retain(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
        if mirrored {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        if triangles.is_empty() {
            return Err("has no triangles".into());
        }
        let file_normals: Option<Vec<Vec3>> =
            reader.read_normals().map(|n| n.map(Vec3::from).collect());
        let uvs: Vec<Vec2> = reader
            .read_tex_coords(0)
            .map(|t| t.into_f32().map(|[u, v]| Vec2::new(u, 1.0 - v)).collect())
            .unwrap_or_default();
        if let Some(k) = uvs.iter().position(|uv| !uv.is_finite()) {
            return Err(format!("vertex {k} has a non-finite texture coordinate"));
        }
        let mut mesh = Mesh {
            positions,
            normals: Vec::new(),
            triangles,
            polygon_edges: Vec::new(),
            uvs,
        };
        match (self.options.normals, file_normals) {
            (Some(kind), _) => mesh.compute_normals(kind),
            (None, Some(normals)) => {
                mesh.normals = normals;
                mesh.repair_normals();
            }
            (None, None) => mesh.compute_normals(NormalKind::Crease {
                degrees: FLAT_CREASE_DEGREES,
            }),
        }
        mesh.validate()?;
        Ok(Some(mesh))
    }
}

/// Triangles from a primitive's vertex order, per the specification's rules for each mode:
/// strips take (i, i+1, i+2) for even i and (i, i+2, i+1) for odd i; fans (i+1, i+2, 0).
fn assemble(mode: Mode, order: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::TriangleStrip => (0..order.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [order[i], order[i + 1], order[i + 2]]
                } else {
                    [order[i], order[i + 2], order[i + 1]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..order.len().saturating_sub(1))
            .map(|i| [order[i], order[i + 1], order[0]])
            .collect(),
        _ => order.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    }
}

/// A glTF metallic-roughness material: [`Shading::Pbr`] with these parameters, and the
/// lecture's Phong coefficients that the other models (`--shading phong`, ...) use instead:
/// - k_d = base (1 - metallic): metals have no diffuse reflection;
/// - k_a = base: the ambient term stands in for image-based lighting, whose integral over a
///   uniform environment is close to the base colour for metals and dielectrics alike;
/// - k_s = 0.04 (1 - metallic) + base metallic, the Fresnel reflectance at normal incidence
///   (F0) of glTF's BRDF;
/// - Blinn's half-vector highlight with n = 2 / alpha^2 - 2 and alpha = roughness^2 (the
///   exponent whose lobe has the width of a Beckmann lobe of that alpha), in [1,
///   [`MAX_SHININESS`]].
///
/// ```
/// use fiatlux::scene::gltf::metallic_roughness;
/// use glam::Vec3;
/// let gold = metallic_roughness("gold", Vec3::new(1.0, 0.8, 0.3), 1.0, 0.5);
/// assert_eq!(gold.diffuse, Vec3::ZERO);
/// assert_eq!(gold.specular, Vec3::new(1.0, 0.8, 0.3));
/// assert_eq!(gold.shininess, 30.0); // 2 / 0.0625 - 2
/// assert!(gold.blinn);
/// assert_eq!(gold.shading, fiatlux::scene::Shading::Pbr);
/// assert_eq!((gold.pbr.metallic, gold.pbr.roughness), (1.0, 0.5));
/// ```
pub fn metallic_roughness(name: &str, base: Vec3, metallic: f32, roughness: f32) -> Material {
    let metallic = metallic.clamp(0.0, 1.0);
    let alpha = roughness.clamp(0.0, 1.0).powi(2);
    let shininess = if alpha > 0.0 {
        (2.0 / (alpha * alpha) - 2.0).clamp(1.0, MAX_SHININESS)
    } else {
        MAX_SHININESS
    };
    Material {
        blinn: true,
        shading: Shading::Pbr,
        pbr: Pbr {
            base_color: base,
            metallic,
            roughness: roughness.clamp(0.0, 1.0),
            emission: Vec3::ZERO,
        },
        ..Material::new(
            name,
            base,
            base * (1.0 - metallic),
            Vec3::splat(0.04 * (1.0 - metallic)) + base * metallic,
            shininess,
        )
    }
}

/// The project's material for a glTF material (see [`metallic_roughness`]).
fn convert_material(
    m: &::gltf::Material,
    textures: &mut Textures,
    warnings: &mut Vec<String>,
) -> Material {
    let name = m.name().map_or_else(
        || format!("material {}", m.index().unwrap_or(0)),
        str::to_string,
    );
    let pbr = m.pbr_metallic_roughness();
    let [r, g, b, _] = pbr.base_color_factor();
    let (mut metallic, mut roughness) = (pbr.metallic_factor(), pbr.roughness_factor());
    // A metallicRoughnessTexture scales the factors texel by texel (roughness in green,
    // metallic in blue); the Phong coefficients are per material, so its mean does.
    let mut unused = Vec::new();
    if let Some(info) = pbr.metallic_roughness_texture() {
        match textures.map(&info.texture(), info.tex_coord(), None) {
            Some(map) => {
                let [_, g, b] = map.texture.mean_rgb();
                (metallic, roughness) = (metallic * b, roughness * g);
                warnings.push(format!(
                    "material `{name}`: metallicRoughnessTexture is applied as its mean (metallic {metallic:.2}, roughness {roughness:.2})"
                ));
            }
            None => unused.push("metallicRoughnessTexture"),
        }
    }
    let mut material = metallic_roughness(&name, Vec3::new(r, g, b), metallic, roughness);
    material.two_sided = m.double_sided();
    if let Some(info) = pbr.base_color_texture() {
        let map = textures.map(&info.texture(), info.tex_coord(), info.texture_transform());
        material.maps.set(MapKind::Diffuse, map.clone());
        material.maps.set(MapKind::Ambient, map);
    }
    if let Some(normal) = m.normal_texture() {
        if normal.scale() != 1.0 {
            warnings.push(format!(
                "material `{name}`: the normal map's scale {} is ignored (read as 1)",
                normal.scale()
            ));
        }
        let map = textures.map(&normal.texture(), normal.tex_coord(), None);
        material.maps.set(MapKind::Normal, map);
    }
    if m.occlusion_texture().is_some() {
        unused.push("occlusionTexture");
    }
    material.pbr.emission = Vec3::from(m.emissive_factor());
    if m.emissive_texture().is_some() {
        unused.push("emissiveTexture");
    }
    if !unused.is_empty() {
        warnings.push(format!(
            "material `{name}`: {} not applied yet",
            unused.join(", ")
        ));
    }
    if m.alpha_mode() != ::gltf::material::AlphaMode::Opaque {
        warnings.push(format!(
            "material `{name}`: alphaMode {:?} is rendered opaque",
            m.alpha_mode()
        ));
    }
    material
}

/// The images of a file, decoded once each, and the maps made of them.
struct Textures<'a> {
    /// The document's JSON, for the checks the crate's image accessor leaves out.
    json: &'a ::gltf::json::Root,
    dir: &'a Path,
    buffers: &'a [Vec<u8>],
    /// By image index: the texture, `None` when it could not be read (reported once).
    decoded: HashMap<usize, Option<Arc<Texture>>>,
    files: TextureCache,
    warnings: Vec<String>,
}

impl<'a> Textures<'a> {
    fn new(json: &'a ::gltf::json::Root, dir: &'a Path, buffers: &'a [Vec<u8>]) -> Self {
        Textures {
            json,
            dir,
            buffers,
            decoded: HashMap::new(),
            files: TextureCache::new(),
            warnings: Vec::new(),
        }
    }

    /// The map of `texture` read with texture coordinates `set` and an optional
    /// KHR_texture_transform; `None` when its image cannot be read or `set` is not 0.
    fn map(
        &mut self,
        texture: &::gltf::Texture,
        set: u32,
        transform: Option<::gltf::texture::TextureTransform>,
    ) -> Option<TextureMap> {
        let set = transform
            .as_ref()
            .and_then(|t| t.tex_coord())
            .unwrap_or(set);
        if set != 0 {
            self.warnings.push(format!(
                "texture {} uses TEXCOORD_{set}; only TEXCOORD_0 is read, so it is left out",
                texture.index()
            ));
            return None;
        }
        let image = texture.source();
        let decoded = match self.decoded.get(&image.index()) {
            Some(done) => done.clone(),
            None => {
                let result = self.decode(&image);
                let done = match result {
                    Ok(t) => Some(t),
                    Err(e) => {
                        self.warnings.push(format!(
                            "image {}: {e}; its maps are left out",
                            image.index()
                        ));
                        None
                    }
                };
                self.decoded.insert(image.index(), done.clone());
                done
            }
        };
        let mut map = TextureMap::new(decoded?);
        let sampler = texture.sampler();
        let wrap = |mode| match mode {
            WrappingMode::ClampToEdge => Wrap::Clamp,
            WrappingMode::MirroredRepeat => Wrap::Mirror,
            WrappingMode::Repeat => Wrap::Repeat,
        };
        map.wrap = [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())];
        if let Some(tt) = transform {
            // glTF's v runs down the image, the project's up: v_project = 1 - v_gltf, so
            // v' = 1 - (v sy + oy) becomes v_project sy + (1 - sy - oy).
            let [ox, oy] = tt.offset();
            let [sx, sy] = tt.scale();
            map.scale = Vec2::new(sx, sy);
            map.offset = Vec2::new(ox, 1.0 - sy - oy);
            if tt.rotation() != 0.0 {
                self.warnings.push(format!(
                    "texture {}: KHR_texture_transform's rotation is ignored",
                    texture.index()
                ));
            }
        }
        Some(map)
    }

    /// Decodes one image: from a file, a data URI or a bufferView.
    fn decode(&mut self, image: &::gltf::Image) -> std::result::Result<Arc<Texture>, String> {
        let name = image
            .name()
            .map_or_else(|| format!("image {}", image.index()), str::to_string);
        // The crate's `source()` unwraps these: an image needs a URI or a bufferView, and a
        // bufferView needs a mimeType.
        let json = &self.json.images[image.index()];
        match (&json.uri, &json.buffer_view, &json.mime_type) {
            (None, None, _) => return Err("has neither a uri nor a bufferView".into()),
            (_, Some(_), None) => return Err("names a bufferView but no mimeType".into()),
            _ => {}
        }
        match image.source() {
            ::gltf::image::Source::Uri { uri, .. } if uri.starts_with("data:") => {
                let (_, data) = uri.split_once(',').ok_or("its data URI has no data")?;
                let bytes = decode_base64(data).ok_or("its data URI is not valid base64")?;
                self.decode_bytes(&name, &bytes)
            }
            ::gltf::image::Source::Uri { uri, .. } => {
                let (path, note) = resolve_uri(self.dir, uri)?;
                self.warnings.extend(note);
                self.files.load(&path, &mut self.warnings)
            }
            ::gltf::image::Source::View { view, .. } => {
                let data = &self.buffers[view.buffer().index()];
                let bytes = data
                    .get(view.offset()..view.offset().saturating_add(view.length()))
                    .ok_or("its bufferView lies outside the buffer")?;
                self.decode_bytes(&name, bytes)
            }
        }
    }

    /// A texture from an encoded image in memory (PNG, JPEG, ...).
    fn decode_bytes(
        &mut self,
        name: &str,
        bytes: &[u8],
    ) -> std::result::Result<Arc<Texture>, String> {
        let decoded =
            image::load_from_memory(bytes).map_err(|e| format!("cannot decode `{name}`: {e}"))?;
        Texture::from_image(name, name, &decoded, &mut self.warnings).map(Arc::new)
    }
}

/// Standard base64 (with or without padding); `None` on any other character.
fn decode_base64(text: &str) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        } as u32)
    };
    let digits: Vec<u8> = text
        .bytes()
        .filter(|c| !c.is_ascii_whitespace())
        .take_while(|&c| c != b'=')
        .collect();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            acc |= value(c)? << (18 - 6 * k);
        }
        let bytes = acc.to_be_bytes();
        match chunk.len() {
            4 => out.extend_from_slice(&bytes[1..4]),
            3 => out.extend_from_slice(&bytes[1..3]),
            2 => out.push(bytes[1]),
            _ => return None,
        }
    }
    Some(out)
}

/// A camera placed by a node's world transform `world` (it looks down the node's -Z).
fn convert_camera(camera: &::gltf::Camera, world: Mat4) -> GltfCamera {
    let name = camera
        .name()
        .map_or_else(|| format!("camera {}", camera.index()), str::to_string);
    let projection = match camera.projection() {
        ::gltf::camera::Projection::Perspective(p) => GltfProjection::Perspective {
            yfov: p.yfov(),
            znear: p.znear(),
            zfar: p.zfar(),
        },
        ::gltf::camera::Projection::Orthographic(o) => GltfProjection::Orthographic {
            xmag: o.xmag(),
            ymag: o.ymag(),
            znear: o.znear(),
            zfar: o.zfar(),
        },
    };
    GltfCamera {
        name,
        eye: world.transform_point3(Vec3::ZERO),
        forward: world.transform_vector3(-Vec3::Z).normalize_or_zero(),
        up: world.transform_vector3(Vec3::Y).normalize_or_zero(),
        projection,
    }
}

/// A KHR_lights_punctual light placed by its node (it shines down the node's -Z), on the
/// lecture's model:
/// - intensity I_p = colour x intensity / pi: glTF's intensities are photometric (candela
///   for point and spot lights, lux for directional ones) and its diffuse BRDF is
///   k_d / pi, while the lecture's diffuse term is k_d I_p (N.L), so the 1/pi moves into
///   the light;
/// - point and spot lights fall off with the inverse square of distance (attenuation
///   (0, 0, 1)), times the specification's recommended window clamp(1 - (d/range)^4, 0, 1)^2
///   when they have a `range` ([`Light::with_range`]);
/// - a spot's cone is `outerConeAngle`, and its smooth falloff between the inner and outer
///   angles becomes the lecture's (s . v_s)^e with e chosen so that the intensity is half at
///   the angle midway between them.
pub fn convert_light(light: &::gltf::khr_lights_punctual::Light, world: Mat4) -> Light {
    use ::gltf::khr_lights_punctual::Kind;
    let intensity = Vec3::from(light.color()) * light.intensity() / std::f32::consts::PI;
    let position = world.transform_point3(Vec3::ZERO);
    let direction = world.transform_vector3(-Vec3::Z).normalize_or(-Vec3::Z);
    let inverse_square = Vec3::new(0.0, 0.0, 1.0);
    let placed = match light.kind() {
        Kind::Directional => Light::directional(direction, intensity),
        Kind::Point => Light::point(position, intensity, inverse_square),
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let cutoff = outer_cone_angle.clamp(1e-3, std::f32::consts::FRAC_PI_2);
            let mid = ((inner_cone_angle.clamp(0.0, cutoff) + cutoff) * 0.5).cos();
            let exponent = if mid < 1.0 {
                (0.5f32.ln() / mid.ln()).max(0.0)
            } else {
                0.0
            };
            Light::spot(
                position,
                direction,
                cutoff,
                exponent,
                intensity,
                inverse_square,
            )
        }
    };
    // A range that is not a finite positive number is taken as none.
    match light.range() {
        Some(r) if r.is_finite() && r > 0.0 => placed.with_range(r),
        _ => placed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_padded_and_unpadded_text() {
        assert_eq!(decode_base64("TWFu").unwrap(), b"Man");
        assert_eq!(decode_base64("TWE=").unwrap(), b"Ma");
        assert_eq!(decode_base64("TQ==").unwrap(), b"M");
        assert_eq!(decode_base64("TQ").unwrap(), b"M");
        assert!(decode_base64("T$==").is_none());
        assert!(decode_base64("T").is_none());
    }

    #[test]
    fn percent_escapes_decode_and_bad_ones_are_refused() {
        assert_eq!(percent_decode("a%20b.bin").unwrap(), "a b.bin");
        assert!(percent_decode("a%2").is_none());
        assert!(percent_decode("a%zz").is_none());
        assert!(percent_decode("%ff").is_none()); // not UTF-8
    }

    #[test]
    fn strips_and_fans_follow_the_specification_order() {
        let order = [0, 1, 2, 3, 4];
        assert_eq!(
            assemble(Mode::TriangleStrip, &order),
            vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]
        );
        assert_eq!(
            assemble(Mode::TriangleFan, &order),
            vec![[1, 2, 0], [2, 3, 0], [3, 4, 0]]
        );
        assert_eq!(assemble(Mode::Triangles, &order), vec![[0, 1, 2]]);
        assert!(assemble(Mode::TriangleStrip, &order[..2]).is_empty());
    }

    #[test]
    fn shininess_follows_roughness_within_its_bounds() {
        let n = |r| metallic_roughness("m", Vec3::ONE, 0.0, r).shininess;
        assert_eq!(n(0.0), MAX_SHININESS);
        assert_eq!(n(1.0), 1.0);
        assert!(n(0.3) > n(0.6));
        let plastic = metallic_roughness("p", Vec3::new(0.5, 0.2, 0.1), 0.0, 1.0);
        assert_eq!(plastic.specular, Vec3::splat(0.04));
        assert_eq!(plastic.diffuse, Vec3::new(0.5, 0.2, 0.1));
    }
}
