//! fiatlux as a dependency of someone else's project: a scratch crate outside this repository
//! (so that none of the repository's `.cargo/config.toml` applies) depends on fiatlux by path,
//! with default features, and runs README.md's library example.  It must build with no
//! configuration of its own and no shader compiler, using the SPIR-V shipped in
//! `shaders/spirv/`.
//!
//! The scratch crate builds every dependency once (about two minutes on two cores); its target
//! folder is kept under this repository's `target/` for later runs.

use std::path::{Path, PathBuf};
use std::process::Command;

/// README.md's first `rust` code block, as the body of `main`: rustdoc's hidden lines
/// (`# ...`) are unhidden, and the trailing `Ok::<(), fiatlux::Error>(())` becomes `main`'s.
fn readme_example(readme: &str) -> String {
    let start = readme.find("```rust").expect("README.md has a rust block");
    let body = &readme[start..];
    let body = &body[body.find('\n').unwrap() + 1..];
    let body = &body[..body.find("```").expect("the rust block ends")];
    let lines: Vec<String> = body
        .lines()
        .map(|l| l.strip_prefix("# ").unwrap_or(l).to_string())
        .collect();
    let (uses, rest): (Vec<_>, Vec<_>) = lines.into_iter().partition(|l| l.starts_with("use "));
    format!(
        "{}\n\nfn main() -> Result<(), fiatlux::Error> {{\n{}\n}}\n",
        uses.join("\n"),
        rest.join("\n")
    )
}

/// Runs the outer build's cargo with `args` in the scratch crate `dir`, building into `target`.
/// Nothing of the outer build may leak in: no features, flags or configuration of its cargo.
fn scratch_cargo(dir: &Path, target: &Path, args: &[&str]) -> std::process::Output {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(dir).args(args);
    for (k, _) in std::env::vars_os() {
        let k = k.to_string_lossy();
        if (k.starts_with("CARGO_") && k != "CARGO_HOME") || k == "RUSTFLAGS" {
            cmd.env_remove(k.as_ref());
        }
    }
    cmd.env("CARGO_TARGET_DIR", target);
    // Without debug info the scratch build is a few hundred MB instead of over 1 GB; what is
    // tested (it builds, runs, and has no shader compiler) does not depend on it.
    cmd.env("CARGO_PROFILE_DEV_DEBUG", "false");
    cmd.output().expect("cargo runs")
}

#[test]
fn a_crate_outside_the_repository_builds_and_runs_the_readme_example() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(repo.join("README.md")).unwrap();
    let main = readme_example(&readme);
    assert!(main.contains("GpuRenderer"), "unexpected example:\n{main}");

    let dir = std::env::temp_dir().join(format!("fiatlux-dependent-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("src")).unwrap();
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"dependent\"\nversion = \"0.1.0\"\nedition = \"2021\"\n\n\
             [dependencies]\nfiatlux = {{ path = {:?} }}\n\n[workspace]\n",
            repo.display().to_string()
        ),
    )
    .unwrap();
    std::fs::write(dir.join("src/main.rs"), &main).unwrap();
    // The same dependency versions as this repository's lock file, so that the build needs no
    // registry access (`--offline`; cargo drops the entries the scratch crate does not use).
    std::fs::copy(repo.join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();

    let target: PathBuf = repo.join("target").join("dependent");
    let out = scratch_cargo(&dir, &target, &["run", "--quiet", "--offline"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "the dependent crate failed ({}):\n{stderr}",
        out.status
    );
    // No shader compiler may be involved: shaderc is not in the dependency graph at all.
    let tree = scratch_cargo(
        &dir,
        &target,
        &[
            "tree",
            "--offline",
            "-e",
            "normal,build",
            "--prefix",
            "none",
        ],
    );
    let tree = String::from_utf8_lossy(&tree.stdout);
    assert!(tree.contains("fiatlux"), "cargo tree:\n{tree}");
    assert!(
        !tree.contains("shaderc"),
        "shaderc is a dependency:\n{tree}"
    );

    let image = image::open(dir.join("sphere.png")).expect("the example wrote sphere.png");
    let rgba = image.to_rgba8();
    let first = *rgba.get_pixel(0, 0);
    assert!(
        rgba.pixels().any(|p| *p != first),
        "sphere.png is one flat colour"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
