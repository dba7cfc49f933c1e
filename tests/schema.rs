//! The JSON Schema of scene files (docs/scene.schema.json): it is the one the loader's serde
//! types generate, every scene in `scenes/` validates against it, and it accepts and rejects
//! what the loader does where the two can be compared (unknown keys, types, fixed sets).
//!
//! Needs the feature `schema`: `cargo test --features compile-shaders,schema --test schema`.
//! After a change to the format, `FIATLUX_BLESS=1` with the same command rewrites the committed
//! schema.
#![cfg(feature = "schema")]

use fiatlux::scene::file::{load_scene, schema, strip_comments};
use serde_json::Value;
use std::path::{Path, PathBuf};

const COMMITTED: &str = "docs/scene.schema.json";

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The committed schema, parsed.
fn committed() -> Value {
    let path = repo().join(COMMITTED);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (write it with FIATLUX_BLESS=1)", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn validator() -> jsonschema::Validator {
    jsonschema::validator_for(&committed()).expect("the committed schema is a valid JSON Schema")
}

/// The schema's complaints about a scene file's text (comment lines removed, as the loader does).
fn schema_errors(validator: &jsonschema::Validator, text: &str) -> Vec<String> {
    let instance: Value = serde_json::from_str(&strip_comments(text)).expect("JSON");
    validator
        .iter_errors(&instance)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect()
}

#[test]
fn committed_schema_is_the_generated_one() {
    let generated = schema();
    if std::env::var_os("FIATLUX_BLESS").is_some_and(|v| v == "1") {
        let text = serde_json::to_string_pretty(&generated).unwrap() + "\n";
        std::fs::write(repo().join(COMMITTED), text).unwrap();
        eprintln!("wrote {COMMITTED}");
        return;
    }
    assert!(
        committed() == generated,
        "{COMMITTED} is not the schema that the scene-file types generate: rewrite it with \
         `FIATLUX_BLESS=1 cargo test --features compile-shaders,schema --test schema`, review \
         the difference and commit it"
    );
}

#[test]
fn every_scene_in_scenes_validates_and_loads() {
    let validator = validator();
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(repo().join("scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 5, "the scenes are missing: {scenes:?}");
    for path in &scenes {
        let text = std::fs::read_to_string(path).unwrap();
        let errors = schema_errors(&validator, &text);
        assert!(errors.is_empty(), "{}: {errors:#?}", path.display());
        if let Err(e) = load_scene(path) {
            panic!("{} validates but does not load: {e}", path.display());
        }
    }
}

/// Every JSON object the format has is closed, in the loader (serde's `deny_unknown_fields`
/// on each type) and so in the schema: a misspelt key is an error, never a silent default.
#[test]
fn every_object_of_the_schema_rejects_unknown_keys() {
    fn walk(v: &Value, at: &str, objects: &mut usize, open: &mut Vec<String>) {
        match v {
            Value::Object(map) => {
                if map.get("properties").is_some_and(Value::is_object) {
                    *objects += 1;
                    if map.get("additionalProperties") != Some(&Value::Bool(false)) {
                        open.push(at.to_string());
                    }
                }
                for (k, child) in map {
                    walk(child, &format!("{at}/{k}"), objects, open);
                }
            }
            Value::Array(list) => {
                for (i, child) in list.iter().enumerate() {
                    walk(child, &format!("{at}/{i}"), objects, open);
                }
            }
            _ => {}
        }
    }
    let (mut objects, mut open) = (0, Vec::new());
    walk(&committed(), "#", &mut objects, &mut open);
    // The scene, camera, wireframe, shadow, material, map options, three lights, six meshes,
    // object, instance and the crease.
    assert!(objects >= 19, "only {objects} objects with properties");
    assert!(
        open.is_empty(),
        "objects that accept unknown keys: {open:#?}"
    );
}

/// The loader and the schema give the same verdict on files that differ from a valid one by
/// one key or value.
#[test]
fn the_loader_and_the_schema_agree() {
    let cube = r#"{ "mesh": { "cube": { "size": 1 } } }"#;
    let with = |fields: &str| format!(r#"{{ {fields}, "objects": [ {cube} ] }}"#);
    let object = |fields: &str| {
        format!(r#"{{ "objects": [ {{ "mesh": {{ "cube": {{ "size": 1 }} }}, {fields} }} ] }}"#)
    };
    let mesh = |mesh: &str| format!(r#"{{ "objects": [ {{ "mesh": {mesh} }} ] }}"#);
    let cases: Vec<(String, bool)> = vec![
        (format!(r#"{{ "objects": [ {cube} ] }}"#), true),
        (
            r#"{
  // A comment line, as the loader allows.
  "cameras": [ { "eye": [0, 1, 5] }, { "eye": [5, 1, 0], "fov_y_degrees": 30 } ],
  "ambient": [0.1, 0.1, 0.1], "background": [0, 0, 0, 1],
  "samples": 4, "sample_shading": false, "shading": "gouraud", "texture_filter": "anisotropic",
  "wireframe": { "width": 1.5, "color": [1, 1, 1], "alone": false },
  "shadow": { "map_size": 512, "pcf": 3, "bias": 1, "normal_offset": 1 },
  "materials": {
    "m": { "diffuse": [1, 0, 0], "shininess": 8, "two_sided": true, "shading": "toon", "toon_bands": 3,
           "blinn": true, "diffuse_map": "missing.png",
           "bump_map": { "file": "missing.png", "scale": [2, 2], "offset": [0, 0], "clamp": true, "strength": 0.5 } }
  },
  "lights": [
    { "type": "point", "position": [0, 3, 0], "attenuation": [1, 0, 0.1], "shadows": true },
    { "type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0], "cutoff_degrees": 30, "exponent": 2 },
    { "type": "directional", "direction": [0, -1, 0], "intensity": [0.5, 0.5, 0.5] }
  ],
  "objects": [
    { "mesh": { "sphere": { "radius": 1, "segments": 8, "rings": 4 } }, "material": "m", "normals": { "crease": 30 } },
    { "mesh": { "icosphere": { "radius": 1, "subdivisions": 1 } }, "normals": "area" },
    { "mesh": { "plane": { "width": 2, "depth": 2, "segments": 2 } }, "translate": [0, -1, 0] },
    { "mesh": { "torus": { "major": 1, "minor": 0.25, "segments": 8, "sides": 4 } },
      "instances": [ {}, { "translate": [2, 0, 0], "rotate_degrees": [0, 90, 0], "scale": 0.5, "material": "m" } ] }
  ]
}"#
            .to_string(),
            true,
        ),
        (with(r#""shading": "wireframe""#), true),
        (with(r#""samples": null"#), true),
        // Unknown keys, one object of the format after the other.
        (with(r#""objectz": []"#), false),
        (with(r#""camera": { "eye": [0, 0, 5], "fov": 40 }"#), false),
        (with(r#""cameras": [ { "aim": [0, 0, 0] } ]"#), false),
        (with(r#""wireframe": { "colour": [1, 1, 1] }"#), false),
        (with(r#""shadow": { "size": 512 }"#), false),
        (with(r#""materials": { "m": { "colour": [1, 0, 0] } }"#), false),
        (with(r#""materials": { "m": { "diffuse_map": { "file": "t.png", "wrap": true } } }"#), false),
        (with(r#""lights": [ { "type": "point", "position": [0, 1, 0], "radius": 1 } ]"#), false),
        (with(r#""lights": [ { "type": "directional", "direction": [0, -1, 0], "position": [0, 1, 0] } ]"#), false),
        (object(r#""spin": 1"#), false),
        (object(r#""instances": [ { "spin": 1 } ]"#), false),
        (mesh(r#"{ "sphere": { "radius": 1, "slices": 8 } }"#), false),
        (mesh(r#"{ "cube": { "size": 1 }, "sphere": { "radius": 1 } }"#), false),
        (object(r#""normals": { "crease": 30, "sharp": true }"#), false),
        // Unknown names and kinds.
        (with(r#""lights": [ { "type": "area", "position": [0, 1, 0] } ]"#), false),
        (mesh(r#"{ "cone": { "radius": 1 } }"#), false),
        (with(r#""shading": "smooth""#), false),
        (object(r#""normals": "smooth""#), false),
        (with(r#""texture_filter": "cubic""#), false),
        // Types, lengths and ranges.
        (with(r#""ambient": [1, 1]"#), false),
        (with(r#""background": "black""#), false),
        (with(r#""samples": 3"#), false),
        (with(r#""samples": -1"#), false),
        (with(r#""sample_shading": 1"#), false),
        (object(r#""scale": "2""#), false),
        (object(r#""normals": { "crease": 200 }"#), false),
        (mesh(r#"{ "sphere": {} }"#), false),
        (mesh(r#"{ "obj": 3 }"#), false),
        (with(r#""lights": [ { "type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0] } ]"#), false),
        (r#"{ "camera": {} }"#.to_string(), false),
        (with(r#""camera": {}, "cameras": [ {} ]"#), false),
    ];
    let validator = validator();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("schema");
    std::fs::create_dir_all(&dir).unwrap();
    let mut disagreements = Vec::new();
    for (i, (text, valid)) in cases.iter().enumerate() {
        let path = dir.join(format!("case{i}.json"));
        std::fs::write(&path, text).unwrap();
        let errors = schema_errors(&validator, text);
        let loaded = load_scene(&path);
        if errors.is_empty() != *valid || loaded.is_ok() != *valid {
            disagreements.push(format!(
                "case {i} (expected {}): schema {errors:?}, loader {:?}\n{text}",
                if *valid { "valid" } else { "invalid" },
                loaded.map(|_| "loads").map_err(|e| e.to_string())
            ));
        }
    }
    assert!(disagreements.is_empty(), "{}", disagreements.join("\n\n"));
}
