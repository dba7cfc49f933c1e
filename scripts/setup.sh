#!/usr/bin/env bash
# Installs what fiatlux needs on Debian 12 when it is missing: a C/C++ toolchain, shaderc and
# glslang (static archives, linked by build.rs), the Vulkan loader, Mesa's lavapipe CPU driver,
# the validation layer, a font for the benchmark's plot labels, Python with venv (for the Python
# package), and a Rust toolchain (Debian's cargo is too old).
set -euo pipefail

# python3 and python3-venv build and test the Python package (python/).
packages=(build-essential libshaderc-dev libvulkan1 mesa-vulkan-drivers vulkan-validationlayers fonts-dejavu-core curl ca-certificates python3 python3-venv)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    echo "setup: installing ${missing[*]}" >&2
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

if ! command -v cargo >/dev/null 2>&1 && [ ! -x "$HOME/.cargo/bin/cargo" ]; then
    echo "setup: installing Rust with rustup" >&2
    curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal >&2
fi
