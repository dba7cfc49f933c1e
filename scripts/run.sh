#!/usr/bin/env bash
# Sets up the machine if needed, then runs the fiatlux CLI (release build) with the arguments.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export PATH="$HOME/.cargo/bin:$PATH"
exec cargo run --quiet --release -- "$@"
