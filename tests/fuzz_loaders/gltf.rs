//! The glTF 2.0 loader (`Scene::from_gltf`): its corpus and its contract.  Beyond the other
//! loaders' contract, a panic that the loader had to catch itself (its last resort, reported
//! as "the glTF parser failed") counts as a failure: its own checks must stop every hostile
//! input before the parser's readers see it.

use crate::obj::texture_png;
use crate::worker::Verdict;
use crate::{check_error, fuzz, Case, Kind};
use fiatlux::scene::gltf::GltfOptions;
use fiatlux::scene::Scene;
use std::path::Path;

/// A quad's binary data: four positions, four normals, four texture coordinates, six u16
/// indices (128 + 12 = 140 bytes).
fn quad_bin() -> Vec<u8> {
    let positions: [[f32; 3]; 4] = [
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    let normals = [[0.0f32, 0.0, 1.0]; 4];
    let uvs: [[f32; 2]; 4] = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    let mut bin: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    bin.extend(normals.iter().flatten().flat_map(|v| v.to_le_bytes()));
    bin.extend(uvs.iter().flatten().flat_map(|v| v.to_le_bytes()));
    for i in [0u16, 1, 2, 0, 2, 3] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    bin
}

/// The document reading [`quad_bin`] from `uri` (`None`: the binary chunk), with every part
/// the loader reads: a node hierarchy with TRS and a matrix, a textured material with a
/// sampler and a texture transform, a camera, a light, a strip primitive.
fn quad_json(uri: Option<&str>, image: &str) -> String {
    let buffer = match uri {
        Some(u) => format!(r#"{{ "byteLength": 140, "uri": "{u}" }}"#),
        None => r#"{ "byteLength": 140 }"#.to_string(),
    };
    format!(
        r#"{{
  "asset": {{ "version": "2.0" }},
  "extensionsUsed": ["KHR_lights_punctual", "KHR_texture_transform"],
  "extensions": {{ "KHR_lights_punctual": {{ "lights": [
    {{ "type": "spot", "color": [1, 0.9, 0.8], "intensity": 20, "spot": {{ "innerConeAngle": 0.2, "outerConeAngle": 0.6 }} }},
    {{ "type": "point", "intensity": 5, "range": 10 }} ] }} }},
  "scene": 0,
  "scenes": [ {{ "nodes": [0, 3, 4] }} ],
  "nodes": [
    {{ "children": [1, 2], "translation": [0, 0, -1], "rotation": [0, 0.3826834, 0, 0.9238795], "scale": [1, 2, 1] }},
    {{ "mesh": 0 }},
    {{ "mesh": 0, "matrix": [-1,0,0,0, 0,1,0,0, 0,0,1,0, 3,0,0,1] }},
    {{ "camera": 0, "translation": [0, 0, 6] }},
    {{ "translation": [0, 3, 3], "extensions": {{ "KHR_lights_punctual": {{ "light": 0 }} }}, "children": [5] }},
    {{ "extensions": {{ "KHR_lights_punctual": {{ "light": 1 }} }} }}
  ],
  "cameras": [ {{ "type": "perspective", "perspective": {{ "yfov": 0.8, "znear": 0.1 }} }} ],
  "meshes": [ {{ "primitives": [
    {{ "attributes": {{ "POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2 }}, "indices": 3, "material": 0 }},
    {{ "attributes": {{ "POSITION": 0 }}, "mode": 5 }} ] }} ],
  "materials": [ {{ "pbrMetallicRoughness": {{ "baseColorFactor": [0.8, 0.5, 0.3, 1],
      "baseColorTexture": {{ "index": 0, "extensions": {{ "KHR_texture_transform": {{ "offset": [0.1, 0.2], "scale": [2, 2] }} }} }},
      "metallicFactor": 0.3, "roughnessFactor": 0.6 }}, "doubleSided": true, "emissiveFactor": [0.1, 0, 0] }} ],
  "textures": [ {{ "source": 0, "sampler": 0 }} ],
  "samplers": [ {{ "wrapS": 33071, "wrapT": 10497 }} ],
  "images": [ {{ "uri": "{image}" }} ],
  "buffers": [ {buffer} ],
  "bufferViews": [
    {{ "buffer": 0, "byteOffset": 0, "byteLength": 48 }},
    {{ "buffer": 0, "byteOffset": 48, "byteLength": 48 }},
    {{ "buffer": 0, "byteOffset": 96, "byteLength": 32 }},
    {{ "buffer": 0, "byteOffset": 128, "byteLength": 12 }}
  ],
  "accessors": [
    {{ "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0] }},
    {{ "bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3" }},
    {{ "bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2" }},
    {{ "bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR" }}
  ]
}}"#
    )
}

/// Standard base64 with padding, for data URIs.
fn base64(data: &[u8]) -> String {
    const DIGITS: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in data.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = u32::from_be_bytes([0, b[0], b[1], b[2]]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(DIGITS[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The corpus: the quad with its buffer as a data URI, as a file beside it, and in a binary
/// container; each with its texture as a file.
pub fn corpus() -> Vec<Case> {
    let bin = quad_bin();
    let data_uri = format!("data:application/octet-stream;base64,{}", base64(&bin));
    vec![
        Case {
            files: vec![
                (
                    "quad.gltf",
                    quad_json(Some(&data_uri), "tex.png").into_bytes(),
                ),
                ("tex.png", texture_png()),
            ],
        },
        Case {
            files: vec![
                (
                    "quad.gltf",
                    quad_json(Some("quad.bin"), "tex.png").into_bytes(),
                ),
                ("quad.bin", bin.clone()),
                ("tex.png", texture_png()),
            ],
        },
        Case {
            files: vec![
                (
                    "quad.glb",
                    crate::common::glb(quad_json(None, "tex.png").as_bytes(), &bin),
                ),
                ("tex.png", texture_png()),
            ],
        },
    ]
}

/// The contract: a scene that validates, or an error naming the file that is not a caught
/// parser panic.
pub fn check(path: &Path) -> Verdict {
    match Scene::from_gltf(path, 1.5, &GltfOptions::default(), None) {
        Ok((scene, warnings, _)) => {
            if let Err(e) = scene.validate() {
                return Verdict::Violation(format!("Ok, but the scene fails validate: {e}"));
            }
            if let Some(w) = warnings.iter().find(|w| w.trim().is_empty()) {
                return Verdict::Violation(format!("empty warning {w:?}"));
            }
            Verdict::Loaded
        }
        Err(e) if e.to_string().contains("parser failed") => Verdict::Violation(format!(
            "the loader's checks let through an input the glTF parser panicked on: {e}"
        )),
        Err(e) => {
            let folder = path.parent().unwrap_or(Path::new(""));
            check_error(&e, |p| p == path || p.starts_with(folder))
        }
    }
}

#[test]
fn fuzz_gltf_loader() {
    fuzz(Kind::Gltf);
}
