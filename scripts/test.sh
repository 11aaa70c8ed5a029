#!/usr/bin/env bash
# One command: install what is missing, build, run every test (the unit and
# integration tests, the installed-package consumer test, the three.js BVH
# check, and the sanitizer build).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="$(nproc)"
"$here/scripts/install_deps.sh"
cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$here/build" -j"$jobs"
(cd "$here/build" && ctest --output-on-failure -j"$jobs")
# The built-in demo must run end to end.
"$here/build/src/monocap/monocap" demo -o "$here/build/demo-check" > /dev/null
echo "test.sh: all tests passed"
