#!/usr/bin/env bash
# One command: install what is missing, build, run the built-in demo.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/install_deps.sh"
cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$here/build" -j"$(nproc)"
"$here/build/src/monocap/monocap" demo -o "$here/out/demo"
