//! Malformed files: bad OBJ files give an error or a warning naming the file and the line,
//! never a panic.

use crate::common::Bounds;
use crate::{diff, gpu, say, tmp_dir};
use fiatlux::scene::procedural::SplitMix64;
use fiatlux::scene::Scene;

/// Bad OBJ files: an error that names the file and the line (or a warning with the line when
/// the file still loads); never a panic.  Files that load are rendered on both backends.
#[test]
fn malformed_obj_files() {
    let dir = tmp_dir("malformed");
    let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
    let mut garbage = Vec::new();
    let mut rng = SplitMix64::new(0xbad);
    for _ in 0..4096 {
        garbage.push(rng.next_u64() as u8);
    }
    // (file name, contents, Some(line) expected in the message, whether it should load).
    let files: Vec<(&str, Vec<u8>, Option<usize>, bool)> = vec![
        (
            "truncated_face.obj",
            format!("{quad}f 1 2 3\nf 1 3").into_bytes(),
            Some(6),
            true,
        ),
        (
            "truncated_number.obj",
            format!("{quad}f 1 2 3\nv 1.0 2").into_bytes(),
            Some(6),
            true,
        ),
        (
            "truncated_before_faces.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1".to_vec(),
            None,
            false,
        ),
        (
            "index_positive.obj",
            format!("{quad}f 1 2 3\nf 1 2 99\n").into_bytes(),
            Some(6),
            false,
        ),
        (
            "index_negative.obj",
            format!("{quad}f -1 -2 -3\nf -1 -2 -99\n").into_bytes(),
            Some(6),
            false,
        ),
        (
            "index_zero.obj",
            format!("{quad}f 0 1 2\n").into_bytes(),
            Some(5),
            false,
        ),
        (
            "index_not_a_number.obj",
            format!("{quad}f 1 x 3\n").into_bytes(),
            Some(5),
            false,
        ),
        (
            "missing_mtl.obj",
            format!("mtllib nothere.mtl\nusemtl red\n{quad}f 1 2 3\n").into_bytes(),
            None,
            true,
        ),
        (
            "nan_vertex.obj",
            format!("v nan 0 0\n{quad}f 2 3 4\n").into_bytes(),
            Some(1),
            false,
        ),
        (
            "inf_vertex.obj",
            format!("{quad}v 1e39 0 0\nf 1 2 3\n").into_bytes(),
            Some(5),
            false,
        ),
        ("binary_garbage.obj", garbage.clone(), Some(1), false),
        (
            "invalid_utf8.obj",
            [quad.as_bytes(), b"f 1 2 3\n# \xff\xfe\xfd\n"].concat(),
            Some(6),
            false,
        ),
        ("empty.obj", Vec::new(), None, false),
        (
            "only_comments.obj",
            b"# nothing\n\n# here\n".to_vec(),
            None,
            false,
        ),
    ];
    let mut out = Vec::new();
    let mut gpu = gpu();
    for (name, contents, line, loads) in &files {
        let path = dir.join(name);
        std::fs::write(&path, contents).unwrap();
        let shown = path.display().to_string();
        match Scene::from_obj(&path, 4.0 / 3.0) {
            Ok((scene, warnings)) => {
                assert!(
                    *loads,
                    "{name} loaded but should not have: warnings {warnings:?}"
                );
                let w = warnings.join(" / ");
                if let Some(l) = line {
                    assert!(
                        w.contains(&format!("line {l}")),
                        "{name}: warning without line {l}: {w}"
                    );
                }
                if *name == "missing_mtl.obj" {
                    assert!(
                        w.contains("nothere.mtl"),
                        "{name}: the warning does not name the MTL file: {w}"
                    );
                }
                assert!(!warnings.is_empty(), "{name}: loaded without a warning");
                let r = diff(
                    &mut gpu,
                    &format!("obj_{name}"),
                    &scene,
                    64,
                    48,
                    Bounds::USUAL,
                );
                out.push(format!(
                    "{name}: loads with warning ({} the OBJ path) \"{w}\", renders {} px, GPU == CPU",
                    if w.contains(&shown) { "names" } else { "does not name" },
                    r.got.covered_pixels()
                ));
            }
            Err(e) => {
                let e = e.to_string();
                assert!(!*loads, "{name} should load: {e}");
                assert!(
                    e.contains(&shown),
                    "{name}: the error does not name the file: {e}"
                );
                if let Some(l) = line {
                    assert!(
                        e.contains(&format!("line {l}")),
                        "{name}: the error does not name line {l}: {e}"
                    );
                }
                out.push(format!("{name}: error \"{}\"", e.replace(&shown, "<path>")));
            }
        }
    }
    // An MTL file full of garbage next to a valid OBJ: a warning naming it.
    std::fs::write(dir.join("garbage.mtl"), &garbage).unwrap();
    let path = dir.join("garbage_mtl.obj");
    std::fs::write(
        &path,
        format!("mtllib garbage.mtl\nusemtl a\n{quad}f 1 2 3\n"),
    )
    .unwrap();
    let (_, warnings) = Scene::from_obj(&path, 1.0).expect("a broken MTL is only a warning");
    let w = warnings.join(" / ");
    assert!(w.contains("garbage.mtl"), "{w}");
    out.push(format!("garbage_mtl.obj: loads with warning \"{w}\""));
    // A file that does not exist.
    let missing = dir.join("does_not_exist.obj");
    let e = Scene::from_obj(&missing, 1.0).unwrap_err().to_string();
    assert!(e.contains(&missing.display().to_string()), "{e}");
    out.push(format!(
        "does_not_exist.obj: error \"{}\"",
        e.replace(&missing.display().to_string(), "<path>")
    ));
    for line in &out {
        say("malformed", line);
    }
}

/// The warnings of an OBJ that loads despite a problem should name the file, as its errors
/// do: a user loading several files (or reading a log) cannot otherwise tell which one is cut
/// off.  The CLI prints them as they come, `warning: line 6: ...`.
#[test]
fn malformed_obj_warnings_name_the_file() {
    let dir = tmp_dir("warnings");
    let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
    let mut out = Vec::new();
    let mut unnamed = 0;
    for (name, text) in [
        ("cut_face.obj", format!("{quad}f 1 2 3\nf 1 3")),
        ("cut_vertex.obj", format!("{quad}f 1 2 3\nv 1.0 2")),
        ("polyline.obj", format!("{quad}f 1 2 3\nl 1 2 3\n")),
        ("short_face.obj", format!("{quad}f 1 2 3\nf 1 2\n")),
        (
            "unknown_material.obj",
            format!("{quad}usemtl nothing\nf 1 2 3\n"),
        ),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let (_, warnings) = Scene::from_obj(&path, 1.0).unwrap();
        assert!(!warnings.is_empty(), "{name}: no warning");
        let shown = path.display().to_string();
        let named = warnings
            .iter()
            .all(|w| w.contains(&shown) || w.contains(name));
        unnamed += !named as usize;
        out.push(format!(
            "{name}: {} \"{}\"",
            if named {
                "names the file"
            } else {
                "does NOT name the file"
            },
            warnings.join(" / ")
        ));
    }
    say("malformed warnings name the file", out.join("; "));
    assert_eq!(unnamed, 0, "warnings without the file name: {out:?}");
}
