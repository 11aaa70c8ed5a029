#!/usr/bin/env bash
# The library example examples/lift_keypoints.cc (LiftToFiles with the
# default options) writes the same poses.json, poses.csv and motion.bvh as
# `monocap lift` with its defaults, on keypoints projected from the arm
# spiral with 1 px of noise: the API alone does what the command does.
set -euo pipefail
cli="$1"; example="$2"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
"$cli" demo -o "$tmp/demo" > /dev/null
"$cli" lift "$tmp/demo/keypoints.json" --focal-px 850 -o "$tmp/cli" > /dev/null
"$example" "$tmp/demo/keypoints.json" 850 "$tmp/api" > /dev/null
for f in poses.json poses.csv motion.bvh; do
  cmp "$tmp/cli/$f" "$tmp/api/$f" || { echo "FAIL: $f differs"; exit 1; }
done
echo "lift_keypoints example matches monocap lift"
