use super::*;
use crate::scene::normals::tests::corner_normals;
use crate::scene::obj::test_files::TempDir;
use crate::scene::texture::MapKind;
use crate::scene::texture::Wrap;

/// Writes `files` into a fresh temporary folder and loads `scene.json` from it.
fn load(files: &[(&str, &str)]) -> Result<(Scene, Vec<String>)> {
    load_views(files).map(|l| (l.scene, l.warnings))
}

/// Like [`load`], with every camera.
fn load_views(files: &[(&str, &str)]) -> Result<LoadedScene> {
    let dir = TempDir::new("scene");
    for (name, text) in files {
        dir.write(name, text);
    }
    load_scene_views(&dir.0.join("scene.json"))
}

#[test]
fn objects_choose_how_normals_are_computed() {
    let scene = r#"{ "objects": [
        { "mesh": { "cube": { "size": 2 } } },
        { "mesh": { "cube": { "size": 2 } }, "normals": "angle" },
        { "mesh": { "cube": { "size": 2 } }, "normals": { "crease": 30 } },
        { "mesh": { "sphere": { "radius": 1 } }, "normals": "area" },
        { "mesh": { "sphere": { "radius": 1 } }, "normals": "average" },
        { "mesh": { "obj": "fold.obj" }, "normals": { "crease": 45 } },
        { "mesh": { "obj": "fold.obj" } }
    ] }"#;
    // Two triangles folded by 90 degrees, with normals given in the file.
    let fold = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 1 1\n\
                f 1//1 2//1 3//1\nf 2//1 1//1 4//1\n";
    let (scene, _) = load(&[("scene.json", scene), ("fold.obj", fold)]).unwrap();
    let meshes: Vec<&Mesh> = scene.objects.iter().map(|o| &*o.mesh).collect();
    let analytic = procedural::cube(2.0);
    // Without "normals", the analytic face normals; "angle" smooths the corners.
    assert_eq!(meshes[0].normals, analytic.normals);
    for (p, n) in meshes[1].positions.iter().zip(&meshes[1].normals) {
        assert!((*n - p.signum().normalize()).length() < 1e-6, "{p}: {n}");
    }
    // A 30 degree crease gives the analytic normals back.
    assert_eq!(corner_normals(meshes[2]), corner_normals(&analytic));
    for sphere in &meshes[3..5] {
        for (p, n) in sphere.positions.iter().zip(&sphere.normals) {
            assert!(n.dot(p.normalize()) > 0.98, "{p}: {n}");
        }
    }
    // OBJ: the crease replaces the file's normals and splits the fold ...
    assert_eq!(meshes[5].positions.len(), 6);
    assert_eq!(
        corner_normals(meshes[5]),
        [[Vec3::Z; 3], [Vec3::Y; 3]].concat()
    );
    // ... which are kept without "normals".
    let given = Vec3::new(0.0, 1.0, 1.0).normalize();
    assert!(meshes[6]
        .normals
        .iter()
        .all(|n| (*n - given).length() < 1e-6));
}

#[test]
fn instances_share_one_mesh_and_compose_their_transforms() {
    let scene = r#"{ "materials": { "red": { "diffuse": [1, 0, 0] }, "blue": { "diffuse": [0, 0, 1] } },
        "objects": [
        { "mesh": { "sphere": { "radius": 1 } }, "material": "red", "translate": [0, 1, 0],
          "instances": [ {}, { "translate": [5, 0, 0], "material": "blue" },
                         { "scale": 2, "rotate_degrees": [0, 90, 0] } ] },
        { "mesh": { "obj": "fold.obj" }, "instances": [ { "translate": [0, 0, -3] }, {} ] }
    ] }"#;
    let fold = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 4 2\n";
    let (s, _) = load(&[("scene.json", scene), ("fold.obj", fold)]).unwrap();
    assert_eq!(s.objects.len(), 5);
    assert!(Arc::ptr_eq(&s.objects[0].mesh, &s.objects[2].mesh));
    assert!(Arc::ptr_eq(&s.objects[3].mesh, &s.objects[4].mesh));
    let at = |k: usize| s.objects[k].transform.transform_point3(Vec3::ZERO);
    assert!(at(0).abs_diff_eq(Vec3::new(0.0, 1.0, 0.0), 1e-6));
    assert!(at(1).abs_diff_eq(Vec3::new(5.0, 1.0, 0.0), 1e-6));
    // The instance's transform applies after the object's: scaled by 2 about the origin.
    assert!(at(2).abs_diff_eq(Vec3::new(0.0, 2.0, 0.0), 1e-5));
    assert!(at(3).abs_diff_eq(Vec3::new(0.0, 0.0, -3.0), 1e-6));
    let name = |k: usize| s.materials[s.objects[k].material].name.as_str();
    assert_eq!((name(0), name(1), name(2)), ("red", "blue", "red"));
    for (bad, expected) in [
        (r#""instances": []"#, "empty \"instances\" list"),
        (
            r#""instances": [ { "material": "green" } ]"#,
            "\"green\", which is not defined",
        ),
        (r#""instances": [ { "spin": 1 } ]"#, "unknown field"),
    ] {
        let scene =
            format!(r#"{{ "objects": [ {{ "mesh": {{ "cube": {{ "size": 1 }} }}, {bad} }} ] }}"#);
        let e = load(&[("scene.json", &scene)]).unwrap_err().to_string();
        assert!(e.contains(expected), "{bad}: {e}");
    }
}

#[test]
fn bad_normals_are_errors() {
    for (normals, expected) in [
        (r#"{ "crease": 200 }"#, "crease angle 200"),
        (r#"{ "crease": -1 }"#, "crease angle -1"),
        (r#""smooth""#, "unknown variant"),
        (r#"{ "crease": "30" }"#, "invalid type"),
    ] {
        let scene = format!(
            r#"{{ "objects": [ {{ "mesh": {{ "cube": {{ "size": 1 }} }}, "normals": {normals} }} ] }}"#
        );
        let e = load(&[("scene.json", &scene)]).unwrap_err().to_string();
        assert!(e.contains(expected), "{normals}: {e}");
    }
}

#[test]
fn cameras_and_lights_take_defaults_for_missing_fields() {
    let (scene, _) = load(&[(
        "scene.json",
        r#"{ "camera": { "eye": [0, 1, 4] },
             "lights": [ { "type": "point", "position": [1, 2, 3] },
                         { "type": "directional", "direction": [0, -1, 0] } ],
             "objects": [ { "mesh": { "cube": { "size": 1 } } } ] }"#,
    )])
    .unwrap();
    let expect = Camera {
        eye: Vec3::new(0.0, 1.0, 4.0),
        ..Camera::default()
    };
    assert_eq!(scene.camera.eye, expect.eye);
    assert_eq!(scene.camera.target, expect.target);
    assert_eq!(
        (scene.camera.near, scene.camera.far),
        (expect.near, expect.far)
    );
    assert!((scene.camera.fov_y - expect.fov_y).abs() < 1e-6);
    assert_eq!(
        scene.lights,
        [
            Light::point(Vec3::new(1.0, 2.0, 3.0), Vec3::ONE, Vec3::X),
            Light::directional(-Vec3::Y, Vec3::ONE)
        ]
    );
}

#[test]
fn several_cameras() {
    let cube = r#""objects": [ { "mesh": { "cube": { "size": 1 } } } ]"#;
    let text = format!(
        r#"{{ "cameras": [ {{ "eye": [0, 0, 5] }}, {{ "eye": [5, 0, 0], "fov_y_degrees": 30 }} ], {cube} }}"#
    );
    let loaded = load_views(&[("scene.json", &text)]).unwrap();
    assert_eq!(loaded.cameras.len(), 2);
    assert_eq!(loaded.scene.camera, loaded.cameras[0]);
    assert_eq!(loaded.cameras[1].eye, Vec3::new(5.0, 0.0, 0.0));
    let one = load_views(&[("scene.json", &format!("{{ {cube} }}"))]).unwrap();
    assert_eq!(one.cameras, [Camera::default()]);
    for (cameras, expected) in [
        (r#""camera": {}, "cameras": [{}]"#, "not both"),
        (r#""cameras": []"#, "no camera"),
        (r#""cameras": [{}, { "eye": [0, 0, 0] }]"#, "camera 1"),
    ] {
        let text = format!("{{ {cameras}, {cube} }}");
        let e = load_views(&[("scene.json", &text)])
            .unwrap_err()
            .to_string();
        assert!(e.contains(expected), "{cameras}: {e}");
    }
}

#[test]
fn texture_maps_from_the_scene_file() {
    let dir = TempDir::new("maps");
    image::RgbImage::from_pixel(3, 2, image::Rgb([10, 20, 30]))
        .save(dir.0.join("t.png"))
        .unwrap();
    dir.write(
        "scene.json",
        r#"{
  "texture_filter": "nearest",
  "materials": {
"a": { "diffuse_map": "t.png", "bump_map": { "file": "t.png", "scale": [2, 3], "offset": [0.5, 0], "clamp": true, "strength": 0.25 } },
"b": { "normal_map": "nowhere.png" }
  },
  "objects": [
{ "mesh": { "plane": { "width": 1, "depth": 1 } }, "material": "a" },
{ "mesh": { "icosphere": { "radius": 1 } }, "material": "a" },
{ "mesh": { "cube": { "size": 1 } }, "material": "b" }
  ]
}"#,
    );
    let loaded = load_scene_views(&dir.0.join("scene.json")).unwrap();
    let s = &loaded.scene;
    assert_eq!(s.texture_filter, TextureFilter::Nearest);
    let a = s.materials.iter().find(|m| m.name == "a").unwrap();
    let kd = a.maps.get(MapKind::Diffuse).unwrap();
    let bump = a.maps.get(MapKind::Bump).unwrap();
    assert!(
        std::sync::Arc::ptr_eq(&kd.texture, &bump.texture),
        "one file, one texture"
    );
    assert_eq!((kd.scale, kd.wrap), (glam::Vec2::ONE, Wrap::both(false)));
    assert_eq!(
        (bump.scale, bump.offset, bump.wrap, bump.strength),
        (
            glam::Vec2::new(2.0, 3.0),
            glam::Vec2::new(0.5, 0.0),
            Wrap::both(true),
            0.25
        )
    );
    let b = s.materials.iter().find(|m| m.name == "b").unwrap();
    assert!(!b.maps.any());
    let w = loaded.warnings.join("\n");
    assert!(
        w.contains("material `b`") && w.contains("nowhere.png"),
        "{w}"
    );
    assert!(w.contains("object 1 has no texture coordinates"), "{w}");
    // A filter that does not exist is an error naming the key.
    let e = load(&[(
        "scene.json",
        r#"{ "texture_filter": "cubic", "objects": [] }"#,
    )])
    .unwrap_err()
    .to_string();
    assert!(e.contains("texture_filter"), "{e}");
}

#[test]
fn samples_and_sample_shading() {
    let (s, _) = load(&[(
        "scene.json",
        r#"{ "samples": 4, "sample_shading": true, "objects": [] }"#,
    )])
    .unwrap();
    assert_eq!(s.antialias.samples, 4);
    assert!(s.antialias.per_sample);
    let (s, _) = load(&[("scene.json", r#"{ "objects": [] }"#)]).unwrap();
    assert_eq!(s.antialias, crate::scene::Antialias::default());
    // A count not offered is an error naming the key and the counts offered.
    let e = load(&[("scene.json", r#"{ "samples": 3, "objects": [] }"#)])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("\"samples\"") && e.contains("1, 2, 4, 8, 16") && !e.contains('\n'),
        "{e}"
    );
    for bad in [
        r#""samples": -1"#,
        r#""samples": 4.5"#,
        r#""sample_shading": 1"#,
    ] {
        let text = format!("{{ {bad}, \"objects\": [] }}");
        assert!(load(&[("scene.json", &text)]).is_err(), "{bad}");
    }
}
