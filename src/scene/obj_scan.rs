//! The line-by-line scan that an OBJ file goes through on its way to tobj: every `v`,
//! `vn` and `f` line is checked and the first bad one reported with its line number, and
//! tobj reads a normalized form of each line (see the `obj` module for why).  The scan is a
//! reader ([`ScanReader`]) between the file and tobj, so the file is streamed: neither the
//! file nor its normalized copy is ever held whole in memory.  Also the text decoding and the
//! number parsing that the MTL check shares.

use std::collections::HashSet;
use std::fmt::Write as _;

/// The file as text, or why it is not: control bytes mean a binary file, then it must be
/// UTF-8.  A byte-order mark is dropped (tobj would read it as part of the first keyword).
pub(super) fn decode_text<'a>(bytes: &'a [u8], kind: &str) -> std::result::Result<&'a str, String> {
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

/// Running state of the line scan.
#[derive(Default)]
struct ObjScan {
    out: String,
    vertices: usize,
    normals: usize,
    texcoords: usize,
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

/// Reads an OBJ file line by line and hands tobj the normalized lines ([`BufRead`]): the
/// first bad line stops the stream with an I/O error, and [`ScanReader::finish`] then gives
/// its message, with the line number.
pub(super) struct ScanReader<R> {
    src: R,
    scan: ObjScan,
    /// The current raw line.
    raw: Vec<u8>,
    /// Read position in `scan.out`, the current normalized line.
    pos: usize,
    number: usize,
    error: Option<String>,
    warnings: Vec<String>,
}

impl<R: std::io::BufRead> ScanReader<R> {
    pub(super) fn new(src: R) -> Self {
        ScanReader {
            src,
            scan: ObjScan::default(),
            raw: Vec::new(),
            pos: 0,
            number: 0,
            error: None,
            warnings: Vec::new(),
        }
    }

    /// Reads and scans the next line into the normalized output; false at the end of the file
    /// (or at a cut-off last line, which is dropped with a warning).
    fn next_line(&mut self) -> std::result::Result<bool, String> {
        self.raw.clear();
        let n = self
            .src
            .read_until(b'\n', &mut self.raw)
            .map_err(|e| format!("cannot read the file: {e}"))?;
        if n == 0 {
            return Ok(false);
        }
        self.number += 1;
        let number = self.number;
        let unterminated = !self.raw.ends_with(b"\n");
        let mut bytes = &self.raw[..];
        if number == 1 {
            // A byte-order mark is dropped (tobj would read it as part of the first keyword).
            bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        }
        let binary =
            |b: u8| (b < 0x20 && !matches!(b, b'\t' | b'\n' | b'\r' | 0x0b | 0x0c)) || b == 0x7f;
        // A fold without an early exit, which the compiler vectorises; the byte is looked up
        // only for the message.
        if bytes.iter().fold(false, |bad, &b| bad | binary(b)) {
            let b = bytes.iter().copied().find(|&b| binary(b)).unwrap_or(0);
            return Err(format!(
                "not a text OBJ file (byte 0x{b:02x} on line {number})"
            ));
        }
        let text = std::str::from_utf8(bytes)
            .map_err(|_| format!("line {number}: not valid UTF-8 text (not a text OBJ file?)"))?;
        // As str::lines: without the line break and a carriage return before it.
        let line = text.strip_suffix('\n').unwrap_or(text);
        let line = line.strip_suffix('\r').unwrap_or(line);
        self.scan.out.clear();
        self.pos = 0;
        if let Err(message) = self.scan.line(line, number) {
            if unterminated {
                self.warnings.push(format!(
                    "line {number}: {message}; it is the last line and has no line break, so the file looks cut off: the line was ignored"
                ));
                return Ok(false);
            }
            return Err(format!("line {number}: {message}"));
        }
        self.scan.out.push('\n');
        Ok(true)
    }

    /// Ends the scan: the error that stopped it, else the warnings gathered on the way and
    /// the material names used (each with the first line that uses it).
    pub(super) fn finish(
        mut self,
        warnings: &mut Vec<String>,
    ) -> std::result::Result<Vec<(String, usize)>, String> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        warnings.append(&mut self.warnings);
        let (n, first) = self.scan.polylines;
        if n > 0 {
            warnings.push(format!(
                "{n} line element(s) (`l`) ignored, first on line {first}: only faces are drawn"
            ));
        }
        let (n, first) = self.scan.short_faces;
        if n > 0 {
            warnings.push(format!(
                "{n} face(s) with fewer than 3 vertices ignored, first on line {first}"
            ));
        }
        let (n, first) = self.scan.dangling_normals;
        if n > 0 {
            warnings.push(format!(
                "{n} face(s) refer to normals but no normal was defined before them (first on line {first}); those normals are computed"
            ));
        }
        Ok(self.scan.usemtl)
    }
}

impl<R: std::io::BufRead> std::io::Read for ScanReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let available = std::io::BufRead::fill_buf(self)?;
        let n = available.len().min(buf.len());
        buf[..n].copy_from_slice(&available[..n]);
        std::io::BufRead::consume(self, n);
        Ok(n)
    }
}

impl<R: std::io::BufRead> std::io::BufRead for ScanReader<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        if self.pos >= self.scan.out.len() && self.error.is_none() {
            match self.next_line() {
                Ok(true) => {}
                Ok(false) => {
                    self.scan.out.clear();
                    self.pos = 0;
                }
                Err(e) => {
                    self.error = Some(e);
                    self.scan.out.clear();
                    self.pos = 0;
                }
            }
        }
        if self.error.is_some() {
            // tobj stops at the error; `finish` reports the message.
            return Err(std::io::Error::other("the OBJ scan stopped"));
        }
        Ok(&self.scan.out.as_bytes()[self.pos..])
    }

    fn consume(&mut self, amount: usize) {
        self.pos += amount;
    }
}

/// The normalized text of a whole OBJ file (for tests), with the scan's warnings and the
/// material names used.
#[cfg(test)]
pub(super) fn prepare_obj(
    text: &str,
    warnings: &mut Vec<String>,
) -> std::result::Result<(String, Vec<(String, usize)>), String> {
    use std::io::Read as _;
    let mut reader = ScanReader::new(text.as_bytes());
    let mut out = String::new();
    let _ = reader.read_to_string(&mut out);
    let usemtl = reader.finish(warnings)?;
    Ok((out, usemtl))
}

/// `s` as a number, the way tobj parses it (so "nan" and "inf" are numbers here).
pub(super) fn parse_num(s: &str) -> Option<f32> {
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
        // Most lines have a few values: no allocation for up to 16.
        let mut few: [&str; 16] = [""; 16];
        let mut many: Vec<&str> = Vec::new();
        let mut n = 0;
        for w in words {
            if n < few.len() {
                few[n] = w;
            } else {
                if many.is_empty() {
                    many.extend_from_slice(&few);
                }
                many.push(w);
            }
            n += 1;
        }
        let values: &[&str] = if n <= few.len() { &few[..n] } else { &many };
        match keyword {
            "v" => self.vertex(values),
            "vn" => self.normal(values),
            "f" => self.face(values, number),
            "vt" => self.texcoord(values),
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

    fn vertex(&mut self, values: &[&str]) -> std::result::Result<(), String> {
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
        let n = if values.len() == 4 { 4 } else { 3 };
        self.out.push('v');
        for v in &values[..n] {
            self.out.push(' ');
            self.out.push_str(v);
        }
        self.vertices += 1;
        Ok(())
    }

    fn normal(&mut self, values: &[&str]) -> std::result::Result<(), String> {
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
        self.out.push_str("vn");
        for v in &values[..3] {
            self.out.push(' ');
            self.out.push_str(v);
        }
        self.normals += 1;
        Ok(())
    }

    /// `vt u [v [w]]`: u and v are kept (v defaults to 0, w is dropped); they must be finite.
    fn texcoord(&mut self, values: &[&str]) -> std::result::Result<(), String> {
        if values.is_empty() || values.len() > 3 {
            return Err(format!(
                "bad texture coordinate: expected `vt u v`, found {} value(s)",
                values.len()
            ));
        }
        let mut uv = [0.0f32; 2];
        for (k, s) in values.iter().take(2).enumerate() {
            uv[k] = parse_num(s)
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("bad texture coordinate: `{s}` is not a finite number"))?;
        }
        let _ = write!(self.out, "vt {} {}", uv[0], uv[1]);
        self.texcoords += 1;
        Ok(())
    }

    fn face(&mut self, corners: &[&str], number: usize) -> std::result::Result<(), String> {
        // Written straight into the line's output, which is cut back if the face is dropped.
        let start = self.out.len();
        let mut out = std::mem::take(&mut self.out);
        out.push('f');
        let result = self.face_corners(corners, &mut out);
        self.out = out;
        let dangling = match result {
            Ok(dangling) => dangling,
            Err(e) => {
                self.out.truncate(start);
                return Err(e);
            }
        };
        if corners.len() < 3 {
            // tobj would drop these as points and lines anyway.
            self.out.truncate(start);
            count(&mut self.short_faces, number);
            return Ok(());
        }
        if dangling {
            count(&mut self.dangling_normals, number);
        }
        Ok(())
    }

    /// Checks the corners of a face and appends their normalized form to `out`; returns
    /// whether some corner names a normal while none is defined.
    fn face_corners(
        &self,
        corners: &[&str],
        out: &mut String,
    ) -> std::result::Result<bool, String> {
        let mut dangling = false;
        for corner in corners {
            let mut parts = corner.split('/');
            let v = parts.next().unwrap_or("");
            let vt = parts.next().unwrap_or("");
            let vn = parts.next().unwrap_or("");
            if parts.next().is_some() {
                return Err(format!(
                    "bad face: `{corner}` has more than three `/`-separated parts"
                ));
            }
            let v_text = v;
            let v = resolve(v, self.vertices, "vertex", "vertices", corner)?;
            if !vt.is_empty() && vt.parse::<i64>().is_err() {
                return Err(format!(
                    "bad face: `{vt}` in `{corner}` is not a texture coordinate index"
                ));
            }
            out.push(' ');
            push_index(out, v_text, v);
            // Texture coordinates that were never defined are dropped (the mesh then has
            // none); defined ones must be in range.
            let vt_text = vt;
            let vt = if vt.is_empty() || self.texcoords == 0 {
                None
            } else {
                Some(resolve(
                    vt,
                    self.texcoords,
                    "texture coordinate",
                    "texture coordinates",
                    corner,
                )?)
            };
            if let Some(t) = vt {
                out.push('/');
                push_index(out, vt_text, t);
            }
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
                    out.push_str(if vt.is_some() { "/" } else { "//" });
                    push_index(out, vn, n);
                }
            }
        }
        Ok(dangling)
    }
}

/// Appends absolute index `i`, written as `s` in the file: `s` itself when it is already the
/// absolute index in digits (the common case, without formatting a number), else `i`.
fn push_index(out: &mut String, s: &str, i: usize) {
    if s.bytes().all(|b| b.is_ascii_digit()) {
        out.push_str(s);
    } else {
        let _ = write!(out, "{i}");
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
    // Formatted only for an error: this runs for every corner of every face.
    let before = || {
        format!(
            "{defined} {} defined before this line",
            if defined == 1 { what } else { plural }
        )
    };
    if i == 0 {
        Err(format!("bad face: {what} index 0 (OBJ indices start at 1)"))
    } else if i > 0 && i as u64 > defined as u64 {
        Err(format!(
            "bad face: {what} index {i} is out of range: {}",
            before()
        ))
    } else if i < 0 && i.unsigned_abs() > defined as u64 {
        Err(format!(
            "bad face: relative {what} index {i} is out of range: {}",
            before()
        ))
    } else if i > 0 {
        Ok(i as usize)
    } else {
        Ok(defined + 1 - i.unsigned_abs() as usize)
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::obj::load_obj;
    use crate::scene::obj::test_files::{load_error, load_text, TempDir, QUAD};
    use crate::Error;
    use glam::Vec3;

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
}
