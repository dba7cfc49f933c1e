//! Running the `fiatlux` binary, for the tests of the command line (`cli.rs`, `outputs.rs`).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `fiatlux args...` with the validation layer on and returns its status and output.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fiatlux"))
        .args(args)
        .env("FIATLUX_VALIDATE", "1")
        .output()
        .expect("run fiatlux")
}

/// Output bytes as text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `name` in the folder `folder` of the test binaries' temporary directory, which is created.
pub fn tmp(folder: &str, name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(folder);
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// `--backend B --width W --height H --out OUT`: which renderer, the image size and the file.
pub fn render_options<'a>(backend: &'a str, w: &'a str, h: &'a str, out: &'a Path) -> [&'a str; 8] {
    let out = out.to_str().unwrap();
    [
        "--backend",
        backend,
        "--width",
        w,
        "--height",
        h,
        "--out",
        out,
    ]
}

/// [`run`], asserting that `fiatlux` succeeds (its stderr in the message otherwise).
pub fn succeeds(args: &[&str]) -> Output {
    let out = run(args);
    assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    out
}

/// [`run`], asserting the exit status `code`; returns stderr.
pub fn exits_with(code: i32, args: &[&str]) -> String {
    let out = run(args);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    stderr
}
