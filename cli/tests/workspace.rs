//! The library carries none of the command line's dependencies: `cargo tree -p fiatlux -e
//! normal` (what a crate that depends on fiatlux builds) names no clap, anyhow, indicatif or
//! plotters.

use std::process::Command;

#[test]
fn the_library_depends_on_nothing_of_the_command_line() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.toml");
    let out = Command::new(cargo)
        .args(["tree", "--locked", "--manifest-path", root, "-p", "fiatlux"])
        .args(["-e", "normal", "--prefix", "none", "--format", "{p}"])
        .output()
        .expect("cargo runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "cargo tree: {stderr}");
    let tree = String::from_utf8_lossy(&out.stdout);
    let names: Vec<&str> = tree
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert!(
        names.contains(&"fiatlux") && names.contains(&"ash"),
        "{tree}"
    );
    for name in ["clap", "anyhow", "indicatif", "plotters", "fiatlux-cli"] {
        assert!(
            !names.contains(&name),
            "the library depends on {name}:\n{tree}"
        );
    }
}
