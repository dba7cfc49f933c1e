//! A deterministic mutation fuzzer for the two file loaders: the OBJ + MTL loader
//! (`scene::obj::load_obj`) and the scene description loader (`scene::file::load_scene`).
//!
//! cargo-fuzz needs a nightly toolchain and a fuzzing crate, neither of which the project
//! has, so this is a plain integration test: a seeded PRNG mutates a corpus of valid inputs
//! (byte flips, insertions, deletions, truncation, duplicated and swapped lines, numbers
//! replaced by extreme values, face indices pushed out of range, NUL bytes, invalid UTF-8,
//! splices of two inputs, ...), every mutant is written to a file under
//! `CARGO_TARGET_TMPDIR` and loaded, and the loader must
//!
//! * not panic (each load runs under `catch_unwind`),
//! * not hang (each load runs on a worker thread and must finish within [`TIME_LIMIT`]),
//! * on `Ok`, return something renderable: every OBJ mesh passes `Mesh::validate`, every scene
//!   passes `Scene::validate`,
//! * on `Err`, return an `Error::Load` with a non-empty message that names the file.
//!
//! A failing input is saved under `target/tmp/fuzz_loaders/failures/` together with a report
//! (the panic message and backtrace) and printed as a Rust byte-string literal, ready to be
//! pasted into a regression test below.  Each input is written to disk *before* it is loaded,
//! so if the process dies outright (a stack overflow or an out-of-memory abort cannot be
//! caught) the culprit is still in `target/tmp/fuzz_loaders/<loader>-<pid>/`.
//!
//! ```text
//! cargo test --test fuzz_loaders -- --nocapture 2>&1 | grep fuzz:
//! FIATLUX_FUZZ_ITERATIONS=200000 FIATLUX_FUZZ_SEED=7 cargo test --release --test fuzz_loaders -- --nocapture
//! ```
//!
//! `FIATLUX_FUZZ_ITERATIONS` sets the number of mutants per loader (default
//! [`DEFAULT_ITERATIONS`], sized so the file runs in a few seconds on two cores),
//! `FIATLUX_FUZZ_SEED` the seed (default fixed, so every run tests the same inputs and a
//! failure reproduces).  `FIATLUX_FUZZ_NO_SKIP=1` also loads the slow scene inputs that the
//! default run skips (see [`known_scene_failure`]).

use fiatlux::scene::file::load_scene;
use fiatlux::scene::mesh::NormalKind;
use fiatlux::scene::obj::{load_obj, load_obj_with, LoadOptions, ObjModel};
use fiatlux::scene::procedural::{MAX_SEGMENTS, MAX_SUBDIVISIONS};
use fiatlux::Error;
use std::backtrace::Backtrace;
use std::cell::{Cell, RefCell};
use std::fmt::Write as _;
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Mutants per loader in a default run.  About 1 ms per load in the dev profile (the scene
/// corpus generates spheres and tori of a few thousand triangles), so both loaders together
/// take a few seconds, well under the 20 s this file may take on a two-core machine.
const DEFAULT_ITERATIONS: usize = 5000;

/// The default seed: fixed, so that `cargo test` is reproducible.
const DEFAULT_SEED: u64 = 0x0F1A_7105_F022_0001;

/// A load slower than this counts as a hang.  Every corpus input loads in milliseconds, so a
/// mutant that takes seconds has found a path whose cost the input controls.
const TIME_LIMIT: Duration = Duration::from_secs(2);

/// Mutants are cut to this size: growth by repeated duplication would otherwise only make the
/// run slower, and the loaders' interesting paths are all reachable with small files.
const MAX_INPUT: usize = 64 * 1024;

/// Failures saved and printed in full per run; the rest are only counted.
const MAX_REPORTED: usize = 8;

// ------------------------------------------------------------------------------------------
// PRNG
// ------------------------------------------------------------------------------------------

/// splitmix64: tiny, seedable and good enough to drive mutations; written out here because
/// the project has no `rand` dependency and reproducibility matters more than quality.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in 0..n (n > 0); the modulo bias is irrelevant for fuzzing.
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// True with probability `percent` / 100.
    fn percent(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

// ------------------------------------------------------------------------------------------
// Corpus
// ------------------------------------------------------------------------------------------

/// One fuzz input: the files written into the input's folder, the first being the one that is
/// loaded (the others are the MTL or OBJ files it refers to, mutated now and then as well).
#[derive(Clone, Debug)]
struct Case {
    files: Vec<(&'static str, Vec<u8>)>,
}

/// The MTL library the OBJ corpus refers to: every property the loader maps (Ka, Kd, Ks, Ns),
/// the one-value grey form, and some it only warns about.
const MTL: &str = "\
# materials for the fuzz corpus
newmtl red
Ka 0.1 0 0
Kd 0.9 0.1 0.1
Ks 0.5 0.5 0.5
Ns 32

newmtl blue
Ka 0 0 0.1
Kd 0.1 0.1 0.9 # trailing comment
Ks 1 1 1
Ns 200
d 0.5
illum 2
map_Kd blue.png

newmtl grey
Kd 0.5
";

/// A second library, for `mtllib` lines naming two files.
const MTL2: &str = "newmtl green\nKa 0 0.1 0\nKd 0.1 0.9 0.1\nKs 0 0 0\nNs 1\n";

/// Valid OBJ files covering the syntax the loader handles: v/vt/vn/f with every index form,
/// negative (relative) indices, quads, n-gons, objects and groups, materials, comments,
/// vertex colours and w, ignored elements, CRLF, a byte-order mark and a missing final line
/// break.
const OBJS: [&str; 8] = [
    // A triangle with texture coordinates and one shared normal.
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n",
    // A quad given with negative indices, followed by more vertices and relative faces.
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\nv 2 0 0\nv 3 0 0\nv 2 1 0\nf -3 -2 -1\nf 1 -3 -1\n",
    // N-gons (pentagon, hexagon), v//vn corners, objects, groups and smoothing groups.
    "# n-gons\no pentagon\nv 0 0 0\nv 1 0 0\nv 1.5 1 0\nv 0.5 1.8 0\nv -0.5 1 0\nvn 0 0 1\n\
     s 1\nf 1//1 2//1 3//1 4//1 5//1\no hexagon\ng ring\nv 3 0 0\nv 4 0 0\nv 4.5 0.8 0\n\
     v 4 1.6 0\nv 3 1.6 0\nv 2.5 0.8 0\ns off\nf 6 7 8 9 10 11\n",
    // A cube of quads with two materials from the MTL library.
    "mtllib m.mtl\no cube\nv -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv 1 1 -1\nv -1 -1 1\nv 1 -1 1\n\
     v -1 1 1\nv 1 1 1\nvn 1 0 0\nvn -1 0 0\nvn 0 1 0\nvn 0 -1 0\nvn 0 0 1\nvn 0 0 -1\n\
     usemtl red\nf 2//1 4//1 8//1 6//1\nf 1//2 5//2 7//2 3//2\nf 3//3 7//3 8//3 4//3\n\
     usemtl blue\nf 1//4 2//4 6//4 5//4\nf 5//5 6//5 8//5 7//5\nusemtl grey\nf 1//6 3//6 4//6 2//6\n",
    // Vertex colours, w, a point, a polyline, a short face and an unknown material, CRLF.
    "mtllib m.mtl\r\nv 0 0 0 1 0 0\r\nv 1 0 0 0 1 0\r\nv 0 1 0 0 0 1\r\nv 1 1 0 2\r\n\
     p 1\r\nl 1 2 3\r\nf 1 2\r\nusemtl nosuch\r\nf 1 2 3\r\nf 2 4 3\r\n",
    // A byte-order mark, leading blanks, tabs, a comment after a face, no final line break.
    "\u{feff}  v 0 0 0\n\tv 1 0 0\nv 0 1 0 # third\nvt 0.5 0.5\n  f 1/1 2/1 3/1 # tex only\nf 3 2 1",
    // Two libraries on one mtllib line, materials switching inside one object.
    "mtllib m.mtl m2.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nusemtl green\n\
     f 1 2 3\nusemtl red\nf 1 3 4\nusemtl green\nf 1 4 5\n",
    // Normals that need repairing (zero, unnormalised), a missing library, vn before v.
    "mtllib missing.mtl\nvn 0 0 0\nvn 0 0 5\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 1\n\
     f 1//1 2//2 3//2\nf 2//2 4//1 3//2\n",
];

/// The OBJ corpus, each file with both MTL libraries beside it.
fn obj_corpus() -> Vec<Case> {
    OBJS.iter()
        .map(|obj| Case {
            files: vec![
                ("model.obj", obj.as_bytes().to_vec()),
                ("m.mtl", MTL.as_bytes().to_vec()),
                ("m2.mtl", MTL2.as_bytes().to_vec()),
            ],
        })
        .collect()
}

/// The OBJ file the scene corpus loads: two objects, one of them with a material.
const SCENE_OBJ: &str = "mtllib mesh.mtl\no fold\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 1 1\n\
                         usemtl gold\nf 1//1 2//1 3//1\nf 2//1 1//1 4//1\no quad\nv 2 0 0\n\
                         v 3 0 0\nv 3 1 0\nv 2 1 0\nf -4 -3 -2 -1\n";
const SCENE_MTL: &str = "newmtl gold\nKa 0.2 0.15 0\nKd 0.8 0.6 0.1\nKs 1 0.9 0.5\nNs 80\n";

/// Hand-written scenes that together use every mesh kind, light kind, normals option and
/// material field of the format, next to the lecture scenes of the repository.
const SCENES: [&str; 4] = [
    // Everything at once.
    r#"// every field of the format
{
  "camera": { "eye": [0, 2, 6], "target": [0, 0.5, 0], "up": [0, 1, 0], "fov_y_degrees": 45, "near": 0.1, "far": 100 },
  "ambient": [0.2, 0.2, 0.25],
  "background": [0.1, 0.1, 0.1, 1],
  "shading": "gouraud",
  "materials": {
    "red":   { "ambient": [0.2, 0, 0], "diffuse": [0.8, 0.1, 0.1], "specular": [0.5, 0.5, 0.5], "shininess": 64, "shading": "phong", "blinn": true },
    "flat":  { "diffuse": [0.3, 0.8, 0.3], "shading": "flat", "two_sided": true },
    "toon":  { "diffuse": [0.3, 0.3, 0.9], "shading": "toon", "toon_bands": 3 },
    "plain": { }
  },
  "lights": [
    { "type": "point", "position": [3, 4, 5], "intensity": [1, 1, 1], "attenuation": [1, 0, 0.01] },
    { "type": "point", "position": [-3, 4, 5], "intensity": [0.5, 0.5, 0.5] },
    { "type": "spot", "position": [0, 5, 0], "direction": [0, -1, 0], "cutoff_degrees": 30, "exponent": 8, "intensity": [1, 0.9, 0.8], "attenuation": [1, 0.1, 0] },
    { "type": "spot", "position": [0, 5, 5], "direction": [0, -1, -1], "cutoff_degrees": 90, "intensity": [0.3, 0.3, 0.3] },
    { "type": "directional", "direction": [-1, -1, -1], "intensity": [0.2, 0.2, 0.2] }
  ],
  "objects": [
    { "mesh": { "sphere": { "radius": 1, "segments": 16, "rings": 8 } }, "material": "red", "translate": [-2, 0, 0] },
    { "mesh": { "icosphere": { "radius": 0.5, "subdivisions": 2 } }, "material": "toon", "normals": "average" },
    { "mesh": { "cube": { "size": 1 } }, "material": "flat", "normals": { "crease": 30 }, "rotate_degrees": [10, 20, 30], "scale": 0.5 },
    { "mesh": { "plane": { "width": 10, "depth": 8, "segments": 3 } }, "material": "plain", "translate": [0, -1, 0] },
    { "mesh": { "torus": { "major": 1, "minor": 0.25, "segments": 12, "sides": 6 } }, "normals": "area", "translate": [2, 0, 0] },
    { "mesh": { "obj": "mesh.obj" }, "normals": "angle", "translate": [0, 0, 2] },
    { "mesh": { "obj": "mesh.obj" } },
    { "mesh": { "obj": "mesh.obj" }, "material": "red", "normals": { "crease": 180 } }
  ]
}
"#,
    // The smallest scene there is.
    r#"{ "objects": [ { "mesh": { "cube": { "size": 1 } } } ] }"#,
    // Default segment counts, a toon default shading, comments between the lines.
    r#"{
  // toon by default, bands from the material
  "shading": "toon",
  "materials": { "m": { "toon_bands": 1, "shininess": 0 } },
  "lights": [ { "type": "directional", "direction": [0, 0, -1], "intensity": [1, 1, 1] } ],
  "objects": [
    // defaults everywhere
    { "mesh": { "sphere": { "radius": 0.5 } }, "material": "m" },
    { "mesh": { "icosphere": { "radius": 0.5 } }, "normals": { "crease": 0 } },
    { "mesh": { "torus": { "major": 2, "minor": 0.1 } } },
    { "mesh": { "plane": { "width": 1, "depth": 1 } }, "translate": [0, -1, 0], "rotate_degrees": [0, 45, 0] }
  ]
}"#,
    // An OBJ with its own materials next to flat default shading and spot lights only.
    r#"{
  "camera": { "eye": [3, 3, 3], "target": [0, 0, 0], "up": [0, 0, 1], "fov_y_degrees": 60, "near": 0.5, "far": 20 },
  "shading": "flat",
  "lights": [
    { "type": "spot", "position": [2, 2, 2], "direction": [-1, -1, -1], "cutoff_degrees": 45, "exponent": 0, "intensity": [2, 2, 2], "attenuation": [0, 0, 1] }
  ],
  "objects": [ { "mesh": { "obj": "mesh.obj" }, "scale": 2 } ]
}"#,
];

/// The scene corpus: the repository's lecture scenes and the hand-written ones, each with the
/// OBJ and MTL file the hand-written ones refer to.
fn scene_corpus() -> Vec<Case> {
    // Compiled in, so the test needs no path to the repository at run time.
    let lecture: [&[u8]; 3] = [
        include_bytes!("../scenes/lecture-ambient.json"),
        include_bytes!("../scenes/lecture-diffuse.json"),
        include_bytes!("../scenes/lecture-specular.json"),
    ];
    lecture
        .into_iter()
        .chain(SCENES.iter().map(|s| s.as_bytes()))
        .map(|scene| Case {
            files: vec![
                ("scene.json", scene.to_vec()),
                ("mesh.obj", SCENE_OBJ.as_bytes().to_vec()),
                ("mesh.mtl", SCENE_MTL.as_bytes().to_vec()),
            ],
        })
        .collect()
}

// ------------------------------------------------------------------------------------------
// Mutations
// ------------------------------------------------------------------------------------------

/// Values a number in the input is replaced by: the edges of f32, u32, i32, i64 and u64, NaN
/// and infinities in the spellings Rust's float parser accepts (and some it does not),
/// subnormals, signed zeros, and malformed numbers.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "0.0",
    "-0.0",
    "1",
    "-1",
    "2",
    "0.5",
    "-0.5",
    "1e-45",
    "1e-40",
    "-1e-40",
    "1e-7",
    "3.4028235e38",
    "3.5e38",
    "-3.5e38",
    "1e39",
    "-1e39",
    "1e308",
    "1e309",
    "-1e309",
    "nan",
    "NaN",
    "-nan",
    "inf",
    "-inf",
    "infinity",
    "Infinity",
    "4294967295",
    "4294967296",
    "2147483647",
    "2147483648",
    "-2147483648",
    "-2147483649",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775808",
    "-9223372036854775809",
    "18446744073709551615",
    "18446744073709551616",
    "99999999999999999999999999999",
    "1e",
    "1.",
    ".5",
    "+1",
    "--1",
    "0x10",
    "1_0",
    "180",
    "180.0001",
    "90",
    "89.999",
    "-180",
    "360",
    "1000",
    "100000",
];

/// Words of the OBJ and MTL formats, inserted at random places.
const OBJ_WORDS: &[&str] = &[
    "v ",
    "vn ",
    "vt ",
    "f ",
    "l ",
    "p ",
    "o ",
    "g ",
    "s ",
    "usemtl ",
    "mtllib ",
    "newmtl ",
    "Ka ",
    "Kd ",
    "Ks ",
    "Ns ",
    "d ",
    "illum ",
    "map_Kd ",
    "#",
    "/",
    "//",
    "///",
    " ",
    "\t",
    "\n",
    "\r\n",
    "\\\n",
    "m.mtl",
    "m2.mtl",
    "red",
    "model.obj",
    "../",
    "-",
    "1/1/1",
    "v 0 0 0\n",
    "f 1 2 3\n",
    "vn 0 0 1\n",
    "f -1 -2 -3\n",
    "\u{feff}",
];

/// Tokens of the scene format (JSON punctuation, keys, enum names), inserted at random places.
const JSON_WORDS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "null",
    "true",
    "false",
    "-",
    "1e999",
    "[]",
    "{}",
    "\"objects\"",
    "\"mesh\"",
    "\"material\"",
    "\"normals\"",
    "\"type\"",
    "\"crease\"",
    "\"obj\"",
    "\"sphere\"",
    "\"cube\"",
    "\"spot\"",
    "\"point\"",
    "\"directional\"",
    "\"toon\"",
    "\"toon_bands\"",
    "\"scale\"",
    "\"translate\"",
    "\"camera\"",
    "\"lights\"",
    "//",
    "\n//",
    "\n",
    "\\",
    "\\u0000",
    "\\ud800",
    "\u{feff}",
    "[0, 0, 0]",
    "[1e39, 0, 0]",
    "[0, 0, 0, 0]",
];

/// Contents a JSON string literal is replaced by: names that exist and that do not, paths
/// that lead elsewhere or nowhere, enum names in the wrong case, escapes.
const STRINGS: &[&str] = &[
    "",
    "nope",
    "mesh.obj",
    "mesh.mtl",
    "scene.json",
    "missing.obj",
    "../mesh.obj",
    "./mesh.obj",
    ".",
    "..",
    "mesh.obj/",
    "crease",
    "toon",
    "PHONG",
    "Phong",
    "spot",
    "point",
    "gold",
    "red",
    "m",
    "\\u0000",
    "\\n",
    "\\\"",
    "\\ud800",
    "é",
    "mesh.obj\\u0000",
    "aaaaaaaaaaaaaaaaaaaaaaaa",
];

/// Byte sequences that are not UTF-8: a lone continuation byte, a truncated sequence, an
/// overlong encoding, an encoded surrogate, a code point above U+10FFFF, and bytes that never
/// occur.
const INVALID_UTF8: &[&[u8]] = &[
    b"\x80",
    b"\xc3",
    b"\xe2\x82",
    b"\xc0\x80",
    b"\xed\xa0\x80",
    b"\xf4\x90\x80\x80",
    b"\xfe",
    b"\xff",
];

/// Which loader a case is for: the mutations pick their dictionaries by it.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Obj,
    Scene,
}

/// Byte ranges of the lines of `data`, each including its line break.
fn line_spans(data: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut start = 0;
    for (i, &b) in data.iter().enumerate() {
        if b == b'\n' {
            spans.push((start, i + 1));
            start = i + 1;
        }
    }
    if start < data.len() {
        spans.push((start, data.len()));
    }
    spans
}

/// Byte ranges of the number-like tokens of `data` (a digit, optionally preceded by a sign or
/// a dot, and everything number-ish after it).
fn number_spans(data: &[u8]) -> Vec<(usize, usize)> {
    let numberish = |b: u8| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'+' | b'-');
    let mut spans = Vec::new();
    let mut i = 0;
    while i < data.len() {
        let starts = data[i].is_ascii_digit()
            || (matches!(data[i], b'-' | b'+' | b'.')
                && data.get(i + 1).is_some_and(u8::is_ascii_digit));
        // Not inside a word ("m2.mtl", "map_Kd"): a number starts after a separator.
        let after_word = i > 0 && (data[i - 1].is_ascii_alphanumeric() || data[i - 1] == b'_');
        if starts && !after_word {
            let mut j = i + 1;
            while j < data.len() && numberish(data[j]) {
                j += 1;
            }
            spans.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    spans
}

/// Byte ranges of the contents of the JSON string literals of `data` (between the quotes).
fn string_spans(data: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut open = None;
    let mut i = 0;
    while i < data.len() {
        match (data[i], open) {
            (b'\\', Some(_)) => i += 1,
            (b'"', None) => open = Some(i + 1),
            (b'"', Some(start)) => {
                spans.push((start, i));
                open = None;
            }
            _ => {}
        }
        i += 1;
    }
    spans
}

/// Replaces a vertex or normal index of an OBJ face by one just or far out of range for the
/// elements defined before the face (or by 0, or by a valid one, so that a face that was
/// broken by an earlier mutation can become valid again).
fn mutate_face_index(data: &mut Vec<u8>, rng: &mut Rng) -> bool {
    let text = String::from_utf8_lossy(data).into_owned();
    let mut vertices = 0i64;
    let mut normals = 0i64;
    // (line start, line text, vertices and normals defined before it)
    let mut faces = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => vertices += 1,
            Some("vn") => normals += 1,
            Some("f") => faces.push((offset, line.to_string(), vertices, normals)),
            _ => {}
        }
        offset += line.len();
    }
    if faces.is_empty() || text.len() != data.len() {
        // Nothing to do, or the lossy decoding moved the offsets.
        return false;
    }
    let (start, line, vertices, normals) = rng.pick(&faces).clone();
    // The words after the `f`, with their byte offsets in the line.
    let mut corners: Vec<(usize, &str)> = Vec::new();
    let mut word_start = None;
    for (i, c) in line.char_indices().chain([(line.len(), ' ')]) {
        match (c.is_whitespace(), word_start) {
            (false, None) => word_start = Some(i),
            (true, Some(s)) => {
                corners.push((s, &line[s..i]));
                word_start = None;
            }
            _ => {}
        }
    }
    corners.remove(0); // the `f`
    if corners.is_empty() {
        return false;
    }
    let (corner_start, corner) = *rng.pick(&corners);
    let parts: Vec<&str> = corner.split('/').collect();
    // The vertex index, or the normal index when the corner has one.
    let part = if parts.len() == 3 && rng.percent(40) {
        2
    } else {
        0
    };
    let defined = if part == 2 { normals } else { vertices };
    let value = match rng.below(9) {
        0 => defined + 1,
        1 => -(defined + 1),
        2 => 0,
        3 => defined + 1000,
        4 => i64::MAX,
        5 => i64::MIN,
        6 => 1 << 32,
        7 => -1,
        _ => defined.max(1),
    };
    let mut new_parts: Vec<String> = parts.iter().map(|s| s.to_string()).collect();
    new_parts[part] = value.to_string();
    let replacement = new_parts.join("/");
    let at = start + corner_start;
    data.splice(at..at + corner.len(), replacement.into_bytes());
    true
}

/// Applies one random mutation to `data`; `other` is a second input to splice from.
fn mutate_once(data: &mut Vec<u8>, other: &[u8], kind: Kind, rng: &mut Rng) {
    let len = data.len();
    let at = |rng: &mut Rng| rng.below(len + 1);
    match rng.below(17) {
        // Flip one bit.
        0 if len > 0 => {
            let i = rng.below(len);
            data[i] ^= 1 << rng.below(8);
        }
        // Overwrite a byte with a random one.
        1 if len > 0 => {
            let i = rng.below(len);
            data[i] = rng.next() as u8;
        }
        // Insert a few random bytes.
        2 => {
            let i = at(rng);
            let n = 1 + rng.below(4);
            let bytes: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
            data.splice(i..i, bytes);
        }
        // Delete a short range.
        3 if len > 0 => {
            let i = rng.below(len);
            let n = (1 + rng.below(16)).min(len - i);
            data.drain(i..i + n);
        }
        // Truncate (a file cut off in transfer).
        4 => data.truncate(at(rng)),
        // Duplicate, swap or delete whole lines.
        5..=7 => {
            let lines = line_spans(data);
            if lines.is_empty() {
                return;
            }
            let (s, e) = *rng.pick(&lines);
            match rng.below(3) {
                0 => {
                    let copy = data[s..e].to_vec();
                    let (t, _) = *rng.pick(&lines);
                    data.splice(t..t, copy);
                }
                1 => {
                    let (s2, e2) = *rng.pick(&lines);
                    let (a, b) = if s < s2 {
                        ((s, e), (s2, e2))
                    } else {
                        ((s2, e2), (s, e))
                    };
                    if a.1 <= b.0 {
                        let first = data[a.0..a.1].to_vec();
                        let second = data[b.0..b.1].to_vec();
                        data.splice(b.0..b.1, first);
                        data.splice(a.0..a.1, second);
                    }
                }
                _ => {
                    data.drain(s..e);
                }
            }
        }
        // Replace a number by an extreme or malformed one.
        8..=10 => {
            let spans = number_spans(data);
            if spans.is_empty() {
                return;
            }
            let (s, e) = *rng.pick(&spans);
            data.splice(s..e, rng.pick(NUMBERS).bytes());
        }
        // OBJ: push a face index out of range.  Scenes: replace a string (a name, a path, a
        // keyword) by another.
        11 | 12 => match kind {
            Kind::Obj => {
                mutate_face_index(data, rng);
            }
            Kind::Scene => {
                let spans = string_spans(data);
                if spans.is_empty() {
                    return;
                }
                let (s, e) = *rng.pick(&spans);
                data.splice(s..e, rng.pick(STRINGS).bytes());
            }
        },
        // A NUL byte or a sequence that is not UTF-8.
        13 => {
            let i = at(rng);
            let bytes: &[u8] = if rng.percent(30) {
                b"\0"
            } else {
                INVALID_UTF8[rng.below(INVALID_UTF8.len())]
            };
            data.splice(i..i, bytes.iter().copied());
        }
        // A keyword or punctuation of the format.
        14 => {
            let i = at(rng);
            let word = match kind {
                Kind::Obj => rng.pick(OBJ_WORDS),
                Kind::Scene => rng.pick(JSON_WORDS),
            };
            data.splice(i..i, word.bytes());
        }
        // Splice: the start of this input with the end of the other, or a piece of the other
        // inserted into this one.
        15 => {
            let cut = at(rng);
            let from = rng.below(other.len() + 1);
            if rng.percent(50) {
                data.truncate(cut);
                data.extend_from_slice(&other[from..]);
            } else {
                let n = rng.below(other.len() - from + 1).min(512);
                data.splice(cut..cut, other[from..from + n].iter().copied());
            }
        }
        // Repeat a range a few times (long lines, many elements).
        _ if len > 0 => {
            let s = rng.below(len);
            let e = (s + 1 + rng.below(64)).min(len);
            let piece = data[s..e].to_vec();
            for _ in 0..1 + rng.below(8) {
                data.splice(e..e, piece.iter().copied());
            }
        }
        _ => {}
    }
    data.truncate(MAX_INPUT);
}

/// A mutant of `base`: one to four mutations, mostly of the loaded file, sometimes of a file
/// it refers to.
fn mutate(base: &Case, other: &Case, kind: Kind, rng: &mut Rng) -> Case {
    let mut case = base.clone();
    let n = 1 + rng.below(4);
    for _ in 0..n {
        let f = if rng.percent(85) {
            0
        } else {
            rng.below(case.files.len())
        };
        let splice_from = &other.files[f.min(other.files.len() - 1)].1;
        mutate_once(&mut case.files[f].1, splice_from, kind, rng);
    }
    case
}

// ------------------------------------------------------------------------------------------
// Running a load: worker thread, panic capture, time limit
// ------------------------------------------------------------------------------------------

/// What a load and the checks of its result came to.
#[derive(Debug)]
enum Verdict {
    /// Loaded, and the result is renderable.
    Loaded,
    /// Refused with a proper error.
    Refused,
    /// Broke a promise of the loader: the result is not renderable or the error is unusable.
    Violation(String),
}

/// A load's outcome as the worker sends it back.
struct Outcome {
    /// `Err`: the load panicked, with the panic message and, if asked for, the backtrace.
    verdict: Result<Verdict, String>,
    elapsed: Duration,
    /// Panics inside the load that the loader caught itself (tobj under its `catch_unwind`).
    caught_inside: usize,
}

type Job = Box<dyn FnOnce() -> Verdict + Send>;

thread_local! {
    /// Set on fuzz worker threads: their panics are recorded, not printed.
    static IN_WORKER: Cell<bool> = const { Cell::new(false) };
    /// The last panic on this thread (message with location, backtrace) and how many there
    /// were since the job started.
    static LAST_PANIC: RefCell<(Option<(String, Backtrace)>, usize)> = const { RefCell::new((None, 0)) };
}

/// Installs, once per process, a panic hook that records panics of the worker threads (a
/// mutant that panics a thousand times would otherwise flood the output, and the report wants
/// the backtrace) and hands every other panic, such as a failing assertion of a test, to the
/// default hook.
fn install_panic_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if IN_WORKER.get() {
                LAST_PANIC.with_borrow_mut(|(last, count)| {
                    *last = Some((info.to_string(), Backtrace::force_capture()));
                    *count += 1;
                });
            } else {
                previous(info);
            }
        }));
    });
}

/// A thread that runs loads one at a time.  A separate thread lets the fuzzer give up on a
/// load that does not return: the fuzzer cannot stop it, but it can report it.
struct Worker {
    jobs: mpsc::Sender<(Job, bool)>,
    outcomes: mpsc::Receiver<Outcome>,
}

impl Worker {
    fn new(name: &str) -> Worker {
        install_panic_hook();
        let (jobs, job_rx) = mpsc::channel::<(Job, bool)>();
        let (outcome_tx, outcomes) = mpsc::channel();
        std::thread::Builder::new()
            .name(format!("fuzz-{name}"))
            .spawn(move || {
                IN_WORKER.set(true);
                for (job, want_backtrace) in job_rx {
                    LAST_PANIC.set((None, 0));
                    let start = Instant::now();
                    let result = std::panic::catch_unwind(AssertUnwindSafe(job));
                    let elapsed = start.elapsed();
                    let (last, count) = LAST_PANIC.take();
                    let outcome = match result {
                        Ok(verdict) => Outcome {
                            verdict: Ok(verdict),
                            elapsed,
                            caught_inside: count,
                        },
                        Err(_) => {
                            let (message, backtrace) = describe_panic(last);
                            let report = if want_backtrace {
                                format!("{message}\nbacktrace:\n{backtrace}")
                            } else {
                                message
                            };
                            Outcome {
                                verdict: Err(report),
                                elapsed,
                                caught_inside: count.saturating_sub(1),
                            }
                        }
                    };
                    if outcome_tx.send(outcome).is_err() {
                        break;
                    }
                }
            })
            .expect("spawn the fuzz worker");
        Worker { jobs, outcomes }
    }

    /// Runs `job`; `None` if it did not finish within [`TIME_LIMIT`].
    fn run(&self, job: Job, want_backtrace: bool) -> Option<Outcome> {
        self.jobs
            .send((job, want_backtrace))
            .expect("fuzz worker alive");
        match self.outcomes.recv_timeout(TIME_LIMIT) {
            Ok(outcome) => Some(outcome),
            Err(mpsc::RecvTimeoutError::Timeout) => None,
            Err(mpsc::RecvTimeoutError::Disconnected) => panic!("fuzz worker died"),
        }
    }
}

/// The message and the backtrace the hook recorded for the panic that ended a job.
fn describe_panic(recorded: Option<(String, Backtrace)>) -> (String, String) {
    match recorded {
        Some((message, backtrace)) => (message, backtrace.to_string()),
        // Cannot happen while the hook is installed, but the report should say something.
        None => ("a panic the hook did not record".into(), String::new()),
    }
}

// ------------------------------------------------------------------------------------------
// The loaders' contracts
// ------------------------------------------------------------------------------------------

/// Checks an error: `Error::Load` (both loaders report nothing else), a message that says
/// something, and a displayed form that names the file.  `path_ok` decides whether the file
/// the error is about is acceptable.
fn check_error(error: &Error, path_ok: impl Fn(&Path) -> bool) -> Verdict {
    let shown = error.to_string();
    match error {
        Error::Load { path, message } => {
            if message.trim().is_empty() {
                Verdict::Violation(format!("error with an empty message: {shown:?}"))
            } else if !path_ok(path) {
                Verdict::Violation(format!(
                    "error about an unexpected file {}: {shown}",
                    path.display()
                ))
            } else if !shown.contains(&path.display().to_string()) {
                Verdict::Violation(format!("error does not name the file: {shown}"))
            } else {
                Verdict::Refused
            }
        }
        other => Verdict::Violation(format!("not an Error::Load: {other:?}")),
    }
}

/// Checks what `load_obj` returned for `path`: every mesh valid (the loader promises it), its
/// material index in range, the materials usable in a scene (`Scene::validate` rejects
/// non-finite coefficients, and `Scene::from_obj` passes them on), warnings naming the file.
fn check_obj(path: &Path, result: fiatlux::Result<ObjModel>) -> Verdict {
    let model = match result {
        Ok(model) => model,
        Err(e) => return check_error(&e, |p| p == path),
    };
    if model.meshes.is_empty() {
        return Verdict::Violation("Ok without meshes".into());
    }
    for (i, (mesh, material)) in model.meshes.iter().enumerate() {
        if let Err(e) = mesh.validate() {
            return Verdict::Violation(format!("mesh {i} fails validate: {e}"));
        }
        if material.is_some_and(|m| m >= model.materials.len()) {
            return Verdict::Violation(format!(
                "mesh {i} uses material {material:?} of {}",
                model.materials.len()
            ));
        }
    }
    for m in &model.materials {
        let finite = m.ambient.is_finite()
            && m.diffuse.is_finite()
            && m.specular.is_finite()
            && m.shininess.is_finite()
            && m.shininess >= 0.0;
        if !finite {
            return Verdict::Violation(format!("material with unusable coefficients: {m:?}"));
        }
    }
    let prefix = format!("{}: ", path.display());
    if let Some(w) = model.warnings.iter().find(|w| !w.starts_with(&prefix)) {
        return Verdict::Violation(format!("warning does not name the file: {w:?}"));
    }
    Verdict::Loaded
}

/// Checks what `load_scene` returned for `path`: a scene that passes `Scene::validate`, or an
/// error about the scene file or about a file in its folder that it refers to (an OBJ file's
/// errors name the OBJ file).
fn check_scene(
    path: &Path,
    text: &[u8],
    result: fiatlux::Result<(fiatlux::scene::Scene, Vec<String>)>,
) -> Verdict {
    let (scene, warnings) = match result {
        Ok(loaded) => loaded,
        Err(e) => {
            let folder = path.parent().unwrap_or(Path::new(""));
            return check_error(&e, |p| {
                let named = p
                    .file_name()
                    .is_some_and(|f| contains(text, f.as_encoded_bytes()));
                p == path || p.starts_with(folder) || named
            });
        }
    };
    if let Err(e) = scene.validate() {
        return Verdict::Violation(format!("Ok, but the scene fails validate: {e}"));
    }
    if let Some(w) = warnings.iter().find(|w| w.trim().is_empty()) {
        return Verdict::Violation(format!("empty warning {w:?}"));
    }
    Verdict::Loaded
}

fn contains(haystack: &[u8], needle: &[u8]) -> bool {
    needle.is_empty() || haystack.windows(needle.len()).any(|w| w == needle)
}

/// How an OBJ mutant is loaded: mostly with the default options (what `load_obj` and scene
/// files without "normals" do), sometimes with normals recomputed, including crease angles
/// out of range and NaN, which `Mesh::compute_normals` documents as clamped.
fn obj_options(rng: &mut Rng) -> Option<LoadOptions> {
    let normals = match rng.below(12) {
        0 => NormalKind::Average,
        1 => NormalKind::AreaWeighted,
        2 => NormalKind::AngleWeighted,
        3 => NormalKind::Crease {
            degrees: *rng.pick(&[0.0, 30.0, 180.0, -10.0, 1e9, f32::NAN, f32::INFINITY]),
        },
        _ => return None,
    };
    Some(LoadOptions {
        normals: Some(normals),
    })
}

// ------------------------------------------------------------------------------------------
// Slow but valid inputs
// ------------------------------------------------------------------------------------------

/// Scenes whose generated meshes have more triangles than this in total are skipped by the
/// default run, see [`known_scene_failure`].
const TRIANGLE_BUDGET: u64 = 1_000_000;

/// This fuzzer once found (mutant 36824 of the default seed) that one edited number in a scene
/// file made the loader build a billion-vertex plane; the loader now refuses files asking for
/// more than `MAX_GENERATED_TRIANGLES` (see `regression_scene_*` below).  Below that limit a
/// mutant may still ask for millions of triangles, which is valid but takes seconds to build,
/// so the default run skips mutants whose meshes would exceed [`TRIANGLE_BUDGET`];
/// `FIATLUX_FUZZ_NO_SKIP=1` loads them anyway.
///
/// The estimate reads the JSON the way the loader does (whole-line `//` comments removed) and
/// uses the triangle counts that `procedural` documents; inputs it cannot parse are not
/// skipped (the loader rejects them).
fn known_scene_failure(text: &[u8]) -> bool {
    estimated_triangles(text).is_some_and(|n| n > TRIANGLE_BUDGET)
}

/// The number of triangles the procedural meshes of a scene file would have, if it parses.
fn estimated_triangles(text: &[u8]) -> Option<u64> {
    let text = std::str::from_utf8(text).ok()?;
    let stripped: Vec<&str> = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("//") {
                ""
            } else {
                l
            }
        })
        .collect();
    let value: serde_json::Value = serde_json::from_str(&stripped.join("\n")).ok()?;
    let mut total: u64 = 0;
    for object in value.get("objects")?.as_array()? {
        let Some(mesh) = object.get("mesh").and_then(|m| m.as_object()) else {
            continue;
        };
        for (kind, params) in mesh {
            // A u32 field with a value serde would not accept as u32 fails the load anyway.
            let count = |name: &str, default: u64| -> u64 {
                params
                    .get(name)
                    .map_or(Some(default), |v| v.as_u64())
                    .unwrap_or(0)
            };
            let clamp = |n: u64, lo: u64| n.clamp(lo, MAX_SEGMENTS as u64);
            total += match kind.as_str() {
                "sphere" => 2 * clamp(count("segments", 48), 3) * clamp(count("rings", 24), 2),
                "icosphere" => 20 << (2 * count("subdivisions", 3).min(MAX_SUBDIVISIONS as u64)),
                "plane" => 2 * clamp(count("segments", 1), 1).pow(2),
                "torus" => 2 * clamp(count("segments", 48), 3) * clamp(count("sides", 24), 3),
                _ => 0,
            };
        }
    }
    Some(total)
}

// ------------------------------------------------------------------------------------------
// The fuzz loop
// ------------------------------------------------------------------------------------------

fn env_number(name: &str) -> Option<u64> {
    let value = std::env::var(name).ok()?;
    let value = value.trim();
    let parsed = match value.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16),
        None => value.parse(),
    };
    Some(parsed.unwrap_or_else(|_| panic!("{name}={value:?} is not a number")))
}

fn tmp_root() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz_loaders")
}

/// `data` as a Rust byte-string literal, for pasting a failing input into a regression test.
/// Lines end in `\n\` + line break to keep the literal readable; since such a continuation
/// also swallows the next line's leading blanks, a space that starts a line is escaped.
fn byte_literal(data: &[u8]) -> String {
    let mut s = String::from("b\"");
    let mut line_start = false;
    for &b in data {
        match b {
            b'\n' => s.push_str("\\n\\\n"),
            b'\r' => s.push_str("\\r"),
            b'\t' => s.push_str("\\t"),
            b'"' => s.push_str("\\\""),
            b'\\' => s.push_str("\\\\"),
            b' ' if line_start => s.push_str("\\x20"),
            0x20..=0x7e => s.push(b as char),
            _ => {
                let _ = write!(s, "\\x{b:02x}");
            }
        }
        line_start = b == b'\n';
    }
    s.push('"');
    s
}

/// Writes the files of `case` into `dir`; returns the path of the one to load.
fn write_case(dir: &Path, case: &Case) -> PathBuf {
    std::fs::create_dir_all(dir).expect("create the fuzz input folder");
    for (name, data) in &case.files {
        std::fs::write(dir.join(name), data).expect("write a fuzz input");
    }
    dir.join(case.files[0].0)
}

/// Saves a failing input with its report and returns a description for the test's failure
/// message.
fn save_failure(loader: &str, label: &str, case: &Case, what: &str) -> String {
    let dir = tmp_root()
        .join("failures")
        .join(format!("{loader}-{label}"));
    let _ = std::fs::remove_dir_all(&dir);
    write_case(&dir, case);
    let mut report = format!("{loader} {label}: {what}\n");
    for (name, data) in &case.files {
        let _ = writeln!(report, "\n{name} = {}", byte_literal(data));
    }
    let _ = std::fs::write(dir.join("report.txt"), &report);
    format!("{report}\n(saved in {})", dir.display())
}

/// Prints one line without interleaving with the harness's own output.
fn say(line: &str) {
    use std::io::Write as _;
    let _ = std::io::stderr().write_all(format!("\n{line}\n").as_bytes());
}

/// Statistics of one fuzz run.
#[derive(Default)]
struct Stats {
    inputs: usize,
    ok: usize,
    errors: usize,
    panics: usize,
    violations: usize,
    skipped: usize,
    caught_inside: usize,
    slowest: Duration,
    failures: Vec<String>,
}

/// Loads one case on `worker` and checks the result: `label` names it in reports.  A load
/// that does not return within the time limit ends the process (see the comment inside).
fn run_case(
    worker: &Worker,
    kind: Kind,
    dir: &Path,
    case: &Case,
    options: Option<LoadOptions>,
    label: &str,
    stats: &mut Stats,
) {
    let loader = match kind {
        Kind::Obj => "obj",
        Kind::Scene => "scene",
    };
    let path = write_case(dir, case);
    let text = case.files[0].1.clone();
    let job: Job = match kind {
        Kind::Obj => Box::new(move || {
            let result = match options {
                None => load_obj(&path),
                Some(options) => load_obj_with(&path, &options),
            };
            check_obj(&path, result)
        }),
        Kind::Scene => Box::new(move || check_scene(&path, &text, load_scene(&path))),
    };
    let want_backtrace = stats.failures.len() < MAX_REPORTED;
    stats.inputs += 1;
    let Some(outcome) = worker.run(job, want_backtrace) else {
        // The load is still running and cannot be stopped from here; it may be allocating
        // without bound (that is how the known scene failure behaves), so rather than let the
        // other tests run beside it until the machine runs out of memory, report and end the
        // whole test process now.
        let report = save_failure(
            loader,
            label,
            case,
            &format!("HANG: the load did not finish within {TIME_LIMIT:?} (options {options:?})"),
        );
        say(&format!("fuzz: {loader}: {report}"));
        // The input is saved with the failure; the working copy is not needed any more.
        let _ = std::fs::remove_dir_all(dir);
        say("fuzz: ending the test process: a load that hangs cannot be stopped");
        std::process::exit(101);
    };
    stats.slowest = stats.slowest.max(outcome.elapsed);
    stats.caught_inside += outcome.caught_inside;
    let failure = match outcome.verdict {
        Ok(Verdict::Loaded) => {
            stats.ok += 1;
            None
        }
        Ok(Verdict::Refused) => {
            stats.errors += 1;
            None
        }
        Ok(Verdict::Violation(v)) => {
            stats.violations += 1;
            Some(format!("VIOLATION: {v}"))
        }
        Err(panic) => {
            stats.panics += 1;
            Some(format!("PANIC: {panic}"))
        }
    };
    let failure = failure
        .or_else(|| (outcome.elapsed > TIME_LIMIT).then(|| format!("SLOW: {:?}", outcome.elapsed)));
    if let Some(what) = failure {
        if stats.failures.len() < MAX_REPORTED {
            let what = format!("{what}\n(options {options:?})");
            stats
                .failures
                .push(save_failure(loader, label, case, &what));
        } else {
            stats.failures.push(String::new());
        }
    }
}

/// Fuzzes one loader: the corpus first (each input must load), then the mutants.
fn fuzz(kind: Kind) {
    let (loader, corpus) = match kind {
        Kind::Obj => ("obj", obj_corpus()),
        Kind::Scene => ("scene", scene_corpus()),
    };
    let iterations =
        env_number("FIATLUX_FUZZ_ITERATIONS").map_or(DEFAULT_ITERATIONS, |n| n as usize);
    let seed = env_number("FIATLUX_FUZZ_SEED").unwrap_or(DEFAULT_SEED);
    let no_skip = std::env::var_os("FIATLUX_FUZZ_NO_SKIP").is_some_and(|v| v != "0");
    // Each loader its own stream, so that changing one corpus does not change the other's
    // inputs.
    let mut rng = Rng(seed ^ (kind as u64 + 1).wrapping_mul(0xA076_1D64_78BD_642F));
    let dir = tmp_root().join(format!("{loader}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let worker = Worker::new(loader);
    let started = Instant::now();

    // A corpus input that does not load would make its mutants test only the error path.
    let mut corpus_stats = Stats::default();
    for (i, case) in corpus.iter().enumerate() {
        run_case(
            &worker,
            kind,
            &dir,
            case,
            None,
            &format!("corpus-{i}"),
            &mut corpus_stats,
        );
        assert!(
            corpus_stats.ok == i + 1,
            "{loader} corpus input {i} does not load cleanly:\n{}",
            corpus_stats.failures.join("\n")
        );
    }

    // Mutants that still load are mutated further: errors stop a loader early, so stacking
    // mutations on accepted inputs reaches the later stages (normals, materials, validation).
    let mut pool: Vec<Case> = corpus.clone();
    let mut stats = Stats::default();
    for i in 0..iterations {
        let base = if pool.len() > corpus.len() && rng.percent(30) {
            rng.pick(&pool[corpus.len()..]).clone()
        } else {
            rng.pick(&corpus).clone()
        };
        let other = rng.pick(&pool).clone();
        let case = mutate(&base, &other, kind, &mut rng);
        let options = match kind {
            Kind::Obj => obj_options(&mut rng),
            Kind::Scene => None,
        };
        if kind == Kind::Scene && !no_skip && known_scene_failure(&case.files[0].1) {
            stats.inputs += 1;
            stats.skipped += 1;
            continue;
        }
        let label = format!("seed{seed:x}-{i}");
        let ok_before = stats.ok;
        run_case(&worker, kind, &dir, &case, options, &label, &mut stats);
        if stats.ok > ok_before {
            if pool.len() < corpus.len() + 64 {
                pool.push(case);
            } else {
                let k = corpus.len() + rng.below(64);
                pool[k] = case;
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);

    let mut line = format!(
        "fuzz: {loader}: {} inputs, ok {}, errors {}, {} panics, slowest {} ms",
        stats.inputs,
        stats.ok,
        stats.errors,
        stats.panics,
        stats.slowest.as_millis()
    );
    if stats.violations > 0 {
        let _ = write!(line, ", {} contract violations", stats.violations);
    }
    if kind == Kind::Scene {
        let _ = write!(line, ", {} skipped as the known failure", stats.skipped);
    }
    if stats.caught_inside > 0 {
        let _ = write!(
            line,
            ", {} parser panics caught by the loader",
            stats.caught_inside
        );
    }
    let _ = write!(
        line,
        " (seed {seed:#x}, {:.1} s)",
        started.elapsed().as_secs_f64()
    );
    say(&line);

    let reported: Vec<&String> = stats.failures.iter().filter(|f| !f.is_empty()).collect();
    assert!(
        stats.failures.is_empty(),
        "{loader}: {} failing inputs, the first {}:\n\n{}",
        stats.failures.len(),
        reported.len(),
        reported
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n\n")
    );
}

#[test]
fn fuzz_obj_loader() {
    fuzz(Kind::Obj);
}

#[test]
fn fuzz_scene_loader() {
    fuzz(Kind::Scene);
}

// ------------------------------------------------------------------------------------------
// Regression cases
// ------------------------------------------------------------------------------------------

/// Loads one fixed input through the fuzz harness and fails on anything the fuzzer would
/// report.
fn regression(kind: Kind, label: &str, files: Vec<(&'static str, Vec<u8>)>) {
    let loader = match kind {
        Kind::Obj => "obj",
        Kind::Scene => "scene",
    };
    let dir = tmp_root().join(format!("{loader}-{label}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let worker = Worker::new(label);
    let mut stats = Stats::default();
    run_case(
        &worker,
        kind,
        &dir,
        &Case { files },
        None,
        label,
        &mut stats,
    );
    let _ = std::fs::remove_dir_all(&dir);
    assert!(stats.failures.is_empty(), "{}", stats.failures.join("\n\n"));
}

/// The known scene failure as the fuzzer found it (default seed, mutant 36824, run with
/// `FIATLUX_FUZZ_ITERATIONS=100000 FIATLUX_FUZZ_NO_SKIP=1`): the first hand-written scene with
/// the floor's `"segments": 3` replaced by 2147483648 (and an irrelevant intensity changed).
/// The count is clamped to 32768, and `procedural::plane` then builds 32769^2 = 1.07 billion
/// vertices and 2.1 billion triangles (about 50 GB); the load never finishes (the process
/// runs out of memory first).  The OBJ and MTL files beside it were not mutated.
const FOUND_PLANE_SEGMENTS: &[u8] = b"// every field of the format\n\
{\n\
\x20 \"camera\": { \"eye\": [0, 2, 6], \"target\": [0, 0.5, 0], \"up\": [0, 1, 0], \"fov_y_degrees\": 45, \"near\": 0.1, \"far\": 100 },\n\
\x20 \"ambient\": [0.2, 0.2, 0.25],\n\
\x20 \"background\": [0.1, 0.1, 0.1, 1],\n\
\x20 \"shading\": \"gouraud\",\n\
\x20 \"materials\": {\n\
\x20   \"red\":   { \"ambient\": [0.2, 0, 0], \"diffuse\": [0.8, 0.1, 0.1], \"specular\": [0.5, 0.5, 0.5], \"shininess\": 64, \"shading\": \"phong\", \"blinn\": true },\n\
\x20   \"flat\":  { \"diffuse\": [0.3, 0.8, 0.3], \"shading\": \"flat\", \"two_sided\": true },\n\
\x20   \"toon\":  { \"diffuse\": [0.3, 0.3, 0.9], \"shading\": \"toon\", \"toon_bands\": 3 },\n\
\x20   \"plain\": { }\n\
\x20 },\n\
\x20 \"lights\": [\n\
\x20   { \"type\": \"point\", \"position\": [3, 4, 5], \"intensity\": [1, 90, 1], \"attenuation\": [1, 0, 0.01] },\n\
\x20   { \"type\": \"point\", \"position\": [-3, 4, 5], \"intensity\": [0.5, 0.5, 0.5] },\n\
\x20   { \"type\": \"spot\", \"position\": [0, 5, 0], \"direction\": [0, -1, 0], \"cutoff_degrees\": 30, \"exponent\": 8, \"intensity\": [1, 0.9, 0.8], \"attenuation\": [1, 0.1, 0] },\n\
\x20   { \"type\": \"spot\", \"position\": [0, 5, 5], \"direction\": [0, -1, -1], \"cutoff_degrees\": 90, \"intensity\": [0.3, 0.3, 0.3] },\n\
\x20   { \"type\": \"directional\", \"direction\": [-1, -1, -1], \"intensity\": [0.2, 0.2, 0.2] }\n\
\x20 ],\n\
\x20 \"objects\": [\n\
\x20   { \"mesh\": { \"sphere\": { \"radius\": 1, \"segments\": 16, \"rings\": 8 } }, \"material\": \"red\", \"translate\": [-2, 0, 0] },\n\
\x20   { \"mesh\": { \"icosphere\": { \"radius\": 0.5, \"subdivisions\": 2 } }, \"material\": \"toon\", \"normals\": \"average\" },\n\
\x20   { \"mesh\": { \"cube\": { \"size\": 1 } }, \"material\": \"flat\", \"normals\": { \"crease\": 30 }, \"rotate_degrees\": [10, 20, 30], \"scale\": 0.5 },\n\
\x20   { \"mesh\": { \"plane\": { \"width\": 10, \"depth\": 8, \"segments\": 2147483648 } }, \"material\": \"plain\", \"translate\": [0, -1, 0] },\n\
\x20   { \"mesh\": { \"torus\": { \"major\": 1, \"minor\": 0.25, \"segments\": 12, \"sides\": 6 } }, \"normals\": \"area\", \"translate\": [2, 0, 0] },\n\
\x20   { \"mesh\": { \"obj\": \"mesh.obj\" }, \"normals\": \"angle\", \"translate\": [0, 0, 2] },\n\
\x20   { \"mesh\": { \"obj\": \"mesh.obj\" } },\n\
\x20   { \"mesh\": { \"obj\": \"mesh.obj\" }, \"material\": \"red\", \"normals\": { \"crease\": 180 } }\n\
\x20 ]\n\
}\n\
";

#[test]
fn regression_scene_plane_segments_found_by_fuzzer() {
    regression(
        Kind::Scene,
        "regression-plane-found",
        vec![
            ("scene.json", FOUND_PLANE_SEGMENTS.to_vec()),
            ("mesh.obj", SCENE_OBJ.as_bytes().to_vec()),
            ("mesh.mtl", SCENE_MTL.as_bytes().to_vec()),
        ],
    );
}

/// The same failure reduced to one object: any `"segments"` of about 8000 or more makes the
/// plane take longer than the time limit, 32768 (or anything above, it is clamped) needs
/// ~50 GB.  A sphere with both `segments` and `rings` at 32768 or a torus with `segments` and
/// `sides` at 32768 does the same.
#[test]
fn regression_scene_plane_segments_minimal() {
    let scene = br#"{ "objects": [ { "mesh": { "plane": { "width": 1, "depth": 1, "segments": 32768 } } } ] }"#;
    regression(
        Kind::Scene,
        "regression-plane-minimal",
        vec![("scene.json", scene.to_vec())],
    );
}

/// The same root cause, bounded: `"subdivisions"` is clamped to 10, which is 20 * 4^10 = 21
/// million triangles; loading this scene takes about 8 s in the dev profile (1 GB), four times
/// the time limit.  Subdivisions 9 takes about 2 s.
#[test]
fn regression_scene_icosphere_subdivisions() {
    let scene =
        br#"{ "objects": [ { "mesh": { "icosphere": { "radius": 1, "subdivisions": 10 } } } ] }"#;
    regression(
        Kind::Scene,
        "regression-icosphere",
        vec![("scene.json", scene.to_vec())],
    );
}

/// The checks themselves: the mutations, the estimate of the known failure and the contract
/// checks must work, or a clean fuzz run means nothing.
#[test]
fn harness_self_check() {
    let mut rng = Rng(1);
    let corpus = obj_corpus();
    let mut changed = 0;
    for _ in 0..200 {
        let case = mutate(&corpus[1], &corpus[2], Kind::Obj, &mut rng);
        changed += usize::from(case.files[0].1 != corpus[1].files[0].1);
    }
    assert!(changed > 150, "only {changed} of 200 mutants differ");

    let mut data = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec();
    while !mutate_face_index(&mut data, &mut rng) {}
    assert_ne!(&data[..], b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_eq!(number_spans(b"v 1 -2.5e3 m2.mtl").len(), 2);
    assert_eq!(string_spans(br#"{"a": "b\"c"}"#), vec![(2, 3), (7, 11)]);

    assert!(!known_scene_failure(SCENES[0].as_bytes()));
    let big = r#"{ "objects": [ { "mesh": { "plane": { "width": 1, "depth": 1, "segments": 4294967295 } } } ] }"#;
    assert!(known_scene_failure(big.as_bytes()));
    let ico = "// comment\n{ \"objects\": [ { \"mesh\": { \"icosphere\": { \"radius\": 1, \"subdivisions\": 9 } } } ] }";
    assert!(known_scene_failure(ico.as_bytes()));

    // A missing file is an error naming it; a panic inside a job is caught and reported.
    let missing = tmp_root().join("no-such-file.obj");
    assert!(matches!(
        check_obj(&missing, load_obj(&missing)),
        Verdict::Refused
    ));
    let worker = Worker::new("self-check");
    let outcome = worker
        .run(Box::new(|| panic!("deliberate")), true)
        .expect("finishes");
    assert!(outcome
        .verdict
        .as_ref()
        .is_err_and(|e| e.contains("deliberate")));
    assert!(byte_literal(b"a\"\\\n\xff").starts_with("b\"a\\\"\\\\\\n"));

    // The regression input is the corpus scene with exactly the two edits the fuzzer made
    // (which also checks that `byte_literal`'s line continuations kept every blank).
    let edited = SCENES[0]
        .replace(r#""intensity": [1, 1, 1]"#, r#""intensity": [1, 90, 1]"#)
        .replace(r#""segments": 3 }"#, r#""segments": 2147483648 }"#);
    assert_eq!(std::str::from_utf8(FOUND_PLANE_SEGMENTS).unwrap(), edited);
    assert!(known_scene_failure(FOUND_PLANE_SEGMENTS));
}
