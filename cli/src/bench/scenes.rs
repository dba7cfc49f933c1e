//! The benchmark's default set of scenes: three procedural scenes of the library's presets
//! and the shared meshes beside the repository that are present, each with the image size it
//! is rendered at.

use fiatlux::scene::{file, presets, Scene};
use fiatlux::Result;
use std::path::{Path, PathBuf};

/// Where a scene of the set comes from.
#[derive(Clone, Debug)]
pub enum SceneSource {
    /// [`Scene::default_scene`].
    Default,
    /// [`presets::sphere_grid`]: 8 x 8 icospheres (level 3) on a grid.
    SphereGrid,
    /// [`presets::triangle_soup`]: 100,000 independent two-sided triangles.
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

/// The shared meshes of the default set (OBJ, and one glTF file), relative to the repository's
/// root, with their names and sizes.  The bunny is the one scene rendered at 1920x1080, so the set stays well under
/// 10 minutes on a 2-core machine.
pub(crate) const SHARED_MESHES: [(&str, &str, (u32, u32)); 4] = [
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
    // A glTF file: textured, pbr-shaded.
    (
        "duck-gltf",
        "../shared/meshes/gltf/Duck/glTF-Binary/Duck.glb",
        (1280, 720),
    ),
];

/// The repository's root: the library's crate, one folder above this one.
pub(crate) fn repository_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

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
    let root = repository_root();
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

/// Builds the scene of `spec` for an image of aspect `aspect`; returns it with any warnings.
pub fn load(spec: &SceneSpec, aspect: f32) -> Result<(Scene, Vec<String>)> {
    match &spec.source {
        SceneSource::Default => Ok((Scene::default_scene(), Vec::new())),
        SceneSource::SphereGrid => Ok((presets::sphere_grid(aspect), Vec::new())),
        SceneSource::TriangleSoup => Ok((presets::triangle_soup(aspect), Vec::new())),
        SceneSource::File(path) => {
            let is_obj = path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("obj"));
            if is_obj || fiatlux::scene::gltf::is_gltf(path) {
                Scene::from_mesh_file(path, aspect)
            } else {
                file::load_scene(path)
            }
        }
    }
}
