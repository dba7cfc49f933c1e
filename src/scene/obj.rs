//! OBJ + MTL loading.
//!
//! tobj does the parsing; polygons are fan-triangulated here, exactly as tobj would, so that
//! each triangle can record which of its edges belong to the polygon (see
//! [`Mesh::polygon_edges`]).  tobj's errors carry no line number and it accepts things a
//! renderer cannot use (NaN coordinates, `l` polylines turned into polygons, ...), so the
//! file first goes through an own line-by-line scan that checks every `v`, `vn` and `f` line
//! and reports the first bad one with its line number.
//! The scan also hands tobj a normalized copy of the text: comments stripped, vertex colours
//! and texture coordinates (not used by the renderer) removed, face indices made absolute.
//! That way the known inputs on which tobj errors out without a reason (or panics, such as
//! `Kd 0.5` in an MTL file) never reach it.
//!
//! Everything that is only dubious ends up in [`ObjModel::warnings`] instead of an error: a
//! missing or broken MTL file, unsupported MTL properties, ignored `l` elements, faces with
//! fewer than three vertices, objects without faces, a cut-off last line.

use super::mesh::NormalKind;
use super::{Material, Mesh};
use crate::{Error, Result};
use glam::Vec3;
use std::cell::{Cell, RefCell};
use std::collections::HashSet;
use std::fmt::Write as _;
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};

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

/// What [`load_obj_with`] does beyond parsing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// `None`: the file's normals are used where it has them (zero or non-finite ones are
    /// recomputed, see [`Mesh::repair_normals`]), meshes without normals get
    /// [`NormalKind::AngleWeighted`].  `Some(kind)`: every mesh's normals are computed with
    /// `kind`, whatever the file says ([`NormalKind::Crease`] may then add vertices).
    pub normals: Option<NormalKind>,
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
/// let flat = LoadOptions { normals: Some(NormalKind::Crease { degrees: 30.0 }) };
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
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
    let text = decode_text(&bytes, "OBJ").map_err(fail)?;
    let mut warnings = Vec::new();
    let prepared = prepare_obj(text, &mut warnings).map_err(fail)?;

    let libraries = MtlLibraries {
        dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
        warnings: RefCell::new(Vec::new()),
        reported: RefCell::new(HashSet::new()),
        failed: Cell::new(false),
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
        let mut reader = prepared.text.as_bytes();
        tobj::load_obj_buf(&mut reader, &tobj_options, |p| libraries.load(p))
    }));
    warnings.append(&mut libraries.warnings.borrow_mut());
    let (models, tobj_materials) = match parsed {
        Ok(Ok(loaded)) => loaded,
        Ok(Err(e)) => return Err(fail(format!("OBJ parse error: {e}"))),
        Err(_) => return Err(fail("the OBJ parser failed on this file".to_string())),
    };
    // MTL failures were already reported, file by file, by the loader.
    let tobj_materials = tobj_materials.unwrap_or_default();
    let materials: Vec<Material> = tobj_materials.iter().map(convert_material).collect();

    if !libraries.failed.get() {
        let known: HashSet<&str> = materials.iter().map(|m| m.name.as_str()).collect();
        for (name, line) in &prepared.usemtl {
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
            warnings.push(format!("object `{name}` has no faces and was skipped"));
            continue;
        }
        let positions: Vec<Vec3> = m
            .positions
            .chunks_exact(3)
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        let (triangles, polygon_edges) = fan_triangulate(&m.indices, &m.face_arities);
        let mut mesh = Mesh {
            positions,
            normals: Vec::new(),
            triangles,
            polygon_edges,
        };
        if let Some(kind) = options.normals {
            // Asked for explicitly: the file's normals, complete or not, are not used.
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

/// The file as text, or why it is not: control bytes mean a binary file, then it must be
/// UTF-8.  A byte-order mark is dropped (tobj would read it as part of the first keyword).
fn decode_text<'a>(bytes: &'a [u8], kind: &str) -> std::result::Result<&'a str, String> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let line_at = |offset: usize| 1 + bytes[..offset].iter().filter(|&&b| b == b'\n').count();
    let binary =
        |b: u8| (b < 0x20 && !matches!(b, b'\t' | b'\n' | b'\r' | 0x0b | 0x0c)) || b == 0x7f;
    if let Some(offset) = bytes.iter().position(|&b| binary(b)) {
        return Err(format!(
            "not a text {kind} file (byte 0x{:02x} on line {})",
            bytes[offset],
            line_at(offset)
        ));
    }
    std::str::from_utf8(bytes).map_err(|e| {
        format!(
            "line {}: not valid UTF-8 text (not a text {kind} file?)",
            line_at(e.valid_up_to())
        )
    })
}

/// The normalized OBJ text for tobj, and what the scan learned on the way.
struct PreparedObj {
    text: String,
    /// Material names used, each with the first line that uses it.
    usemtl: Vec<(String, usize)>,
}

/// Running state of the line scan.
#[derive(Default)]
struct ObjScan {
    out: String,
    vertices: usize,
    normals: usize,
    usemtl: Vec<(String, usize)>,
    usemtl_seen: HashSet<String>,
    /// (count, first line) of `l` elements, of faces with fewer than 3 corners, and of faces
    /// that refer to normals while none are defined.
    polylines: (usize, usize),
    short_faces: (usize, usize),
    dangling_normals: (usize, usize),
}

fn count(c: &mut (usize, usize), line: usize) {
    if c.0 == 0 {
        c.1 = line;
    }
    c.0 += 1;
}

fn prepare_obj(text: &str, warnings: &mut Vec<String>) -> std::result::Result<PreparedObj, String> {
    let mut scan = ObjScan {
        out: String::with_capacity(text.len()),
        ..Default::default()
    };
    let unterminated = !text.is_empty() && !text.ends_with('\n');
    let mut lines = text.lines().enumerate().peekable();
    while let Some((i, line)) = lines.next() {
        let number = i + 1;
        let last = lines.peek().is_none();
        let start = scan.out.len();
        if let Err(message) = scan.line(line, number) {
            if last && unterminated {
                scan.out.truncate(start);
                warnings.push(format!(
                    "line {number}: {message}; it is the last line and has no line break, so the file looks cut off: the line was ignored"
                ));
            } else {
                return Err(format!("line {number}: {message}"));
            }
        }
        scan.out.push('\n');
    }
    let (n, first) = scan.polylines;
    if n > 0 {
        warnings.push(format!(
            "{n} line element(s) (`l`) ignored, first on line {first}: only faces are drawn"
        ));
    }
    let (n, first) = scan.short_faces;
    if n > 0 {
        warnings.push(format!(
            "{n} face(s) with fewer than 3 vertices ignored, first on line {first}"
        ));
    }
    let (n, first) = scan.dangling_normals;
    if n > 0 {
        warnings.push(format!(
            "{n} face(s) refer to normals but no normal was defined before them (first on line {first}); those normals are computed"
        ));
    }
    Ok(PreparedObj {
        text: scan.out,
        usemtl: scan.usemtl,
    })
}

/// `s` as a number, the way tobj parses it (so "nan" and "inf" are numbers here).
fn parse_num(s: &str) -> Option<f32> {
    s.parse::<f32>().ok()
}

impl ObjScan {
    /// Checks one line and appends its normalized form (without the line break) to `out`.
    /// On error nothing is counted, so the caller may drop the line.
    fn line(&mut self, line: &str, number: usize) -> std::result::Result<(), String> {
        let data = line.split('#').next().unwrap_or("");
        let mut words = data.split_whitespace();
        let Some(keyword) = words.next() else {
            return Ok(());
        };
        match keyword {
            "v" => self.vertex(words),
            "vn" => self.normal(words),
            "f" => self.face(words, number),
            // Texture coordinates are not used: dropping them (and their indices in faces)
            // also spares tobj's checks of indices that do not matter here.
            "vt" => Ok(()),
            // tobj turns `l` elements of three or more points into polygons; they are curves.
            "l" => {
                count(&mut self.polylines, number);
                Ok(())
            }
            "usemtl" | "mtllib" => {
                let rest = data.trim_start()[keyword.len()..].trim();
                if rest.is_empty() {
                    return Err(format!("`{keyword}` without a name"));
                }
                if keyword == "usemtl" && self.usemtl_seen.insert(rest.to_string()) {
                    self.usemtl.push((rest.to_string(), number));
                }
                // One space after the keyword: tobj splits at the first space only.
                let _ = write!(self.out, "{keyword} {rest}");
                Ok(())
            }
            // o, g, s and everything tobj ignores.  Leading blanks would end up in tobj's
            // object names.
            _ => {
                self.out.push_str(data.trim());
                Ok(())
            }
        }
    }

    fn vertex<'a>(
        &mut self,
        words: impl Iterator<Item = &'a str>,
    ) -> std::result::Result<(), String> {
        let values: Vec<&str> = words.collect();
        if !matches!(values.len(), 3 | 4 | 6) {
            return Err(format!(
                "bad vertex: expected `v x y z`, `v x y z w` or `v x y z r g b`, found {} value(s)",
                values.len()
            ));
        }
        let mut xyz = [0.0f32; 3];
        for (k, s) in values.iter().take(3).enumerate() {
            xyz[k] = parse_num(s).ok_or_else(|| format!("bad vertex: `{s}` is not a number"))?;
        }
        let mut w = 1.0;
        if values.len() == 4 {
            w = parse_num(values[3])
                .ok_or_else(|| format!("bad vertex: w `{}` is not a number", values[3]))?;
            if w == 0.0 {
                return Err("bad vertex: w is 0".to_string());
            }
        }
        // tobj divides by w in f32, so check what it will compute.
        if let Some(k) = xyz.iter().position(|c| !(c / w).is_finite()) {
            return Err(format!(
                "bad vertex: coordinate `{}` is not finite",
                if (xyz[k]).is_finite() {
                    format!("{} / w", values[k])
                } else {
                    values[k].to_string()
                }
            ));
        }
        // Colours (6 values) are dropped: tobj fails on files where only some vertices have one.
        let _ = write!(self.out, "v {} {} {}", values[0], values[1], values[2]);
        if values.len() == 4 {
            let _ = write!(self.out, " {}", values[3]);
        }
        self.vertices += 1;
        Ok(())
    }

    fn normal<'a>(
        &mut self,
        words: impl Iterator<Item = &'a str>,
    ) -> std::result::Result<(), String> {
        let values: Vec<&str> = words.collect();
        if values.len() < 3 {
            return Err(format!(
                "bad normal: expected `vn x y z`, found {} value(s)",
                values.len()
            ));
        }
        if let Some(s) = values[..3].iter().find(|s| parse_num(s).is_none()) {
            return Err(format!("bad normal: `{s}` is not a number"));
        }
        // Non-finite or zero normals are allowed here: `Mesh::repair_normals` replaces them.
        let _ = write!(self.out, "vn {} {} {}", values[0], values[1], values[2]);
        self.normals += 1;
        Ok(())
    }

    fn face<'a>(
        &mut self,
        words: impl Iterator<Item = &'a str>,
        number: usize,
    ) -> std::result::Result<(), String> {
        let corners: Vec<&str> = words.collect();
        let mut out = String::from("f");
        let mut dangling = false;
        for corner in &corners {
            let mut parts = corner.split('/');
            let v = parts.next().unwrap_or("");
            let vt = parts.next().unwrap_or("");
            let vn = parts.next().unwrap_or("");
            if parts.next().is_some() {
                return Err(format!(
                    "bad face: `{corner}` has more than three `/`-separated parts"
                ));
            }
            let v = resolve(v, self.vertices, "vertex", "vertices", corner)?;
            if !vt.is_empty() && vt.parse::<i64>().is_err() {
                return Err(format!(
                    "bad face: `{vt}` in `{corner}` is not a texture coordinate index"
                ));
            }
            let _ = write!(out, " {v}");
            if !vn.is_empty() {
                if self.normals == 0 {
                    if vn.parse::<i64>().is_err() {
                        return Err(format!(
                            "bad face: `{vn}` in `{corner}` is not a normal index"
                        ));
                    }
                    dangling = true;
                } else {
                    let n = resolve(vn, self.normals, "normal", "normals", corner)?;
                    let _ = write!(out, "//{n}");
                }
            }
        }
        if corners.len() < 3 {
            // tobj would drop these as points and lines anyway.
            count(&mut self.short_faces, number);
            return Ok(());
        }
        if dangling {
            count(&mut self.dangling_normals, number);
        }
        self.out.push_str(&out);
        Ok(())
    }
}

/// The absolute 1-based index that OBJ index `s` denotes when `defined` elements precede it.
fn resolve(
    s: &str,
    defined: usize,
    what: &str,
    plural: &str,
    corner: &str,
) -> std::result::Result<usize, String> {
    if s.is_empty() {
        return Err(format!("bad face: `{corner}` has no {what} index"));
    }
    let i: i64 = s
        .parse()
        .map_err(|_| format!("bad face: `{s}` is not a {what} index"))?;
    let before = format!(
        "{defined} {} defined before this line",
        if defined == 1 { what } else { plural }
    );
    if i == 0 {
        Err(format!("bad face: {what} index 0 (OBJ indices start at 1)"))
    } else if i > 0 && i as u64 > defined as u64 {
        Err(format!(
            "bad face: {what} index {i} is out of range: {before}"
        ))
    } else if i < 0 && i.unsigned_abs() > defined as u64 {
        Err(format!(
            "bad face: relative {what} index {i} is out of range: {before}"
        ))
    } else if i > 0 {
        Ok(i as usize)
    } else {
        Ok(defined + 1 - i.unsigned_abs() as usize)
    }
}

/// The MTL loader handed to tobj: reads each library relative to the OBJ file, reports
/// problems as warnings and gives tobj a checked copy of the text.
struct MtlLibraries {
    dir: PathBuf,
    warnings: RefCell<Vec<String>>,
    /// Property names already warned about, so each is reported once per OBJ file.
    reported: RefCell<HashSet<String>>,
    failed: Cell<bool>,
}

impl MtlLibraries {
    fn load(&self, name: &Path) -> tobj::MTLLoadResult {
        let full = self.dir.join(name);
        let mut files = vec![full.clone()];
        // `mtllib a.mtl b.mtl` names several files; tobj passes them on as one name.
        if !full.exists() {
            let text = name.to_string_lossy();
            let parts: Vec<PathBuf> = text.split_whitespace().map(|p| self.dir.join(p)).collect();
            if parts.len() > 1 && parts.iter().any(|p| p.exists()) {
                files = parts;
            }
        }
        // Checked texts of several files concatenate into one library.
        let mut text = String::new();
        let mut any = false;
        for file in &files {
            if let Some(checked) = self.read_checked(file) {
                text.push_str(&checked);
                any = true;
            }
        }
        if !any {
            return Err(tobj::LoadError::OpenFileFailed);
        }
        let mut reader = text.as_bytes();
        tobj::load_mtl_buf(&mut reader).inspect_err(|e| {
            self.warn(&full, &format!("parse error: {e}"));
        })
    }

    fn warn(&self, path: &Path, message: &str) {
        self.failed.set(true);
        self.warnings.borrow_mut().push(format!(
            "material library {}: {message}; its materials are replaced by the default",
            path.display()
        ));
    }

    /// The checked text of one MTL file, or `None` (with a warning) if it cannot be used.
    fn read_checked(&self, path: &Path) -> Option<String> {
        let bytes = std::fs::read(path)
            .map_err(|e| self.warn(path, &format!("cannot read it ({e})")))
            .ok()?;
        let text = decode_text(&bytes, "MTL")
            .map_err(|e| self.warn(path, &e))
            .ok()?;
        Some(self.check_mtl(text, path))
    }

    /// Keeps the lines tobj needs (newmtl, Ka, Kd, Ks, Ns) in a form it parses; warns about
    /// bad values and, once per name, about properties the renderer does not support.
    fn check_mtl(&self, text: &str, path: &Path) -> String {
        let mut out = String::with_capacity(text.len());
        let file = path.file_name().map_or_else(
            || path.display().to_string(),
            |f| f.to_string_lossy().into_owned(),
        );
        for (i, line) in text.lines().enumerate() {
            let number = i + 1;
            let data = line.split('#').next().unwrap_or("").trim();
            let mut words = data.split_whitespace();
            let Some(key) = words.next() else {
                out.push('\n');
                continue;
            };
            let values: Vec<&str> = words.collect();
            let bad = |what: &str| {
                self.warnings
                    .borrow_mut()
                    .push(format!("{file} line {number}: {what}; the default is used"));
            };
            match key {
                "newmtl" => {
                    let name = data["newmtl".len()..].trim();
                    if name.is_empty() {
                        bad("`newmtl` without a name");
                        out.push_str("newmtl (unnamed)");
                    } else {
                        let _ = write!(out, "newmtl {name}");
                    }
                }
                "Ka" | "Kd" | "Ks" => {
                    let v: Vec<f32> = values.iter().map_while(|s| parse_num(s)).collect();
                    let rgb = match v.len() {
                        // "Kd r" means grey, as in the MTL specification.
                        1 => Some([v[0]; 3]),
                        n if n >= 3 => Some([v[0], v[1], v[2]]),
                        _ => None,
                    };
                    match rgb.filter(|c| c.iter().all(|x| x.is_finite())) {
                        Some([r, g, b]) => {
                            let _ = write!(out, "{key} {r} {g} {b}");
                        }
                        None => bad(&format!("`{data}` is not a finite RGB colour")),
                    }
                }
                "Ns" => match values.first().and_then(|s| parse_num(s)) {
                    Some(n) if n.is_finite() && n >= 0.0 => {
                        let _ = write!(out, "Ns {n}");
                    }
                    _ => bad(&format!("`{data}` is not a finite exponent >= 0")),
                },
                _ => {
                    // Not passed on: tobj would only store it (or fail on its value).
                    if self.reported.borrow_mut().insert(key.to_string()) {
                        self.warnings.borrow_mut().push(format!(
                            "{file} line {number}: MTL property `{key}` is not supported and is ignored"
                        ));
                    }
                }
            }
            out.push('\n');
        }
        out
    }
}

fn convert_material(m: &tobj::Material) -> Material {
    let d = Material::default();
    Material {
        name: m.name.clone(),
        ambient: m.ambient.map_or(d.ambient, Vec3::from),
        diffuse: m.diffuse.map_or(d.diffuse, Vec3::from),
        specular: m.specular.map_or(d.specular, Vec3::from),
        shininess: m.shininess.unwrap_or(d.shininess),
        ..d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh folder under the system temp dir, removed again when dropped.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(tag: &str) -> Self {
            static NEXT: AtomicUsize = AtomicUsize::new(0);
            let dir = std::env::temp_dir().join(format!(
                "fiatlux-obj-{}-{tag}-{}",
                std::process::id(),
                NEXT.fetch_add(1, Ordering::Relaxed)
            ));
            std::fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }

        fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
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

    fn load_text(obj: &str) -> Result<ObjModel> {
        let dir = TempDir::new("t");
        load_obj(&dir.write("test.obj", obj))
    }

    fn load_error(obj: &str) -> String {
        match load_text(obj) {
            Err(Error::Load { message, .. }) => message,
            other => panic!("expected a load error, got {other:?}"),
        }
    }

    const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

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
        let prepared = prepare_obj(text, &mut warnings).unwrap();
        let load = |triangulate: bool| {
            let options = tobj::LoadOptions {
                triangulate,
                single_index: true,
                ignore_points: true,
                ignore_lines: true,
            };
            tobj::load_obj_buf(&mut prepared.text.as_bytes(), &options, |_| {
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
    fn negative_indices_are_relative_to_the_vertices_so_far() {
        let text = format!("{QUAD}f -4 -3 -2\nv 5 5 5\nv 6 5 5\nv 5 6 5\nf -3 -2 -1\nf 1 -3 -1\n");
        let model = load_text(&text).unwrap();
        let mesh = &model.meshes[0].0;
        let tri = |t: usize| mesh.triangles[t].map(|i| mesh.positions[i as usize]);
        assert_eq!(tri(0), [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0)]);
        assert_eq!(
            tri(1),
            [
                Vec3::splat(5.0),
                Vec3::new(6.0, 5.0, 5.0),
                Vec3::new(5.0, 6.0, 5.0)
            ]
        );
        assert_eq!(
            tri(2),
            [Vec3::ZERO, Vec3::splat(5.0), Vec3::new(5.0, 6.0, 5.0)]
        );
        // -5 after four vertices is out of range.
        let e = load_error(&format!("{QUAD}f -1 -2 -5\n"));
        assert!(e.starts_with("line 5:") && e.contains("-5"), "{e}");
    }

    #[test]
    fn bad_face_indices_name_the_line() {
        let e = load_error(&format!("{QUAD}f 1 2 3\n# comment\nf 1 2 5\n"));
        assert!(
            e.starts_with("line 7:") && e.contains("index 5") && e.contains("4 vertices"),
            "{e}"
        );
        let e = load_error(&format!("{QUAD}f 0 1 2\n"));
        assert!(e.starts_with("line 5:") && e.contains("index 0"), "{e}");
        let e = load_error(&format!("{QUAD}f 1 2 x\n"));
        assert!(e.starts_with("line 5:") && e.contains("`x`"), "{e}");
        // A face before the vertex it uses (forward reference).
        let e = load_error("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n");
        assert!(e.starts_with("line 3:"), "{e}");
        let e = load_error(&format!("{QUAD}vn 0 0 1\nf 1//1 2//1 3//2\n"));
        assert!(
            e.starts_with("line 6:") && e.contains("normal index 2"),
            "{e}"
        );
        let e = load_error(&format!("{QUAD}f 1/1/1/1 2 3\n"));
        assert!(e.starts_with("line 5:"), "{e}");
    }

    #[test]
    fn bad_vertices_name_the_line() {
        for (v, what) in [
            ("v 1 nan 0", "nan"),
            ("v inf 0 0", "inf"),
            ("v 1e39 0 0", "1e39"),
            ("v 1 2", "2 value"),
            ("v 1 2 x", "`x`"),
            ("v 1 1 1 0", "w is 0"),
            ("v 1 1 1 1e-40", "not finite"),
        ] {
            let e = load_error(&format!("v 0 0 0\n{v}\nv 0 1 0\nf 1 2 3\n"));
            assert!(
                e.starts_with("line 2: bad vertex") && e.contains(what),
                "{v}: {e}"
            );
        }
        let e = load_error("v 0 0 0\nvn 0 zero 1\n");
        assert!(e.starts_with("line 2: bad normal"), "{e}");
    }

    #[test]
    fn vertex_variants_and_comments_are_accepted() {
        let text =
            "v 0 0 0 1 0 0 # red\nv 2 0 0 2\nv 0 1 0\r\n\u{a0}\n  f 1/7 2/8 3/9 # tex coords\n";
        let model = load_text(&format!("\u{feff}{text}")).unwrap();
        let mesh = &model.meshes[0].0;
        assert_eq!(mesh.positions, vec![Vec3::ZERO, Vec3::X, Vec3::Y]);
        assert!(model.warnings.is_empty(), "{:?}", model.warnings);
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
        };
        let mesh = &load_obj_with(&path, &options).unwrap().meshes[0].0;
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!((*n - p.normalize()).length() < 1e-6, "{p}: {n}");
        }
    }

    #[test]
    fn materials_map_to_phong_coefficients() {
        let dir = TempDir::new("mtl");
        dir.write(
            "m.mtl",
            "newmtl red\nKa 0.1 0 0\nKd 0.9 0 0 # comment\nKs 0.5 0.5 0.5\nNs 20\n\
             newmtl grey\nKd 0.5\nnewmtl broken\nKa 1 2\nNs -1\n",
        );
        let obj = format!("mtllib m.mtl\n{QUAD}usemtl red\nf 1 2 3\nusemtl grey\nf 1 3 4\nusemtl broken\nf 2 3 4\n");
        let model = load_obj(&dir.write("m.obj", obj)).unwrap();
        assert_eq!(model.materials.len(), 3);
        let red = &model.materials[0];
        assert_eq!(red.name, "red");
        assert_eq!(red.ambient, Vec3::new(0.1, 0.0, 0.0));
        assert_eq!(red.diffuse, Vec3::new(0.9, 0.0, 0.0));
        assert_eq!(red.specular, Vec3::splat(0.5));
        assert_eq!(red.shininess, 20.0);
        let d = Material::default();
        let grey = &model.materials[1];
        assert_eq!(grey.diffuse, Vec3::splat(0.5));
        assert_eq!(
            (grey.ambient, grey.specular, grey.shininess),
            (d.ambient, d.specular, d.shininess)
        );
        let broken = &model.materials[2];
        assert_eq!((broken.ambient, broken.shininess), (d.ambient, d.shininess));
        assert_eq!(model.warnings.len(), 2, "{:?}", model.warnings);
        assert!(
            model.warnings[0].contains("m.mtl line 9"),
            "{:?}",
            model.warnings
        );
        let used: Vec<Option<usize>> = model.meshes.iter().map(|(_, m)| *m).collect();
        assert_eq!(used, vec![Some(0), Some(1), Some(2)]);
    }

    #[test]
    fn missing_mtl_is_a_warning() {
        let model = load_text(&format!("mtllib nowhere.mtl\n{QUAD}usemtl red\nf 1 2 3\n")).unwrap();
        assert_eq!(model.triangle_count(), 1);
        assert!(model.materials.is_empty());
        assert_eq!(model.meshes[0].1, None);
        assert_eq!(model.warnings.len(), 1, "{:?}", model.warnings);
        assert!(
            model.warnings[0].contains("nowhere.mtl"),
            "{:?}",
            model.warnings
        );

        // A binary MTL file is a warning too.
        let dir = TempDir::new("binmtl");
        dir.write("b.mtl", b"newmtl x\n\x00\x01\x02");
        let model =
            load_obj(&dir.write("b.obj", format!("mtllib b.mtl\n{QUAD}f 1 2 3\n"))).unwrap();
        assert!(model.warnings[0].contains("b.mtl") && model.warnings[0].contains("not a text"));

        // An existing library with an unknown material name.
        let dir = TempDir::new("unknown");
        dir.write("u.mtl", "newmtl blue\nKd 0 0 1\n");
        let model = load_obj(&dir.write(
            "u.obj",
            format!("mtllib u.mtl\n{QUAD}usemtl red\nf 1 2 3\n"),
        ))
        .unwrap();
        assert_eq!(model.meshes[0].1, None);
        assert!(
            model
                .warnings
                .iter()
                .any(|w| w.contains("line 6") && w.contains("red")),
            "{:?}",
            model.warnings
        );
    }

    #[test]
    fn unsupported_mtl_properties_warn_once_each() {
        let dir = TempDir::new("unsupported");
        dir.write(
            "p.mtl",
            "newmtl a\nKd 1 1 1\nd 0.5\nillum 2\nmap_Kd a b.png\n\nnewmtl b\nd 0.25\nNi 1.5\nillum 1\ncrazy_unknown stuff\n",
        );
        let model =
            load_obj(&dir.write("p.obj", format!("mtllib p.mtl\n{QUAD}usemtl b\nf 1 2 3\n")))
                .unwrap();
        assert_eq!(model.materials.len(), 2);
        assert_eq!(model.meshes[0].1, Some(1));
        let mut names: Vec<&str> = model
            .warnings
            .iter()
            .map(|w| w.split('`').nth(1).unwrap_or(w))
            .collect();
        names.sort();
        assert_eq!(
            names,
            vec!["Ni", "crazy_unknown", "d", "illum", "map_Kd"],
            "{:?}",
            model.warnings
        );
        assert!(model
            .warnings
            .iter()
            .any(|w| w.contains("p.mtl line 3") && w.contains("`d`")));
    }

    #[test]
    fn binary_and_unreadable_files_are_errors() {
        let dir = TempDir::new("bin");
        let garbage: Vec<u8> = (0..2000u32)
            .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
            .collect();
        let e = load_obj(&dir.write("g.obj", &garbage))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a text OBJ file"), "{e}");
        let e = load_obj(&dir.write("nul.obj", b"v 0 0 0\nv 1 0\x00 0\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("not a text OBJ file") && e.contains("line 2"),
            "{e}"
        );
        let e = load_obj(&dir.write("latin1.obj", b"v 0 0 0\n# caf\xe9\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("UTF-8"), "{e}");
        let missing = dir.0.join("missing.obj");
        match load_obj(&missing) {
            Err(Error::Load { path, message }) => {
                assert_eq!(path, missing);
                assert!(message.contains("cannot read"), "{message}");
            }
            other => panic!("{other:?}"),
        }
        // A folder is not readable as a file either.
        assert!(load_obj(&dir.0).is_err());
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
    fn empty_objects_and_ignored_elements_warn() {
        let text = format!("o empty\n{QUAD}o full\nf 1 2 3\nl 1 2 3\nf 1 4\no trailing\n");
        let model = load_text(&text).unwrap();
        assert_eq!(model.meshes.len(), 1);
        let w = model.warnings.join("\n");
        assert!(w.contains("1 line element") && w.contains("line 8"), "{w}");
        assert!(w.contains("fewer than 3") && w.contains("line 9"), "{w}");
        assert!(w.contains("`trailing` has no faces"), "{w}");
    }

    #[test]
    fn truncated_last_line_is_dropped_with_a_warning() {
        // Cut in the middle of a face or vertex: the complete part loads.
        for (cut, triangles, warns) in [
            ("f 1 2", 1, true),
            ("f 1 2 9", 1, true),
            ("f 1 2 3/x", 1, true),
            ("v 1.0 2", 1, true),
            // Indistinguishable from a complete face.
            ("f 1 2 3/", 2, false),
        ] {
            let model = load_text(&format!("{QUAD}f 1 2 3\n{cut}")).unwrap();
            assert_eq!(model.triangle_count(), triangles, "{cut}");
            let w = model.warnings.join("\n");
            assert_eq!(w.contains("line 6"), warns, "{cut}: {w}");
        }
        // The same line followed by a line break is an error (unless it is merely short).
        let e = load_error(&format!("{QUAD}f 1 2 3\nf 1 2 9\n"));
        assert!(e.starts_with("line 6:"), "{e}");
        // A file cut before its first face has no triangles.
        assert_eq!(load_error("v 0 0 0\nv 1 0 0\nv 0 1"), "no triangles");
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
