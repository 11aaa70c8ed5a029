#!/usr/bin/env bash
# Installs what monocap needs on Debian 12 (bookworm), only what is missing.
# Build: cmake, g++, Eigen, nlohmann-json, CLI11, toml++, OpenCV (+contrib, for
# video and tracking); tests: GoogleTest, Google Benchmark, Node.js + npm
# (the independent three.js BVH check), clang and its sanitizer and libFuzzer
# runtime (the sanitizer build and fuzz/), GNU time (bench/memory_bench.sh),
# Xvfb and xdotool (the marking window's test drives a real window),
# Chromium (the report page's test runs its script in a real browser),
# Blender (its own BVH importer reads our exports in a test, no display).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev nlohmann-json3-dev libcli11-dev libtomlplusplus-dev
  libopencv-dev libopencv-contrib-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nodejs npm
  clang libclang-rt-14-dev time
  xvfb xdotool chromium
  blender
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# A machine that already has Node.js from elsewhere (with npm bundled) needs no Debian npm.
if command -v node >/dev/null && command -v npm >/dev/null; then
  missing=("${missing[@]/nodejs}"); missing=("${missing[@]/npm}")
fi
missing=($(printf '%s\n' "${missing[@]}" | grep -v '^$' || true))
if ((${#missing[@]})); then
  echo "install_deps: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install_deps: all Debian packages present"
fi
# Browser-side/Node test tooling (three.js BVHLoader), pinned by package-lock.json.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -f "$here/tools/bvh_check/package-lock.json" ] && [ ! -d "$here/tools/bvh_check/node_modules/three" ]; then
  (cd "$here/tools/bvh_check" && npm ci --no-audit --no-fund --loglevel=error)
fi
