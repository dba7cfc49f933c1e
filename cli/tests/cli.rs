//! The command line: images for good input, one-line errors and a non-zero exit for bad input.

#[path = "support/binary.rs"]
mod binary;

use binary::{exits_with, render_options, succeeds, text};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    binary::tmp("cli", name)
}

fn error_line(stderr: &str) -> &str {
    let lines: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(
        lines.len(),
        1,
        "exactly one error line expected in:\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "no panic expected:\n{stderr}");
    lines[0]
}

/// Runs fiatlux on input it must refuse and returns its one error line.
fn refused(args: &[&str]) -> String {
    let out = binary::run(args);
    assert!(!out.status.success(), "{args:?} should fail");
    error_line(&text(&out.stderr)).to_string()
}

#[test]
fn renders_the_default_scene_with_both_backends() {
    for backend in ["gpu", "cpu"] {
        let out = tmp(&format!("default-{backend}.png"));
        succeeds(&[&["render"][..], &render_options(backend, "160", "90", &out)].concat());
        let img = image::open(&out).unwrap().to_rgba8();
        assert_eq!(img.dimensions(), (160, 90));
        // Not a blank image: several distinct colours.
        let mut colours: Vec<_> = img.pixels().map(|p| p.0).collect();
        colours.sort();
        colours.dedup();
        assert!(
            colours.len() > 50,
            "{backend}: only {} colours",
            colours.len()
        );
    }
}

#[test]
fn missing_file_is_one_line_error() {
    let x = tmp("x.png");
    let line = refused(&["render", "no-such-mesh.obj", "--out", x.to_str().unwrap()]);
    assert!(line.contains("no-such-mesh.obj"), "{line}");
}

#[test]
fn bad_meshes_are_one_line_errors() {
    let cases = [
        (
            "out_of_range.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n",
            "line 4",
        ),
        (
            "nan.obj",
            "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
            "line 2",
        ),
        (
            "inf.obj",
            "v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n",
            "line 2",
        ),
        ("empty.obj", "# nothing here\n", "no triangles"),
    ];
    let x = tmp("x.png");
    let x = x.to_str().unwrap();
    for (name, text, needle) in cases {
        let p = tmp(name);
        std::fs::write(&p, text).unwrap();
        for backend in ["gpu", "cpu"] {
            let line = refused(&[
                "render",
                p.to_str().unwrap(),
                "--backend",
                backend,
                "--out",
                x,
            ]);
            assert!(
                line.contains(name) && line.contains(needle),
                "{name}: {line}"
            );
        }
    }
    let p = tmp("garbage.obj");
    std::fs::write(&p, [0u8, 159, 146, 150, 255, 0, 1, 2, 3]).unwrap();
    assert!(refused(&["render", p.to_str().unwrap(), "--out", x]).contains("garbage.obj"));
}

#[test]
fn impossible_resolutions_are_one_line_errors() {
    let x = tmp("x.png");
    for (w, h) in [("0", "100"), ("100", "0"), ("100000", "100")] {
        for backend in ["gpu", "cpu"] {
            let line = refused(&[&["render"][..], &render_options(backend, w, h, &x)].concat());
            assert!(line.contains("resolution"), "{line}");
        }
    }
}

#[test]
fn wireframe_alone_and_over_from_the_command_line() {
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenes/lecture-specular.json"
    );
    let size = ["--width", "160", "--height", "90", "--backend", "cpu"];
    let render = |extra: &[&str], name: &str| {
        let out = tmp(name);
        let mut args = vec!["render", "--scene", scene, "--out", out.to_str().unwrap()];
        args.extend_from_slice(&size);
        args.extend_from_slice(extra);
        succeeds(&args);
        image::open(&out).unwrap().to_rgba8()
    };
    let shaded = render(&[], "wire-none.png");
    let alone = render(
        &["--shading", "wireframe", "--wire-color", "1,0,0"],
        "wire-alone.png",
    );
    let over = render(
        &["--wire-width", "2", "--wire-color", "1,0,0"],
        "wire-over.png",
    );
    // Alone: only background, red lines and their blends with the background.
    let bg = alone.get_pixel(0, 0).0;
    assert!(alone
        .pixels()
        .all(|p| p.0[1] <= bg[1] && p.0[2] <= bg[2] && p.0[0] >= bg[0]));
    assert!(alone.pixels().filter(|p| p.0[0] > 128).count() > 200);
    // Over: the shaded image where no line is, and red lines.
    let changed = shaded
        .pixels()
        .zip(over.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        changed > 500 && changed < 160 * 90 / 2,
        "{changed} pixels changed"
    );
    let w0 = tmp("w0.png");
    let line = refused(&["render", "--wire-width", "0", "--out", w0.to_str().unwrap()]);
    assert!(line.contains("wireframe width"), "{line}");
    let out = binary::run(&["render", "--wire-color", "2,0,0"]);
    let err = text(&out.stderr);
    assert!(!out.status.success() && err.contains("0..1"), "{err}");
}

#[test]
fn version_and_help_with_defaults() {
    let out = succeeds(&["--version"]);
    assert_eq!(
        text(&out.stdout).trim(),
        format!("fiatlux {}", env!("CARGO_PKG_VERSION"))
    );
    let out = succeeds(&["render", "--help"]);
    let help = text(&out.stdout);
    for default in [
        "[default: gpu]",
        "[default: 1280]",
        "[default: 720]",
        "[default: fiatlux.png]",
        "[default: 1]",
    ] {
        assert!(help.contains(default), "{default} missing in:\n{help}");
    }
    // Every option that takes a value states its default.  An option's help runs from its
    // line to the next option's.
    let mut options: Vec<(String, String)> = Vec::new();
    for line in help.lines() {
        let t = line.trim_start();
        if t.starts_with("--")
            || (t.starts_with('-') && t.chars().nth(1).is_some_and(char::is_alphabetic))
        {
            let name = t
                .split_whitespace()
                .find(|w| w.starts_with("--"))
                .unwrap_or(t);
            options.push((name.trim_end_matches(',').to_string(), line.to_string()));
        } else if let Some(last) = options.last_mut() {
            last.1 += line;
        }
    }
    let names: Vec<&str> = options.iter().map(|(n, _)| n.as_str()).collect();
    for flag in [
        "--scene",
        "--backend",
        "--width",
        "--height",
        "--out",
        "--shading",
        "--wire-width",
        "--wire-color",
        "--frames",
        "--orbit",
        "--depth",
        "--normals",
        "--ids",
        "--object-ids",
        "--material-ids",
        "--json",
        "--quiet",
    ] {
        assert!(names.contains(&flag), "{flag} missing in:\n{help}");
    }
    for (name, block) in &options {
        let takes_value = block.contains(&format!("{name} <"));
        if takes_value {
            assert!(
                block.contains("[default: "),
                "{name} has no default:\n{block}"
            );
        }
    }
}

#[test]
fn exit_status_is_2_for_usage_and_1_for_bad_input() {
    for args in [
        &["render", "--no-such-flag"][..],
        &["render", "--width", "wide"],
        &["render", "--orbit", "0"],
        &["render", "--backend", "tpu"],
        &["render", "a.obj", "--scene", "b.json"],
        &["no-such-command"],
        &[],
    ] {
        assert!(!exits_with(2, args).contains("panicked"));
    }
    let x = tmp("exit-1.png");
    for args in [
        &["render", "no-such-mesh.obj", "--out", x.to_str().unwrap()][..],
        &[
            "render",
            "--scene",
            "no-such-scene.json",
            "--out",
            x.to_str().unwrap(),
        ],
        &[
            "render",
            "--backend",
            "cpu",
            "--width",
            "0",
            "--out",
            x.to_str().unwrap(),
        ],
        &["render", "--backend", "cpu", "--out", "image.jpg"],
    ] {
        error_line(&exits_with(1, args));
    }
}

#[test]
fn output_formats_are_checked_before_rendering() {
    let out = tmp("never-written.png");
    for flag in [
        "--depth",
        "--normals",
        "--ids",
        "--object-ids",
        "--material-ids",
    ] {
        let _ = std::fs::remove_file(&out);
        let stderr = exits_with(
            1,
            &[
                "render",
                "--backend",
                "cpu",
                "--out",
                out.to_str().unwrap(),
                flag,
                tmp("aov.exr").to_str().unwrap(),
            ],
        );
        let line = error_line(&stderr);
        assert!(
            line.contains("aov.exr") && line.contains(".png") && line.contains(".npy"),
            "{line}"
        );
        assert!(!out.exists(), "{flag}: rendered before the check");
        assert!(
            !stderr.contains("counters"),
            "{flag}: rendered before the check"
        );
    }
}

#[test]
fn stdout_is_empty_unless_json_is_asked_for() {
    let out = tmp("json.png");
    let args = [&["render"][..], &render_options("cpu", "96", "64", &out)].concat();
    let run = succeeds(&args);
    assert!(run.stdout.is_empty(), "{}", text(&run.stdout));
    let stderr = text(&run.stderr);
    assert!(
        stderr.contains("counters:") && stderr.contains("triangles in"),
        "{stderr}"
    );

    let run = succeeds(&[&args[..], &["--json", "--frames", "2"]].concat());
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).expect("JSON on stdout");
    assert_eq!(json["backend"], "cpu");
    assert_eq!(
        (json["width"].as_u64(), json["height"].as_u64()),
        (Some(96), Some(64))
    );
    let views = json["views"].as_array().unwrap();
    assert_eq!(views.len(), 1);
    let v = &views[0];
    assert_eq!(v["out"], out.to_str().unwrap());
    assert!(v["counters"]["triangles_in"].as_u64().unwrap() > 1000);
    assert!(v["counters"]["pixels_shaded"].as_u64().unwrap() > 100);
    assert!(v["wall_ms"].as_f64().unwrap() > 0.0);
    // The CPU reference has no GPU timestamps.
    assert!(v["stage_ms"].is_null() && v["gpu_ms"].is_null());
}

#[test]
fn gpu_json_has_stage_times_and_quiet_leaves_stderr_empty() {
    let out = tmp("json-gpu.png");
    let run = succeeds(&[
        "render",
        "--width",
        "96",
        "--height",
        "64",
        "--out",
        out.to_str().unwrap(),
        "--json",
        "--quiet",
    ]);
    assert!(run.stderr.is_empty(), "{}", text(&run.stderr));
    let json: serde_json::Value = serde_json::from_slice(&run.stdout).expect("JSON on stdout");
    let v = &json["views"][0];
    for stage in fiatlux::Stage::ALL {
        assert!(
            v["stage_ms"][stage.name()].as_f64().is_some(),
            "{stage}: {v}"
        );
    }
    assert!(v["gpu_ms"].as_f64().is_some());
    assert!(json["device"].is_string());
}

#[test]
fn quiet_leaves_only_errors_and_warnings_go_to_stderr() {
    // An `l` element is ignored with a warning.
    let mesh = tmp("with-line.obj");
    std::fs::write(&mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nf 1 2 3\n").unwrap();
    let out = tmp("quiet.png");
    let args = [
        &["render", mesh.to_str().unwrap()][..],
        &render_options("cpu", "96", "64", &out),
    ]
    .concat();
    let run = succeeds(&args);
    assert!(run.stdout.is_empty());
    assert!(text(&run.stderr).contains("warning:") && text(&run.stderr).contains("line element"));
    let run = succeeds(&[&args[..], &["--quiet"]].concat());
    assert!(
        run.stdout.is_empty() && run.stderr.is_empty(),
        "{}",
        text(&run.stderr)
    );
    // Errors still show.
    error_line(&exits_with(1, &["render", "-q", "no-such-mesh.obj"]));
}

#[test]
fn a_partial_camera_takes_the_defaults() {
    let scene = tmp("partial-camera.json");
    std::fs::write(
        &scene,
        r#"{ "camera": { "eye": [0, 0, 5] },
             "lights": [ { "type": "point", "position": [2, 3, 4] } ],
             "objects": [ { "mesh": { "sphere": { "radius": 1 } } } ] }"#,
    )
    .unwrap();
    let out = tmp("partial-camera.png");
    succeeds(
        &[
            &["render", "--scene", scene.to_str().unwrap()][..],
            &render_options("cpu", "96", "64", &out),
        ]
        .concat(),
    );
    let (mut s, _) = fiatlux::scene::file::load_scene(&scene).unwrap();
    assert_eq!(s.camera, fiatlux::scene::Camera::default());
    s.camera = fiatlux::scene::Camera::default();
    // The file gives no "samples": the command line's default of 4.
    s.antialias.samples = 4;
    let frame = fiatlux::reference::render(&s, 96, 64).unwrap();
    assert!(image::open(&out).unwrap().to_rgba8() == frame.color);
}

#[test]
fn samples_per_pixel() {
    let one = tmp("samples-1.png");
    let four = tmp("samples-4.png");
    let args = |out: &std::path::Path, n: &'static str| {
        let mut a = vec!["render".to_string(), "--samples".into(), n.into()];
        a.extend(render_options("cpu", "96", "54", out).map(String::from));
        a
    };
    for (out, n) in [(&one, "1"), (&four, "4")] {
        let a = args(out, n);
        succeeds(&a.iter().map(String::as_str).collect::<Vec<_>>());
    }
    let (a, b) = (
        image::open(&one).unwrap().to_rgba8(),
        image::open(&four).unwrap().to_rgba8(),
    );
    assert_eq!(b.dimensions(), (96, 54));
    // The silhouettes are smoothed: some pixels change, most do not.
    let changed = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(
        changed > 20 && changed < 96 * 54 / 2,
        "{changed} px changed"
    );
    // Without --samples: 4 samples, unless the scene file gives its own count (1 included).
    let default = tmp("samples-default.png");
    succeeds(
        &[
            &["render"][..],
            &render_options("cpu", "96", "54", &default),
        ]
        .concat(),
    );
    assert!(image::open(&default).unwrap().to_rgba8() == b);
    let scene = tmp("samples-one.json");
    std::fs::write(
        &scene,
        r#"{ "samples": 1, "objects": [ { "mesh": { "sphere": { "radius": 1 } } } ] }"#,
    )
    .unwrap();
    let from_file = tmp("samples-from-file.png");
    let explicit = tmp("samples-explicit-1.png");
    for (out, extra) in [(&from_file, &[][..]), (&explicit, &["--samples", "1"][..])] {
        let with_scene = ["render", "--scene", scene.to_str().unwrap()];
        succeeds(
            &[
                &with_scene[..],
                extra,
                &render_options("cpu", "96", "54", out),
            ]
            .concat(),
        );
    }
    assert_eq!(
        std::fs::read(&from_file).unwrap(),
        std::fs::read(&explicit).unwrap()
    );
    // Per-sample shading renders too.
    let each = tmp("samples-4-each.png");
    let mut a = args(&each, "4");
    a.push("--sample-shading".into());
    succeeds(&a.iter().map(String::as_str).collect::<Vec<_>>());
    // A count not offered: one line naming those offered.
    let x = tmp("samples-3.png");
    let line = refused(
        &[
            &["render", "--samples", "3"][..],
            &render_options("cpu", "8", "8", &x),
        ]
        .concat(),
    );
    assert!(
        line.contains("3 samples") && line.contains("1, 2, 4, 8, 16"),
        "{line}"
    );
    // The outputs beside colour are per pixel.
    let d = tmp("samples-depth.npy");
    let line = refused(
        &[
            &["render", "--samples", "4", "--depth", d.to_str().unwrap()][..],
            &render_options("cpu", "8", "8", &x),
        ]
        .concat(),
    );
    assert!(line.contains("one sample per pixel"), "{line}");
    // The benchmark refuses a count not offered before any work.
    for flag in ["--samples", "--sweep-samples"] {
        let line = refused(&["bench", flag, "3", "--frames", "1"]);
        assert!(line.contains("1, 2, 4, 8, 16"), "{flag}: {line}");
    }
}

#[test]
fn renders_gltf_files_and_refuses_their_options_elsewhere() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/meshes/gltf");
    let cameras = root.join("Cameras/glTF/Cameras.gltf");
    if !cameras.exists() {
        eprintln!("skipping: {} is absent", cameras.display());
        return;
    }
    let cameras = cameras.to_str().unwrap();
    // Both cameras of the file, perspective and orthographic, on both backends.
    for camera in ["0", "1"] {
        for backend in ["gpu", "cpu"] {
            let out = tmp(&format!("cameras-{camera}-{backend}.png"));
            let args = [
                &["render", cameras, "--camera", camera][..],
                &render_options(backend, "96", "72", &out),
            ]
            .concat();
            succeeds(&args);
            assert_eq!(image::open(&out).unwrap().to_rgba8().dimensions(), (96, 72));
        }
    }
    let x = tmp("x.png");
    let x = x.to_str().unwrap();
    let line = refused(&["render", cameras, "--camera", "9", "--out", x]);
    assert!(line.contains("camera 9 does not exist"), "{line}");
    let line = refused(&["render", cameras, "--gltf-scene", "4", "--out", x]);
    assert!(line.contains("scene 4 does not exist"), "{line}");
    // A glTF option on an OBJ file is a mistake worth saying.
    let obj = tmp("tri.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let line = refused(&["render", obj.to_str().unwrap(), "--camera", "0", "--out", x]);
    assert!(line.contains("glTF"), "{line}");
}
