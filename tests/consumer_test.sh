#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds tests/consumer against
# it with find_package(monocap), and runs it.
set -euo pipefail
build_dir="$1"; source_dir="$2"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
cmake --install "$build_dir" --prefix "$tmp/prefix" > "$tmp/install.log"
test -f "$tmp/prefix/include/monocap/lifting/lifter.h"
test -f "$tmp/prefix/lib/cmake/monocap/monocapConfig.cmake" || test -f "$tmp/prefix/lib/x86_64-linux-gnu/cmake/monocap/monocapConfig.cmake"
cmake -S "$source_dir/tests/consumer" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log"
cmake --build "$tmp/build" -j2 > "$tmp/build.log"
"$tmp/build/consumer"
