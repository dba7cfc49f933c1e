#!/usr/bin/env bash
# Sets up the machine if needed, then runs the whole test suite with the Vulkan validation
# layer on (FIATLUX_VALIDATE=1): any validation message fails the test that caused it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export PATH="$HOME/.cargo/bin:$PATH"
export FIATLUX_VALIDATE=1
# Mesa's shader cache would make compile times depend on earlier runs.
export MESA_SHADER_CACHE_DISABLE=true
# One clean build: incremental state would only add to the disk it needs (set it to 1 to keep it).
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-0}"
echo "disk free before the build: $(df -h . | awk 'NR==2 {print $4}')"
# Both crates of the workspace: the library and the command line with its benchmark (cli/).
# The shaders are compiled from the GLSL (feature compile-shaders), and a test checks that the
# SPIR-V shipped in shaders/spirv/ for crates that depend on fiatlux is the same.
# The scene format's JSON Schema is checked too (the library's feature schema, tests/schema.rs).
cargo test --workspace --features compile-shaders,fiatlux/schema --all-targets "$@"
cargo test --workspace --features compile-shaders,fiatlux/schema --doc
# The API documentation builds without a warning (broken or ambiguous links fail).
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --lib --no-deps --features compile-shaders
# The examples, as a user runs them (shipped SPIR-V, default features); images go to target/.
mkdir -p target/examples-out
for example in render_obj custom_scene compare_backends cutouts; do
    (cd target/examples-out && cargo run --quiet --manifest-path ../../Cargo.toml --example "$example")
done
# The Python package (python/): built by pip (maturin, release) into a venv of its own, then its
# pytest suite, which compares its arrays with the command line's files.
venv=target/python-venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check ./python pytest
# Ray Data for the cluster example's test (python/tests/test_ray.py skips, saying so, without it).
"$venv/bin/pip" install --quiet --disable-pip-version-check "ray[data]" ||
    echo "test.sh: Ray could not be installed; the Ray example's test will be skipped" >&2
FIATLUX_CLI="$PWD/target/debug/fiatlux" "$venv/bin/python" -m pytest -q -p no:cacheprovider python/tests
echo "target/ after the suite: $(du -sh target python/target | cut -f1 | paste -sd+)"
