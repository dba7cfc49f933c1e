//! The scene description loader (`scene::file::load_scene`): its corpus, its contract, the
//! slow but valid inputs the default run skips, and the regression cases the fuzzer found.

use crate::worker::Verdict;
use crate::{check_error, fuzz, regression, Case, Kind};
use fiatlux::scene::procedural::{MAX_SEGMENTS, MAX_SUBDIVISIONS};
use std::path::Path;

/// The OBJ file the scene corpus loads: two objects, one of them with a material.
const SCENE_OBJ: &str = "mtllib mesh.mtl\no fold\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 1 1\n\
                         usemtl gold\nf 1//1 2//1 3//1\nf 2//1 1//1 4//1\no quad\nv 2 0 0\n\
                         v 3 0 0\nv 3 1 0\nv 2 1 0\nf -4 -3 -2 -1\n";
const SCENE_MTL: &str = "newmtl gold\nKa 0.2 0.15 0\nKd 0.8 0.6 0.1\nKs 1 0.9 0.5\nNs 80\n";

/// Hand-written scenes that together use every mesh kind, light kind, normals option and
/// material field of the format, next to the lecture scenes of the repository.
pub const SCENES: [&str; 5] = [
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
    // Texture maps in both forms, a missing and an undecodable image, a mesh without texture
    // coordinates under a textured material, a filter, and anti-aliasing.
    r#"{
  "texture_filter": "anisotropic",
  "samples": 4,
  "sample_shading": true,
  "materials": {
    "tex": { "diffuse_map": "tex.bmp", "normal_map": { "file": "tex.bmp", "scale": [2, 2], "offset": [0.5, 0], "clamp": true }, "bump_map": { "file": "missing.png", "strength": 2 }, "specular_map": "mesh.mtl" }
  },
  "objects": [
    { "mesh": { "plane": { "width": 2, "depth": 2 } }, "material": "tex" },
    { "mesh": { "icosphere": { "radius": 0.3, "subdivisions": 1 } }, "material": "tex", "translate": [1, 1, 1] },
    { "mesh": { "obj": "mesh.obj" }, "material": "tex" }
  ]
}"#,
];

/// A small odd-sized BMP for the scene corpus's texture maps (mutants corrupt it too).
fn texture_bmp() -> Vec<u8> {
    let img = image::RgbImage::from_fn(3, 5, |x, y| image::Rgb([x as u8 * 80, y as u8 * 50, 200]));
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Bmp)
        .expect("encode the corpus texture");
    bytes.into_inner()
}

/// The scene corpus: the repository's lecture scenes and the hand-written ones, each with the
/// OBJ and MTL file the hand-written ones refer to.
pub fn corpus() -> Vec<Case> {
    // Compiled in, so the test needs no path to the repository at run time.
    let lecture: [&[u8]; 3] = [
        include_bytes!("../../scenes/lecture-ambient.json"),
        include_bytes!("../../scenes/lecture-diffuse.json"),
        include_bytes!("../../scenes/lecture-specular.json"),
    ];
    lecture
        .into_iter()
        .chain(SCENES.iter().map(|s| s.as_bytes()))
        .map(|scene| Case {
            files: vec![
                ("scene.json", scene.to_vec()),
                ("mesh.obj", SCENE_OBJ.as_bytes().to_vec()),
                ("mesh.mtl", SCENE_MTL.as_bytes().to_vec()),
                ("tex.bmp", texture_bmp()),
            ],
        })
        .collect()
}

/// Checks what `load_scene` returned for `path`: a scene that passes `Scene::validate`, or an
/// error about the scene file or about a file in its folder that it refers to (an OBJ file's
/// errors name the OBJ file).
pub fn check(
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
pub fn known_scene_failure(text: &[u8]) -> bool {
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

#[test]
fn fuzz_scene_loader() {
    fuzz(Kind::Scene);
}

// ------------------------------------------------------------------------------------------
// Regression cases
// ------------------------------------------------------------------------------------------

/// The known scene failure as the fuzzer found it (default seed, mutant 36824, run with
/// `FIATLUX_FUZZ_ITERATIONS=100000 FIATLUX_FUZZ_NO_SKIP=1`): the first hand-written scene with
/// the floor's `"segments": 3` replaced by 2147483648 (and an irrelevant intensity changed).
/// The count is clamped to 32768, and `procedural::plane` then builds 32769^2 = 1.07 billion
/// vertices and 2.1 billion triangles (about 50 GB); the load never finishes (the process
/// runs out of memory first).  The OBJ and MTL files beside it were not mutated.
pub const FOUND_PLANE_SEGMENTS: &[u8] = b"// every field of the format\n\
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
