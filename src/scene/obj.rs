//! OBJ + MTL loading.
//!
//! tobj does the parsing; polygons are fan-triangulated here, exactly as tobj would, so that
//! each triangle can record which of its edges belong to the polygon (see
//! [`Mesh::polygon_edges`]).  tobj's errors carry no line number and it accepts things a
//! renderer cannot use (NaN coordinates, `l` polylines turned into polygons, ...), so the
//! file first goes through an own line-by-line scan that checks every `v`, `vn` and `f` line
//! and reports the first bad one with its line number.
//! The scan also hands tobj a normalized copy of the text: comments stripped, vertex colours
//! (not used by the renderer) removed, face indices made absolute.  Texture coordinates are
//! kept; tobj splits a vertex where one position has several (as it does for normals).
//! That way the known inputs on which tobj errors out without a reason (or panics, such as
//! `Kd 0.5` in an MTL file) never reach it.
//!
//! Everything that is only dubious ends up in [`ObjModel::warnings`] instead of an error: a
//! missing or broken MTL file, unsupported MTL properties, ignored `l` elements, faces with
//! fewer than three vertices, objects without faces, a cut-off last line.
//!
//! The line scan is in `obj_scan.rs`, the MTL libraries and their warnings in `mtl.rs`;
//! this module loads the file, triangulates its polygons and builds the meshes.

use super::mesh::NormalKind;
use super::mtl::{convert_material, MtlLibraries};
use super::obj_scan::ScanReader;
use super::{Material, Mesh};
use crate::{Error, Result};
use glam::Vec3;
use std::cell::{Cell, RefCell};
use std::collections::HashSet;
use std::panic::AssertUnwindSafe;
use std::path::Path;

/// The triangles and materials of one OBJ file.
#[derive(Clone, Debug, Default)]
pub struct ObjModel {
    /// One mesh per object / group / material run of the file, each with its index into
    /// `materials`; `None` where the file names no material or one that was not found (use
    /// [`Material::default`]).
    pub meshes: Vec<(Mesh, Option<usize>)>,
    /// The materials of the file's MTL libraries, in the order they were defined.
    pub materials: Vec<Material>,
    /// Problems that did not stop loading, one sentence each.
    pub warnings: Vec<String>,
}

impl ObjModel {
    /// Total number of triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|(m, _)| m.triangles.len()).sum()
    }
}

/// The name tobj gives the object it opens for the lines before the first `o` or `g`.
const TOBJ_UNNAMED: &str = "unnamed_object";

/// What [`load_obj_with`] does beyond parsing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// `None`: the file's normals are used where it has them (zero or non-finite ones are
    /// recomputed, see [`Mesh::repair_normals`]), meshes without normals get
    /// [`NormalKind::AngleWeighted`].  `Some(kind)`: every mesh's normals are computed with
    /// `kind`, whatever the file says ([`NormalKind::Crease`] may then add vertices).
    pub normals: Option<NormalKind>,
    /// How `bump` / `map_Bump` images are read ([`BumpReading`]).
    pub bump: BumpReading,
}

/// How an MTL file's `bump` / `map_Bump` image is read.  Blender's OBJ exporter and many
/// model packs write tangent-space normal maps there, which the MTL specification reserves
/// for height maps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BumpReading {
    /// A normal map when the image looks like one (three channels whose mean colour is
    /// within 0.1 of (0.5, 0.5) in red and green and at least 0.75 in blue, which no grey
    /// height map is), with one warning; else a height map.
    #[default]
    Auto,
    /// Always a height map, as the MTL specification says.
    Height,
    /// Always a tangent-space normal map.
    Normal,
}

impl BumpReading {
    /// Whether an image of mean colour `mean` (0..1 per channel) is read as a normal map.
    ///
    /// ```
    /// use fiatlux::scene::obj::BumpReading;
    /// assert!(BumpReading::Auto.is_normal_map([0.5, 0.5, 1.0]));
    /// assert!(!BumpReading::Auto.is_normal_map([0.5, 0.5, 0.5]));
    /// assert!(BumpReading::Normal.is_normal_map([0.5, 0.5, 0.5]));
    /// assert!(!BumpReading::Height.is_normal_map([0.5, 0.5, 1.0]));
    /// ```
    pub fn is_normal_map(self, mean: [f32; 3]) -> bool {
        match self {
            BumpReading::Height => false,
            BumpReading::Normal => true,
            BumpReading::Auto => {
                (mean[0] - 0.5).abs() <= 0.1 && (mean[1] - 0.5).abs() <= 0.1 && mean[2] >= 0.75
            }
        }
    }
}

/// Loads an OBJ file and the MTL libraries it names (relative to the OBJ file's folder), with
/// the default [`LoadOptions`]: see [`load_obj_with`].
pub fn load_obj(path: &Path) -> Result<ObjModel> {
    load_obj_with(path, &LoadOptions::default())
}

/// Loads an OBJ file and the MTL libraries it names (relative to the OBJ file's folder).
///
/// Polygons are fan-triangulated (face `v0 v1 ... v(n-1)` becomes the triangles
/// `v0 vk v(k+1)`, in order), with [`Mesh::polygon_edges`] marking the edges that are the
/// polygon's rather than the fan's diagonals (left empty for a mesh of triangles only);
/// points and lines are ignored.  Normals are chosen by `options` (by default: kept from
/// the file, computed where it has none; see [`LoadOptions::normals`]).  Every returned
/// mesh passes [`Mesh::validate`].
///
/// Errors are [`Error::Load`], with the line number where the problem is on one line: an
/// unreadable or binary file, a malformed or non-finite vertex, a face index that is 0, not
/// a number, or refers to a vertex not defined before the face (negative indices count back
/// from the last vertex defined so far), or no triangles at all.  A malformed *last* line
/// without a line break is taken as a cut-off file: it is dropped with a warning and the
/// rest is loaded.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("fiatlux-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("quad.obj");
/// std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
///
/// let model = fiatlux::scene::obj::load_obj(&path)?;
/// assert_eq!(model.triangle_count(), 2);
/// assert!(model.warnings.is_empty());
///
/// use fiatlux::scene::{mesh::NormalKind, obj::LoadOptions};
/// let flat = LoadOptions { normals: Some(NormalKind::Crease { degrees: 30.0 }), ..Default::default() };
/// let model = fiatlux::scene::obj::load_obj_with(&path, &flat)?;
/// assert_eq!(model.meshes[0].0.positions.len(), 4); // a flat quad needs no split
///
/// std::fs::write(&path, "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
/// let err = fiatlux::scene::obj::load_obj(&path).unwrap_err();
/// assert!(err.to_string().contains("line 3"));
/// # std::fs::remove_dir_all(&dir).ok();
/// # Ok::<(), fiatlux::Error>(())
/// ```
pub fn load_obj_with(path: &Path, options: &LoadOptions) -> Result<ObjModel> {
    let fail = |message: String| Error::Load {
        path: path.to_path_buf(),
        message,
    };
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
    // Streamed through the scan to tobj: the file is never held whole in memory.
    let mut reader = ScanReader::new(std::io::BufReader::with_capacity(1 << 20, file));
    let mut warnings = Vec::new();

    let libraries = MtlLibraries {
        dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
        warnings: RefCell::new(Vec::new()),
        reported: RefCell::new(HashSet::new()),
        failed: Cell::new(false),
        textures: RefCell::new(super::texture::TextureCache::new()),
        maps: RefCell::new(Default::default()),
        dissolve: RefCell::new(Default::default()),
        bump: options.bump,
    };
    // Polygons come back whole, so that `fan_triangulate` knows which triangle edges are
    // the polygon's.
    let tobj_options = tobj::LoadOptions {
        triangulate: false,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    // The scan removes the inputs tobj is known to panic on; should another one turn up,
    // it becomes an error here instead of taking the caller down.
    let parsed = std::panic::catch_unwind(AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut reader, &tobj_options, |p| libraries.load(p))
    }));
    // A bad line stopped the stream: its message, not tobj's read error.
    let usemtl = reader.finish(&mut warnings).map_err(fail)?;
    warnings.append(&mut libraries.warnings.borrow_mut());
    let (models, tobj_materials) = match parsed {
        Ok(Ok(loaded)) => loaded,
        Ok(Err(e)) => return Err(fail(format!("OBJ parse error: {e}"))),
        Err(_) => return Err(fail("the OBJ parser failed on this file".to_string())),
    };
    // MTL failures were already reported, file by file, by the loader.
    let tobj_materials = tobj_materials.unwrap_or_default();
    let maps = libraries.maps.take();
    let dissolve = libraries.dissolve.take();
    let materials: Vec<Material> = tobj_materials
        .iter()
        .map(|m| {
            let (material, ignored) = convert_material(m, &maps, &dissolve);
            warnings.extend(ignored);
            material
        })
        .collect();

    if !libraries.failed.get() {
        let known: HashSet<&str> = materials.iter().map(|m| m.name.as_str()).collect();
        for (name, line) in &usemtl {
            if !known.contains(name.as_str()) {
                warnings.push(format!(
                    "line {line}: `usemtl {name}`: no such material in the MTL libraries; the default material is used"
                ));
            }
        }
    }

    let mut meshes = Vec::new();
    for model in models {
        let name = if model.name.is_empty() {
            "(unnamed)"
        } else {
            model.name.as_str()
        };
        let m = model.mesh;
        if m.indices.is_empty() {
            // tobj opens an object of this name for lines before the first `o` or `g`; a
            // `usemtl` there leaves it empty, with nothing lost.
            if model.name != TOBJ_UNNAMED {
                warnings.push(format!("object `{name}` has no faces and was skipped"));
            }
            continue;
        }
        let positions: Vec<Vec3> = m
            .positions
            .chunks_exact(3)
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        let positions_len = positions.len();
        let (triangles, polygon_edges) = fan_triangulate(&m.indices, &m.face_arities);
        let mut mesh = Mesh {
            positions,
            normals: Vec::new(),
            triangles,
            polygon_edges,
            uvs: Vec::new(),
        };
        // Texture coordinates are kept when every corner has one; tobj has split the
        // vertices where a position has several.
        if m.texcoords.len() == 2 * positions_len {
            mesh.uvs = m
                .texcoords
                .chunks_exact(2)
                .map(|t| glam::Vec2::new(t[0], t[1]))
                .collect();
        } else if !m.texcoords.is_empty() {
            warnings.push(format!(
                "object `{name}`: only some face corners have texture coordinates; it gets none"
            ));
        }
        if let Some(kind) = options.normals {
            // Crease splitting copies texture coordinates with the vertices.
            mesh.compute_normals(kind);
        } else if m.normals.len() == m.positions.len() {
            mesh.normals = m
                .normals
                .chunks_exact(3)
                .map(|n| Vec3::new(n[0], n[1], n[2]))
                .collect();
            mesh.repair_normals();
        } else {
            if !m.normals.is_empty() {
                warnings.push(format!(
                    "object `{name}`: only some face corners have normals; all its normals are computed"
                ));
            }
            mesh.compute_vertex_normals();
        }
        mesh.validate()
            .map_err(|e| fail(format!("object `{name}`: {e}")))?;
        let material = m.material_id.filter(|&i| i < materials.len());
        if let Some(mat) = material.map(|i| &materials[i]) {
            if mat.maps.any() && mesh.uvs.is_empty() {
                warnings.push(format!(
                    "object `{name}` has no texture coordinates: the texture maps of material `{}` are not used on it",
                    mat.name
                ));
            }
        }
        meshes.push((mesh, material));
    }
    if meshes.is_empty() {
        return Err(fail("no triangles".to_string()));
    }
    // Every warning names the file it is about, like the errors do.
    let warnings = warnings
        .into_iter()
        .map(|w| format!("{}: {w}", path.display()))
        .collect();
    Ok(ObjModel {
        meshes,
        materials,
        warnings,
    })
}

/// Cuts the faces of a tobj mesh loaded without triangulation into triangles, the way
/// tobj's own triangulation does: face `[v0, v1, ..., v(n-1)]` becomes the fan
/// `(v0, vk, v(k+1))` for k = 1..n-2.  Returns the triangles and their
/// [`Mesh::polygon_edges`]: of fan triangle k, edge 1 (vk to vk+1) is always a polygon edge,
/// edge 0 (v0 to vk) only for the first triangle, edge 2 (vk+1 to v0) only for the last.
/// The flags are left empty when every face is a triangle.
///
/// `arities` holds the corner count of each face, or is empty when all faces are
/// triangles.  The scan drops faces of fewer than three corners, so every face yields at
/// least one triangle; should one slip through, it yields none, as tobj's fan would.
fn fan_triangulate(indices: &[u32], arities: &[u32]) -> (Vec<[u32; 3]>, Vec<u8>) {
    if arities.is_empty() {
        let triangles = indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        return (triangles, Vec::new());
    }
    let corners: usize = arities.iter().map(|&n| n as usize).sum();
    let mut triangles = Vec::with_capacity(corners.saturating_sub(2 * arities.len()));
    let mut flags = Vec::with_capacity(triangles.capacity());
    let mut start = 0;
    for &n in arities {
        let n = n as usize;
        let Some(face) = indices.get(start..start + n) else {
            break;
        };
        start += n;
        for k in 1..n.saturating_sub(1) {
            triangles.push([face[0], face[k], face[k + 1]]);
            flags.push(u8::from(k == 1) | 0b010 | (u8::from(k + 1 == n - 1) << 2));
        }
    }
    if flags.iter().all(|&f| f == 0b111) {
        flags.clear();
    }
    (triangles, flags)
}

/// Files to load in the tests of the OBJ loader, of its line scan, of its MTL libraries and of
/// the scene files.
#[cfg(test)]
pub(super) mod test_files {
    use super::{load_obj, ObjModel};
    use crate::{Error, Result};
    use std::path::PathBuf;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh folder under the system temp dir, removed again when dropped.
    pub struct TempDir(pub PathBuf);

    impl TempDir {
        pub fn new(tag: &str) -> Self {
            static NEXT: AtomicUsize = AtomicUsize::new(0);
            let dir = std::env::temp_dir().join(format!(
                "fiatlux-obj-{}-{tag}-{}",
                std::process::id(),
                NEXT.fetch_add(1, Ordering::Relaxed)
            ));
            std::fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }

        pub fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
            let path = self.0.join(name);
            std::fs::write(&path, contents).unwrap();
            path
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    pub fn load_text(obj: &str) -> Result<ObjModel> {
        let dir = TempDir::new("t");
        load_obj(&dir.write("test.obj", obj))
    }

    pub fn load_error(obj: &str) -> String {
        match load_text(obj) {
            Err(Error::Load { message, .. }) => message,
            other => panic!("expected a load error, got {other:?}"),
        }
    }

    pub const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
}

#[cfg(test)]
mod tests {
    use super::test_files::{load_error, load_text, TempDir, QUAD};
    use super::*;

    #[test]
    fn quad_becomes_two_triangles() {
        let model = load_text(&format!("{QUAD}f 1 2 3 4\n")).unwrap();
        assert_eq!(model.meshes.len(), 1);
        assert!(model.warnings.is_empty(), "{:?}", model.warnings);
        let (mesh, material) = &model.meshes[0];
        assert_eq!(*material, None);
        assert_eq!(mesh.triangles.len(), 2);
        mesh.validate().unwrap();
        // Counter-clockwise in the XY plane: normals +Z.
        assert!(mesh.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
        // A pentagon is a fan of three.
        let model =
            load_text("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n").unwrap();
        assert_eq!(model.triangle_count(), 3);
    }

    #[test]
    fn polygon_edges_mark_the_faces_outlines() {
        // A quad (vertices 1-4) and a pentagon (vertices 5-9) in one object.
        let text =
            format!("{QUAD}v 3 0 0\nv 4 0 0\nv 5 1 0\nv 4 2 0\nv 3 1 0\nf 1 2 3 4\nf 5 6 7 8 9\n");
        let model = load_text(&text).unwrap();
        assert!(model.warnings.is_empty(), "{:?}", model.warnings);
        let mesh = &model.meshes[0].0;
        mesh.validate().unwrap();
        assert_eq!(mesh.triangles.len(), 2 + 3);
        assert_eq!(mesh.polygon_edges, vec![0b011, 0b110, 0b011, 0b010, 0b110]);
        // The fans: each face's first corner with each pair of neighbouring later corners.
        let corners: Vec<[Vec3; 3]> = mesh
            .triangles
            .iter()
            .map(|t| t.map(|i| mesh.positions[i as usize]))
            .collect();
        let v = |x: f32, y: f32| Vec3::new(x, y, 0.0);
        assert_eq!(
            corners,
            vec![
                [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0)],
                [v(0.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)],
                [v(3.0, 0.0), v(4.0, 0.0), v(5.0, 1.0)],
                [v(3.0, 0.0), v(5.0, 1.0), v(4.0, 2.0)],
                [v(3.0, 0.0), v(4.0, 2.0), v(3.0, 1.0)],
            ]
        );
        // Triangles among polygons are all outline; a recomputation that splits vertices
        // keeps the flags with their triangles.
        let text = format!("{QUAD}f 1 2 3\nf 1 3 4 2\n");
        let path = TempDir::new("edges");
        let path = path.write("mixed.obj", text);
        let flat = LoadOptions {
            normals: Some(NormalKind::Crease { degrees: 0.0 }),
            ..Default::default()
        };
        for options in [LoadOptions::default(), flat] {
            let mesh = &load_obj_with(&path, &options).unwrap().meshes[0].0;
            mesh.validate().unwrap();
            assert_eq!(mesh.polygon_edges, vec![0b111, 0b011, 0b110]);
        }

        // Only triangles: no flags, every edge counts.
        let model = load_text(&format!("{QUAD}f 1 2 3\nf 1 3 4\n")).unwrap();
        let mesh = &model.meshes[0].0;
        assert!(mesh.polygon_edges.is_empty());
        assert_eq!(mesh.polygon_edge_flags(1), 0b111);
    }

    #[test]
    fn own_fan_matches_the_triangulation_of_tobj() {
        // Triangles, quads, larger polygons, repeated corners, normals and several objects:
        // the same vertices and triangles as tobj's own triangulation gives.
        let text = "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nvn 1 0 0\n\
                    o a\nf 1 2 3 4 5 6\nf 6 5 4//1\nf 2//2 3//1 4//2 5//1\nf 1 1 2 3\n\
                    o b\nf 3 4 5\nf 1 2 3 4 5\no c\nf 6 5 4\n";
        let mut warnings = Vec::new();
        let (prepared, _) = super::super::obj_scan::prepare_obj(text, &mut warnings).unwrap();
        let load = |triangulate: bool| {
            let options = tobj::LoadOptions {
                triangulate,
                single_index: true,
                ignore_points: true,
                ignore_lines: true,
            };
            tobj::load_obj_buf(&mut prepared.as_bytes(), &options, |_| {
                Err(tobj::LoadError::OpenFileFailed)
            })
            .unwrap()
            .0
        };
        let (theirs, ours) = (load(true), load(false));
        assert_eq!(theirs.len(), 3);
        assert_eq!(ours.len(), 3);
        for (t, o) in theirs.iter().zip(&ours) {
            assert_eq!(t.mesh.positions, o.mesh.positions, "{}", t.name);
            assert_eq!(t.mesh.normals, o.mesh.normals, "{}", t.name);
            let (triangles, flags) = fan_triangulate(&o.mesh.indices, &o.mesh.face_arities);
            let expected: Vec<[u32; 3]> = t
                .mesh
                .indices
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect();
            assert_eq!(triangles, expected, "{}", t.name);
            assert!(flags.is_empty() || flags.len() == triangles.len());
        }
        // Object c is a single triangle; a and b have polygons.
        assert!(
            fan_triangulate(&ours[2].mesh.indices, &ours[2].mesh.face_arities)
                .1
                .is_empty()
        );
    }

    #[test]
    fn normals_from_the_file_are_used_and_repaired() {
        let text =
            format!("{QUAD}vn 0 0 2\nvn 0 0 0\nvn 1 0 0\nf 1//1 2//2 3//3\nf 1//1 3//3 4//1\n");
        let model = load_text(&text).unwrap();
        let mesh = &model.meshes[0].0;
        mesh.validate().unwrap();
        let normal_at =
            |p: Vec3| mesh.normals[mesh.positions.iter().position(|q| *q == p).unwrap()];
        assert_eq!(normal_at(Vec3::ZERO), Vec3::Z); // normalized
        assert_eq!(normal_at(Vec3::X), Vec3::Z); // zero: recomputed
        assert_eq!(normal_at(Vec3::new(1.0, 1.0, 0.0)), Vec3::X); // kept as given

        // Normals referenced but not defined: computed, with a warning.
        let model = load_text(&format!("{QUAD}f 1//1 2//2 3//3\n")).unwrap();
        assert!(
            model.warnings.iter().any(|w| w.contains("normals")),
            "{:?}",
            model.warnings
        );
        assert!(model.meshes[0].0.normals.iter().all(|n| *n == Vec3::Z));
    }

    #[test]
    fn load_options_recompute_normals() {
        // A welded cube whose file normals all point along +x.
        let mut text = String::new();
        for p in 0..8 {
            let c = |bit: i32| if p & bit == 0 { -1 } else { 1 };
            text += &format!("v {} {} {}\n", c(1), c(2), c(4));
        }
        text += "vn 1 0 0\n";
        // Quads counter-clockwise seen from outside, by corner numbers (bit 0: x, 1: y, 2: z).
        for [a, b, c, d] in [
            [1, 3, 7, 5],
            [0, 4, 6, 2],
            [2, 6, 7, 3],
            [0, 1, 5, 4],
            [4, 5, 7, 6],
            [0, 2, 3, 1],
        ] {
            text += &format!("f {}//1 {}//1 {}//1 {}//1\n", a + 1, b + 1, c + 1, d + 1);
        }
        let dir = TempDir::new("normals");
        let path = dir.write("cube.obj", &text);

        let given = load_obj(&path).unwrap();
        assert!(given.meshes[0].0.normals.iter().all(|n| *n == Vec3::X));
        assert_eq!(
            load_obj_with(&path, &LoadOptions::default())
                .unwrap()
                .meshes[0]
                .0,
            given.meshes[0].0
        );

        let options = LoadOptions {
            normals: Some(NormalKind::Crease { degrees: 30.0 }),
            ..Default::default()
        };
        let model = load_obj_with(&path, &options).unwrap();
        let mesh = &model.meshes[0].0;
        mesh.validate().unwrap();
        assert_eq!(mesh.triangles.len(), 12);
        assert_eq!(mesh.positions.len(), 24);
        for t in &mesh.triangles {
            let p = t.map(|i| mesh.positions[i as usize]);
            let face = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
            assert!(t.iter().all(|&i| mesh.normals[i as usize] == face), "{t:?}");
        }

        let options = LoadOptions {
            normals: Some(NormalKind::AngleWeighted),
            ..Default::default()
        };
        let mesh = &load_obj_with(&path, &options).unwrap().meshes[0].0;
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!((*n - p.normalize()).length() < 1e-6, "{p}: {n}");
        }
    }

    #[test]
    fn files_without_triangles_are_errors() {
        assert_eq!(load_error(""), "no triangles");
        assert_eq!(load_error(QUAD), "no triangles");
        assert_eq!(load_error(&format!("{QUAD}f 1 2\np 1\n")), "no triangles");
        // `l` elements are curves, not polygons.
        assert_eq!(load_error(&format!("{QUAD}l 1 2 3 4\n")), "no triangles");
    }

    #[test]
    fn objects_and_materials_split_meshes() {
        let dir = TempDir::new("split");
        dir.write("s.mtl", "newmtl a\nKd 1 0 0\nnewmtl b\nKd 0 1 0\n");
        let obj = format!(
            "mtllib s.mtl\n{QUAD}o one\nusemtl a\nf 1 2 3\nusemtl b\nf 1 3 4\no two\nf -4 -3 -2\n"
        );
        let model = load_obj(&dir.write("s.obj", obj)).unwrap();
        let used: Vec<(usize, Option<usize>)> = model
            .meshes
            .iter()
            .map(|(m, i)| (m.triangles.len(), *i))
            .collect();
        assert_eq!(used, vec![(1, Some(0)), (1, Some(1)), (1, Some(1))]);
        assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    }

    /// The real meshes beside the project (never copied into it), when present.
    #[test]
    fn shared_meshes_load_with_their_documented_triangle_counts() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/meshes");
        if !root.is_dir() {
            eprintln!("skipped: {} not found", root.display());
            return;
        }
        let expected = [
            ("stanford_bunny/stanford-bunny.obj", 69_451),
            ("cornell_box_mcguire/CornellBox-Original.obj", 36),
            ("teapot/teapot.obj", 6_320),
            ("spot_lowres_normals/spot_low_resolution.obj", 1_654),
            ("bunny_lowres_npm/bunny.obj", 3_674),
            ("spot/spot_triangulated.obj", 5_856),
            ("armadillo_remeshed/armadillo.obj", 29_170),
            ("tobj_cornell_box/cornell_box.obj", 36),
            ("tobj_cornell_box/quad.obj", 5),
        ];
        for (file, triangles) in expected {
            let path = root.join(file);
            if !path.exists() {
                eprintln!("skipped: {} not found", path.display());
                continue;
            }
            let model = load_obj(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(model.triangle_count(), triangles, "{file}");
            for (mesh, material) in &model.meshes {
                mesh.validate().unwrap();
                assert!(material.is_none_or(|i| i < model.materials.len()));
            }
            eprintln!(
                "{file}: {} triangles, warnings {:?}",
                triangles, model.warnings
            );
        }
        let cornell = load_obj(&root.join("cornell_box_mcguire/CornellBox-Original.obj")).unwrap();
        assert!(cornell.materials.iter().any(|m| m.name == "leftWall"
            && m.diffuse == Vec3::new(0.63, 0.065, 0.05)
            && m.specular == Vec3::ZERO
            && m.shininess == 10.0));
        assert!(cornell.meshes.iter().all(|(_, m)| m.is_some()));

        // The tricky files load or fail cleanly, never panic.
        if let Ok(entries) = std::fs::read_dir(root.join("tricky")) {
            for entry in entries.flatten() {
                let path = entry.path();
                if path.extension().is_some_and(|e| e == "obj") {
                    match load_obj(&path) {
                        Ok(m) => eprintln!(
                            "{}: {} triangles, warnings {:?}",
                            path.display(),
                            m.triangle_count(),
                            m.warnings
                        ),
                        Err(e) => eprintln!("{e}"),
                    }
                }
            }
        }
    }
}
