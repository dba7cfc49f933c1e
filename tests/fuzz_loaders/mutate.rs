//! Mutations: dictionaries of extreme values and format words, and the edits that turn a valid
//! input into a mutant.

use crate::{Case, Kind, MAX_INPUT};
use fiatlux::scene::procedural::SplitMix64;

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
    "map_Ka ",
    "map_Ks ",
    "map_Ns ",
    "bump ",
    "map_Bump ",
    "norm ",
    "map_Kn ",
    "map_d ",
    "-s ",
    "-o ",
    "-clamp ",
    "on ",
    "-bm ",
    "-blendu ",
    "-mm ",
    "-t ",
    "tex.png",
    "bad.png",
    "vt 0.5 0.5\n",
    "f 1/1 2/2 3/3\n",
    "f 1/-1 2/-2 3/-3\n",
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
    "\"diffuse_map\"",
    "\"normal_map\"",
    "\"bump_map\"",
    "\"file\"",
    "\"offset\"",
    "\"clamp\"",
    "\"strength\"",
    "\"texture_filter\"",
    "\"nearest\"",
    "\"tex.bmp\"",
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
pub fn number_spans(data: &[u8]) -> Vec<(usize, usize)> {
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
pub fn string_spans(data: &[u8]) -> Vec<(usize, usize)> {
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
pub fn mutate_face_index(data: &mut Vec<u8>, rng: &mut SplitMix64) -> bool {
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
    let part = if parts.len() == 3 && rng.below(100) < 40 {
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
fn mutate_once(data: &mut Vec<u8>, other: &[u8], kind: Kind, rng: &mut SplitMix64) {
    let len = data.len();
    let at = |rng: &mut SplitMix64| rng.below(len + 1);
    match rng.below(17) {
        // Flip one bit.
        0 if len > 0 => {
            let i = rng.below(len);
            data[i] ^= 1 << rng.below(8);
        }
        // Overwrite a byte with a random one.
        1 if len > 0 => {
            let i = rng.below(len);
            data[i] = rng.next_u64() as u8;
        }
        // Insert a few random bytes.
        2 => {
            let i = at(rng);
            let n = 1 + rng.below(4);
            let bytes: Vec<u8> = (0..n).map(|_| rng.next_u64() as u8).collect();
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
            Kind::Scene | Kind::Gltf => {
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
            let bytes: &[u8] = if rng.below(100) < 30 {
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
                Kind::Scene | Kind::Gltf => rng.pick(JSON_WORDS),
            };
            data.splice(i..i, word.bytes());
        }
        // Splice: the start of this input with the end of the other, or a piece of the other
        // inserted into this one.
        15 => {
            let cut = at(rng);
            let from = rng.below(other.len() + 1);
            if rng.below(100) < 50 {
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
pub fn mutant(base: &Case, other: &Case, kind: Kind, rng: &mut SplitMix64) -> Case {
    let mut case = base.clone();
    let n = 1 + rng.below(4);
    for _ in 0..n {
        let f = if rng.below(100) < 85 {
            0
        } else {
            rng.below(case.files.len())
        };
        let splice_from = &other.files[f.min(other.files.len() - 1)].1;
        mutate_once(&mut case.files[f].1, splice_from, kind, rng);
    }
    case
}
