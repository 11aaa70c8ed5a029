#!/usr/bin/env bash
# End to end: `monocap demo` lifts the arm spiral (metric skeleton) and
# writes poses.json and motion.bvh; three.js's BVHLoader (an independent BVH
# implementation) must give the same joint positions within 1 mm.
# Exit 77 (skipped) when Node.js or the pinned three package is missing.
set -euo pipefail
cli="$1"; source_dir="$2"
if ! command -v node > /dev/null; then echo "SKIP: node is not installed"; exit 77; fi
if [ ! -d "$source_dir/tools/bvh_check/node_modules/three" ]; then
  echo "SKIP: tools/bvh_check/node_modules/three missing (run scripts/install_deps.sh)"; exit 77
fi
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
"$cli" demo -o "$tmp/demo" > /dev/null
node "$source_dir/tools/bvh_check/check_bvh.mjs" "$tmp/demo/motion.bvh" "$tmp/demo/poses.json" --tol-m 0.001
"$cli" lift "$tmp/demo/keypoints.json" --skeleton "$tmp/demo/skeleton.json" --focal-px 850 -o "$tmp/lift" > /dev/null
node "$source_dir/tools/bvh_check/check_bvh.mjs" "$tmp/lift/motion.bvh" "$tmp/lift/poses.json" --tol-m 0.001
# Frames 200-209 absent from the input: the BVH fills them (metadata.bvh maps the frames).
python3 - "$tmp/demo/keypoints.json" "$tmp/sparse.json" <<'PY'
import json, sys
k = json.load(open(sys.argv[1]))
k["frames"] = [f for f in k["frames"] if not 200 <= f["index"] < 210]
json.dump(k, open(sys.argv[2], "w"))
PY
"$cli" lift "$tmp/sparse.json" --skeleton "$tmp/demo/skeleton.json" --focal-px 850 -o "$tmp/sparse" > /dev/null
node "$source_dir/tools/bvh_check/check_bvh.mjs" "$tmp/sparse/motion.bvh" "$tmp/sparse/poses.json" --tol-m 0.001
grep -q '^Frames: 300$' "$tmp/sparse/motion.bvh" || { echo "FAIL: the BVH should have 300 frames"; exit 1; }
