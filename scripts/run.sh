#!/usr/bin/env bash
# Sets up the machine if needed, then runs the fiatlux CLI (release build) with the arguments.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export PATH="$HOME/.cargo/bin:$PATH"
# The command line is the workspace member fiatlux-cli (cli/); its binary is `fiatlux`.
exec cargo run --quiet --release --package fiatlux-cli --bin fiatlux -- "$@"
