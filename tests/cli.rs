//! The command line: images for good input, one-line errors and a non-zero exit for bad input.

use std::path::PathBuf;
use std::process::Command;

fn fiatlux(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_fiatlux"))
        .args(args)
        .env("FIATLUX_VALIDATE", "1")
        .output()
        .expect("run fiatlux");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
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

#[test]
fn renders_the_default_scene_with_both_backends() {
    for backend in ["gpu", "cpu"] {
        let out = tmp(&format!("default-{backend}.png"));
        let (ok, err) = fiatlux(&[
            "render",
            "--backend",
            backend,
            "--width",
            "160",
            "--height",
            "90",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(ok, "{err}");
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
    let (ok, err) = fiatlux(&[
        "render",
        "no-such-mesh.obj",
        "--out",
        tmp("x.png").to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(error_line(&err).contains("no-such-mesh.obj"), "{err}");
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
    for (name, text, needle) in cases {
        let p = tmp(name);
        std::fs::write(&p, text).unwrap();
        for backend in ["gpu", "cpu"] {
            let (ok, err) = fiatlux(&[
                "render",
                p.to_str().unwrap(),
                "--backend",
                backend,
                "--out",
                tmp("x.png").to_str().unwrap(),
            ]);
            assert!(!ok, "{name} should fail");
            let line = error_line(&err);
            assert!(
                line.contains(name) && line.contains(needle),
                "{name}: {line}"
            );
        }
    }
    let p = tmp("garbage.obj");
    std::fs::write(&p, [0u8, 159, 146, 150, 255, 0, 1, 2, 3]).unwrap();
    let (ok, err) = fiatlux(&[
        "render",
        p.to_str().unwrap(),
        "--out",
        tmp("x.png").to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(error_line(&err).contains("garbage.obj"));
}

#[test]
fn impossible_resolutions_are_one_line_errors() {
    for (w, h) in [("0", "100"), ("100", "0"), ("100000", "100")] {
        for backend in ["gpu", "cpu"] {
            let (ok, err) = fiatlux(&[
                "render",
                "--backend",
                backend,
                "--width",
                w,
                "--height",
                h,
                "--out",
                tmp("x.png").to_str().unwrap(),
            ]);
            assert!(!ok);
            assert!(error_line(&err).contains("resolution"), "{err}");
        }
    }
}

#[test]
fn wireframe_alone_and_over_from_the_command_line() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lecture-specular.json");
    let size = ["--width", "160", "--height", "90", "--backend", "cpu"];
    let render = |extra: &[&str], name: &str| {
        let out = tmp(name);
        let mut args = vec!["render", "--scene", scene, "--out", out.to_str().unwrap()];
        args.extend_from_slice(&size);
        args.extend_from_slice(extra);
        let (ok, err) = fiatlux(&args);
        assert!(ok, "{err}");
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
    let (ok, err) = fiatlux(&[
        "render",
        "--wire-width",
        "0",
        "--out",
        tmp("w0.png").to_str().unwrap(),
    ]);
    assert!(!ok && error_line(&err).contains("wireframe width"), "{err}");
    let (ok, err) = fiatlux(&["render", "--wire-color", "2,0,0"]);
    assert!(!ok && err.contains("0..1"), "{err}");
}
