#!/usr/bin/env bash
# Views per second of the Python package against pyrender on OSMesa (benches/python_views.py), in
# a venv of its own (target/bench-venv) with pyrender, PyOpenGL >= 3.1.7 (3.1.0, pyrender's pin,
# cannot load OSMesa) and this checkout's fiatlux; installs Debian's libosmesa6 if missing.
# Arguments: [MESH] and python_views.py's options; the mesh defaults to the Stanford bunny.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export PATH="$HOME/.cargo/bin:$PATH"
if ! dpkg-query -W -f='${Status}' libosmesa6 2>/dev/null | grep -q "install ok installed"; then
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends libosmesa6 >&2
fi
venv=target/bench-venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check ./python pyrender
"$venv/bin/pip" install --quiet --disable-pip-version-check "PyOpenGL>=3.1.7" 2>/dev/null
mesh="${1:-../shared/meshes/stanford_bunny/stanford-bunny.obj}"
[ $# -gt 0 ] && shift
if [ ! -f "$mesh" ]; then
    echo "bench_python.sh: $mesh not found; pass a mesh file" >&2
    exit 1
fi
export MESA_SHADER_CACHE_DISABLE=true
"$venv/bin/python" benches/python_views.py "$mesh" "$@"
