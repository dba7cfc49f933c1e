//! glTF 2.0 input: the Khronos sample models in ../shared/meshes/gltf (skipped with a message
//! when absent) on both renderers, their .gltf, .glb and embedded variants against each other,
//! and generated files, well-formed and hostile, that check the loader's rules and its errors.

mod common;

use fiatlux::scene::gltf::{load_gltf, GltfOptions, GltfProjection};
use fiatlux::scene::{Light, Scene};
use glam::Vec3;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The sample model `name`'s file in layout `variant` (`glTF`, `glTF-Binary`, `glTF-Embedded`).
fn sample(name: &str, variant: &str) -> Option<PathBuf> {
    let dir = common::shared_mesh(&format!("gltf/{name}/{variant}"))?;
    let ext = if variant == "glTF-Binary" {
        "glb"
    } else {
        "gltf"
    };
    let file = std::fs::read_dir(&dir)
        .ok()?
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|e| e == ext))?;
    Some(file)
}

/// Loads `path` as a framed scene at `w` x `h`, printing its warnings.
fn scene_of(path: &Path, w: u32, h: u32) -> Scene {
    let (scene, warnings, _) =
        Scene::from_gltf(path, w as f32 / h as f32, &GltfOptions::default(), None)
            .unwrap_or_else(|e| panic!("{e}"));
    for warning in warnings {
        eprintln!("{}: warning: {warning}", path.display());
    }
    scene
}

/// Renders sample model `name` (its `glTF` layout) on both renderers and checks they agree.
fn check_sample(name: &str) {
    let Some(path) = sample(name, "glTF") else {
        return;
    };
    let scene = scene_of(&path, 320, 240);
    common::check(&format!("gltf_{name}"), &scene, 320, 240);
}

/// One differential test per sample model.
macro_rules! sample_tests {
    ($($test:ident: $name:literal;)*) => {
        $(
            #[test]
            fn $test() {
                check_sample($name);
            }
        )*
    };
}

sample_tests! {
    box_model: "Box";
    box_textured: "BoxTextured";
    box_vertex_colors: "BoxVertexColors";
    duck: "Duck";
    avocado: "Avocado";
    triangle_without_indices: "TriangleWithoutIndices";
    simple_meshes: "SimpleMeshes";
    cameras: "Cameras";
    orientation_test: "OrientationTest";
    cesium_milk_truck: "CesiumMilkTruck";
    metal_rough_spheres: "MetalRoughSpheresNoTextures";
    alpha_blend_mode_test: "AlphaBlendModeTest";
    texture_settings_test: "TextureSettingsTest";
    texture_coordinate_test: "TextureCoordinateTest";
    texture_transform_test: "TextureTransformTest";
    normal_tangent_test: "NormalTangentTest";
    normal_tangent_mirror_test: "NormalTangentMirrorTest";
    lights_punctual_lamp: "LightsPunctualLamp";
}

#[test]
fn binary_text_and_embedded_variants_give_one_image() {
    let mut differ = Vec::new();
    for name in [
        "Box",
        "BoxTextured",
        "Duck",
        "OrientationTest",
        "CesiumMilkTruck",
        "TextureCoordinateTest",
        "NormalTangentTest",
        "SimpleMeshes",
        "Cameras",
        "MetalRoughSpheresNoTextures",
    ] {
        let Some(text) = sample(name, "glTF") else {
            continue;
        };
        let want = fiatlux::reference::render(&scene_of(&text, 160, 120), 160, 120).unwrap();
        let mut compared = 0;
        for variant in ["glTF-Binary", "glTF-Embedded"] {
            let Some(path) = sample(name, variant) else {
                continue;
            };
            // Box.glb comes from an older revision whose material says "metallicFactor": 0,
            // which the .gltf leaves at the default of 1: the files differ, not the loader.
            if name == "Box" && variant == "glTF-Binary" {
                continue;
            }
            let got = fiatlux::reference::render(&scene_of(&path, 160, 120), 160, 120).unwrap();
            if got.color != want.color || got.triangle != want.triangle {
                differ.push(format!("{name} {variant}"));
            }
            compared += 1;
        }
        assert!(compared > 0, "{name} has no second variant here");
        eprintln!("{name}: {compared} other variant(s) compared");
    }
    assert!(
        differ.is_empty(),
        "render another image than glTF: {differ:?}"
    );
}

#[test]
fn a_mesh_used_by_several_nodes_is_stored_once() {
    let Some(path) = sample("SimpleMeshes", "glTF") else {
        return;
    };
    let model = load_gltf(&path, &GltfOptions::default()).unwrap();
    assert_eq!(model.objects.len(), 2);
    assert!(Arc::ptr_eq(&model.objects[0].mesh, &model.objects[1].mesh));
    assert_ne!(model.objects[0].transform, model.objects[1].transform);

    // The truck's two wheel nodes share one mesh, deep in a four-level hierarchy.
    let Some(path) = sample("CesiumMilkTruck", "glTF") else {
        return;
    };
    let model = load_gltf(&path, &GltfOptions::default()).unwrap();
    let scene = scene_of(&path, 64, 48);
    assert!(scene.distinct_meshes().count() < model.objects.len());
}

#[test]
fn lights_and_cameras_come_from_their_nodes() {
    if let Some(path) = sample("LightsPunctualLamp", "glTF") {
        let model = load_gltf(&path, &GltfOptions::default()).unwrap();
        assert_eq!(model.lights.len(), 5, "{:?}", model.lights);
        for light in &model.lights {
            let Light::Point {
                attenuation,
                intensity,
                ..
            } = light
            else {
                panic!("the lamp's lights are point lights: {light:?}");
            };
            assert_eq!(*attenuation, Vec3::new(0.0, 0.0, 1.0));
            assert!(intensity.max_element() > 0.0);
        }
    }
    let Some(path) = sample("Cameras", "glTF") else {
        return;
    };
    let model = load_gltf(&path, &GltfOptions::default()).unwrap();
    assert_eq!(model.cameras.len(), 2);
    assert!(matches!(
        model.cameras[0].projection,
        GltfProjection::Perspective { yfov, .. } if (yfov - 0.7).abs() < 1e-6
    ));
    assert!(matches!(
        model.cameras[1].projection,
        GltfProjection::Orthographic { xmag, ymag, .. } if xmag == 1.0 && ymag == 1.0
    ));
    let (scene, _, _) = Scene::from_gltf(&path, 1.0, &GltfOptions::default(), None).unwrap();
    assert_eq!(scene.camera.fov_y, 0.7);
    assert_eq!(scene.camera.eye, model.cameras[0].eye);
    // The orthographic camera: the plane seen with parallel rays, alike on both renderers.
    let (ortho, _, _) =
        Scene::from_gltf(&path, 4.0 / 3.0, &GltfOptions::default(), Some(1)).unwrap();
    assert_eq!(ortho.camera.ortho_half_height, Some(1.0));
    common::check("gltf_Cameras_orthographic", &ortho, 160, 120);
    let missing = Scene::from_gltf(&path, 1.0, &GltfOptions::default(), Some(7)).unwrap_err();
    assert!(
        missing.to_string().contains("camera 7 does not exist"),
        "{missing}"
    );
}

#[test]
fn a_required_extension_that_is_not_read_is_refused_in_one_line() {
    let Some(path) = common::shared_mesh("gltf/Duck/glTF-Draco/Duck.gltf") else {
        return;
    };
    let e = load_gltf(&path, &GltfOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("KHR_draco_mesh_compression") && !e.contains('\n'),
        "{e}"
    );
}

// ---- Generated files -------------------------------------------------------------------

/// A temporary folder of its own.
struct Dir(PathBuf);

impl Dir {
    fn new(name: &str) -> Dir {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
            .join("gltf")
            .join(name);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Dir(dir)
    }

    fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let path = self.0.join(name);
        std::fs::write(&path, bytes).unwrap();
        path
    }
}

/// The binary container of the document `json` and the chunk `bin`.
fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    common::glb(&serde_json::to_vec(json).unwrap(), bin)
}

/// A unit quad in the x-y plane facing +z (four vertices, six u16 indices), as the binary
/// chunk and the document that reads it (one node, one mesh, one material).
fn quad() -> (Value, Vec<u8>) {
    let positions: [[f32; 3]; 4] = [
        [-0.5, -0.5, 0.0],
        [0.5, -0.5, 0.0],
        [0.5, 0.5, 0.0],
        [-0.5, 0.5, 0.0],
    ];
    let mut bin: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    for i in [0u16, 1, 2, 0, 2, 3] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let json = json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [ { "nodes": [0] } ],
        "nodes": [ { "mesh": 0 } ],
        "meshes": [ { "primitives": [ { "attributes": { "POSITION": 0 }, "indices": 1, "material": 0 } ] } ],
        "materials": [ { "pbrMetallicRoughness": { "baseColorFactor": [0.8, 0.3, 0.2, 1.0], "metallicFactor": 0.0 } } ],
        "buffers": [ { "byteLength": 60 } ],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 48, "byteLength": 12 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
              "min": [-0.5, -0.5, 0.0], "max": [0.5, 0.5, 0.0] },
            { "bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR" }
        ]
    });
    (json, bin)
}

/// Loads `json` + `bin` written as a .glb under `dir`.
fn load_glb(
    dir: &Dir,
    name: &str,
    json: &Value,
    bin: &[u8],
) -> fiatlux::Result<fiatlux::scene::gltf::GltfModel> {
    let path = dir.write(&format!("{name}.glb"), &glb(json, bin));
    load_gltf(&path, &GltfOptions::default())
}

/// The error of loading `json` + `bin`, which must be one line from the loader's own checks
/// (not a caught parser panic) containing `expected`.
fn refused(dir: &Dir, name: &str, json: &Value, bin: &[u8], expected: &str) {
    let e = load_glb(dir, name, json, bin)
        .map(|m| m.triangle_count())
        .expect_err(name)
        .to_string();
    assert!(
        e.contains(expected) && !e.contains("parser failed") && !e.contains('\n'),
        "{name}: {e}"
    );
    eprintln!("{name}: {e}");
}

#[test]
fn the_generated_quad_loads_with_the_stated_material_rule() {
    let dir = Dir::new("quad");
    let (json, bin) = quad();
    let model = load_glb(&dir, "quad", &json, &bin).unwrap();
    assert_eq!(model.triangle_count(), 2);
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    let m = &model.materials[0];
    assert_eq!(m.diffuse, Vec3::new(0.8, 0.3, 0.2));
    assert_eq!(m.ambient, m.diffuse);
    assert_eq!(m.specular, Vec3::splat(0.04));
    // Without NORMAL: flat normals, the quad's own.
    assert!(model.objects[0].mesh.normals.iter().all(|&n| n == Vec3::Z));
}

#[test]
fn strips_fans_and_unindexed_triangles_draw_what_indexed_triangles_draw() {
    let dir = Dir::new("modes");
    let (json, bin) = quad();
    let want = {
        let path = dir.write("triangles.glb", &glb(&json, &bin));
        fiatlux::reference::render(&scene_of(&path, 64, 48), 64, 48).unwrap()
    };
    // TRIANGLE_STRIP 0 1 3 2 and TRIANGLE_FAN 0 1 2 3 cover the quad counter-clockwise.
    for (mode, order) in [(5, [0u16, 1, 3, 2]), (6, [0, 1, 2, 3])] {
        let mut json = json.clone();
        let mut bin = bin[..48].to_vec();
        for i in order {
            bin.extend_from_slice(&i.to_le_bytes());
        }
        json["meshes"][0]["primitives"][0]["mode"] = json!(mode);
        json["buffers"][0]["byteLength"] = json!(56);
        json["bufferViews"][1]["byteLength"] = json!(8);
        json["accessors"][1]["count"] = json!(4);
        let path = dir.write(&format!("mode{mode}.glb"), &glb(&json, &bin));
        let got = fiatlux::reference::render(&scene_of(&path, 64, 48), 64, 48).unwrap();
        assert!(got.color == want.color, "mode {mode} draws another image");
    }
}

#[test]
fn node_matrices_and_trs_place_alike_and_a_mirror_keeps_the_front_face() {
    let dir = Dir::new("nodes");
    let (mut json, bin) = quad();
    // A rotation of 90 degrees about y and a translation, as TRS and as a column-major matrix.
    let h = std::f32::consts::FRAC_1_SQRT_2;
    json["nodes"][0] =
        json!({ "mesh": 0, "rotation": [0.0, h, 0.0, h], "translation": [1.0, 2.0, 3.0] });
    let trs = load_glb(&dir, "trs", &json, &bin).unwrap();
    json["nodes"][0] = json!({ "mesh": 0, "matrix": [0,0,-1,0, 0,1,0,0, 1,0,0,0, 1,2,3,1] });
    let matrix = load_glb(&dir, "matrix", &json, &bin).unwrap();
    let (a, b) = (trs.objects[0].transform, matrix.objects[0].transform);
    assert!(a.abs_diff_eq(b, 1e-6), "{a} vs {b}");
    // A child composes under its parent.
    json["nodes"] = json!([ { "children": [1], "translation": [0.0, 0.0, -2.0] }, { "mesh": 0, "scale": [2.0, 2.0, 2.0] } ]);
    let child = load_glb(&dir, "child", &json, &bin).unwrap();
    let p = child.objects[0]
        .transform
        .transform_point3(Vec3::new(0.5, 0.5, 0.0));
    assert_eq!(p, Vec3::new(1.0, 1.0, -2.0));

    // Mirrored in x, the quad still faces +z: its winding is reversed so that it is drawn.
    json["nodes"] = json!([ { "mesh": 0, "scale": [-1.0, 1.0, 1.0] }, { "mesh": 0, "translation": [2.0, 0.0, 0.0] } ]);
    json["scenes"][0]["nodes"] = json!([0, 1]);
    let path = dir.write("mirror.glb", &glb(&json, &bin));
    let model = load_gltf(&path, &GltfOptions::default()).unwrap();
    assert!(!Arc::ptr_eq(&model.objects[0].mesh, &model.objects[1].mesh));
    let scene = scene_of(&path, 64, 48);
    let frame = fiatlux::reference::render(&scene, 64, 48).unwrap();
    assert_eq!(frame.stats.culled_backface, 0);
    assert_eq!(frame.stats.triangles_drawn, 4);
}

#[test]
fn hostile_files_get_one_line_errors() {
    let dir = Dir::new("hostile");
    let (json, bin) = quad();
    let with = |path: &str, value: Value| {
        let mut j = json.clone();
        let mut target = &mut j;
        for key in path.split('/') {
            target = match key.parse::<usize>() {
                Ok(i) => &mut target[i],
                Err(_) => &mut target[key],
            };
        }
        *target = value;
        j
    };
    refused(
        &dir,
        "accessor_past_view",
        &with("accessors/0/count", json!(5)),
        &bin,
        "do not fit",
    );
    refused(
        &dir,
        "huge_count",
        &with("accessors/0/count", json!(4_000_000_000u64)),
        &bin,
        "do not fit",
    );
    refused(
        &dir,
        "view_past_buffer",
        &with("bufferViews/1/byteLength", json!(400)),
        &bin,
        "outside buffer",
    );
    refused(
        &dir,
        "buffer_longer_than_chunk",
        &with("buffers/0/byteLength", json!(6000)),
        &bin,
        "truncated",
    );
    refused(
        &dir,
        "wrong_position_type",
        &with("accessors/0/componentType", json!(5123)),
        &bin,
        "POSITION",
    );
    refused(
        &dir,
        "required_draco",
        &with("extensionsRequired", json!(["KHR_draco_mesh_compression"])),
        &bin,
        "KHR_draco_mesh_compression",
    );
    refused(&dir, "missing_scene", &with("scene", json!(3)), &bin, "");
    refused(
        &dir,
        "cycle",
        &with(
            "nodes",
            json!([ { "mesh": 0, "children": [1] }, { "children": [0] } ]),
        ),
        &bin,
        "",
    );
    refused(
        &dir,
        "two_parents",
        &with("scenes/0/nodes", json!([0, 1]))
            .as_object()
            .map(|o| {
                let mut o = Value::Object(o.clone());
                o["nodes"] = json!([ { "children": [2] }, { "children": [2] }, { "mesh": 0 } ]);
                o
            })
            .unwrap(),
        &bin,
        "reached twice",
    );

    // Found by the fuzzer (tests/fuzz_loaders): the glTF crate's own validation reads a
    // POSITION accessor before checking that it exists, and a count near 2^64 overflowed a
    // bounds check in 64 bits.
    refused(
        &dir,
        "position_accessor_missing",
        &with("meshes/0/primitives/0/attributes/POSITION", json!(9)),
        &bin,
        "POSITION names accessor 9",
    );
    refused(
        &dir,
        "count_overflow",
        &with("accessors/0/count", json!(u64::MAX)),
        &bin,
        "do not fit",
    );
    let mut sourceless = json.clone();
    sourceless["images"] = json!([{}]);
    sourceless["textures"] = json!([{ "source": 0 }]);
    sourceless["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = json!({ "index": 0 });
    let model = load_glb(&dir, "image_without_source", &sourceless, &bin).unwrap();
    assert!(
        model
            .warnings
            .iter()
            .any(|w| w.contains("neither a uri nor a bufferView")),
        "{:?}",
        model.warnings
    );

    let mut out_of_range = bin.clone();
    out_of_range[48..50].copy_from_slice(&9u16.to_le_bytes());
    refused(
        &dir,
        "index_out_of_range",
        &json,
        &out_of_range,
        "out of range",
    );
    let mut nan = bin.clone();
    nan[0..4].copy_from_slice(&f32::NAN.to_le_bytes());
    refused(&dir, "nan_position", &json, &nan, "non-finite");

    // Buffers by URI: a missing file, a scheme that is not read, a malformed escape.
    for (name, uri, expected) in [
        ("missing_file", "absent.bin", "cannot read"),
        ("http", "http://example.com/quad.bin", "scheme"),
        ("bad_escape", "quad%zz.bin", "malformed"),
    ] {
        let mut j = with("buffers/0", json!({ "byteLength": 60, "uri": uri }));
        j["buffers"][0]["uri"] = json!(uri);
        let path = dir.write(&format!("{name}.gltf"), &serde_json::to_vec(&j).unwrap());
        let e = load_gltf(&path, &GltfOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(expected), "{name}: {e}");
    }
    // Not glTF at all, and an empty file.
    for (name, bytes) in [
        ("text", &b"v 0 0 0\n"[..]),
        ("empty", &b""[..]),
        ("json_garbage", &b"{ \"asset\": 3 }"[..]),
    ] {
        let path = dir.write(&format!("{name}.glb"), bytes);
        let e = load_gltf(&path, &GltfOptions::default())
            .unwrap_err()
            .to_string();
        assert!(!e.contains("parser failed"), "{name}: {e}");
    }
}

#[test]
fn truncated_and_corrupted_containers_never_panic() {
    let dir = Dir::new("truncated");
    let (json, bin) = quad();
    let whole = glb(&json, &bin);
    let path = dir.0.join("cut.glb");
    for cut in (0..whole.len()).step_by(7) {
        std::fs::write(&path, &whole[..cut]).unwrap();
        let e = load_gltf(&path, &GltfOptions::default()).expect_err("a cut container loads");
        assert!(!e.to_string().contains('\n'), "{e}");
    }
    // Every byte of the binary header and chunk headers set to 0xff in turn, and a seeded
    // sample of other positions: errors or loads, never a panic out of the loader.
    let mut rng = fiatlux::scene::procedural::SplitMix64::new(23);
    let mut positions: Vec<usize> = (0..20).collect();
    positions.extend((0..200).map(|_| (rng.next_u64() % whole.len() as u64) as usize));
    for at in positions {
        let mut bytes = whole.clone();
        bytes[at] ^= 0xff;
        std::fs::write(&path, &bytes).unwrap();
        let _ = load_gltf(&path, &GltfOptions::default());
    }
}

#[test]
fn scene_files_place_gltf_files_like_obj_files() {
    let dir = Dir::new("scene_file");
    let (json, bin) = quad();
    dir.write("quad.glb", &glb(&json, &bin));
    let scene_file = dir.write(
        "scene.json",
        br#"{ "objects": [ { "mesh": { "gltf": "quad.glb" }, "translate": [0, 0, -1],
              "instances": [ {}, { "translate": [2, 0, 0] } ] } ] }"#,
    );
    let (scene, warnings) = fiatlux::scene::file::load_scene(&scene_file).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(scene.objects.len(), 2);
    assert_eq!(
        scene.materials[scene.objects[0].material].diffuse,
        Vec3::new(0.8, 0.3, 0.2)
    );
    let p = scene.objects[1].transform.transform_point3(Vec3::ZERO);
    assert_eq!(p, Vec3::new(2.0, 0.0, -1.0));
}

#[test]
fn alpha_modes_become_cut_outs_with_their_cutoffs() {
    let dir = Dir::new("alpha");
    let (mut json, bin) = quad();
    let material = |json: &Value| {
        let model = load_glb(&dir, "alpha", json, &bin).unwrap();
        (model.materials[0].cutout, model.warnings)
    };
    assert_eq!(material(&json), (None, vec![]));
    json["materials"][0]["alphaMode"] = json!("MASK");
    json["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = json!([1, 1, 1, 0.3]);
    let (cutout, warnings) = material(&json);
    assert_eq!(
        cutout,
        Some(fiatlux::scene::Cutout {
            alpha: 0.3,
            cutoff: 0.5
        })
    );
    assert!(warnings.is_empty(), "{warnings:?}");
    json["materials"][0]["alphaCutoff"] = json!(0.25);
    assert_eq!(material(&json).0.map(|c| c.cutoff), Some(0.25));
    json["materials"][0]["alphaMode"] = json!("BLEND");
    let (cutout, warnings) = material(&json);
    assert_eq!(cutout.map(|c| c.cutoff), Some(0.5));
    assert!(
        warnings.len() == 1 && warnings[0].contains("BLEND"),
        "{warnings:?}"
    );
}

/// AlphaBlendModeTest: what lies behind its MASK (and BLEND, cut at 0.5) quads shows through
/// their holes on both renderers, exactly where the quads lose pixels to the cut.
#[test]
fn the_alpha_blend_mode_test_shows_the_wall_through_its_masks() {
    let Some(path) = sample("AlphaBlendModeTest", "glTF") else {
        return;
    };
    let (w, h) = (480, 270);
    let cut = scene_of(&path, w, h);
    let mut solid = cut.clone();
    for m in &mut solid.materials {
        m.cutout = None;
    }
    let masked: Vec<bool> = cut
        .objects
        .iter()
        .map(|o| cut.materials[o.material].cutout.is_some())
        .collect();
    assert!(masked.iter().filter(|&&m| m).count() >= 4, "{masked:?}");
    // Per frame: pixels showing a cut-out object, and pixels showing any other.
    let split = |scene: &Scene, frame: &fiatlux::Frame| {
        let mut first = 0u32;
        let owner: Vec<(std::ops::Range<u32>, bool)> = scene
            .objects
            .iter()
            .zip(&masked)
            .map(|(o, &m)| {
                let n = o.mesh.triangles.len() as u32;
                first += n;
                (first - n..first, m)
            })
            .collect();
        let (mut on_masks, mut elsewhere) = (0, 0);
        for t in frame
            .triangle
            .iter()
            .filter(|&&t| t != fiatlux::NO_TRIANGLE)
        {
            match owner.iter().find(|(r, _)| r.contains(t)) {
                Some((_, true)) => on_masks += 1,
                _ => elsewhere += 1,
            }
        }
        (on_masks, elsewhere)
    };
    let solid_both = common::check("gltf_alpha_solid", &solid, w, h);
    let cut_both = common::check("gltf_alpha_cut", &cut, w, h);
    for (path, s, c) in [
        ("reference", &solid_both.want, &cut_both.want),
        ("GPU", &solid_both.got, &cut_both.got),
    ] {
        let ((sm, se), (cm, ce)) = (split(&solid, s), split(&cut, c));
        let lost = sm - cm;
        assert!(
            lost > sm / 5,
            "{path}: the masks lost only {lost} of {sm} px"
        );
        // Every hole shows what is behind (the wall, nothing else is there).
        assert_eq!(ce - se, lost, "{path}");
    }
}
