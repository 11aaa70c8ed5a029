#!/usr/bin/env bash
# End to end: the BVH files `monocap` writes, imported by Blender itself
# (File > Import > Motion Capture with the settings docs/bvh.md gives), put
# every joint where poses.json says, within 1 mm, at the file's frame rate:
#   1. `monocap demo` (the arm spiral, metric skeleton);
#   2. `monocap lift` of the demo's keypoints with the left wrist missing in
#      frames 100-119, the performer missing in frames 150-154 (the BVH
#      holds the last estimate there; poses.json marks them invalid) and
#      frames 200-209 absent (the BVH fills them: 300 frames, in time);
#   3. `monocap track` of a 60-frame synthetic spiral (`monocap synth`);
#   4. with ../shared/data: `monocap lift` of CMU 131_02 (a walk toward the
#      camera: the root moves) projected at 60 fps.
# The demo's motion through tools/blender/import_bvh.py, saved as a .blend,
# holds the motion alone at the file's frames and rate. Then a joint moved by
# 5 mm must fail the check (it can fail).
# Exit 77 (skipped) when Blender is not installed.
set -euo pipefail
cli="$1"; source_dir="$2"
if ! command -v blender > /dev/null; then
  echo "SKIP: blender is not installed (Debian's blender package; scripts/install_deps.sh)"; exit 77
fi
check="$source_dir/tools/blender/check_bvh.py"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
run_check() {  # motion.bvh poses.json
  blender --background --factory-startup --python-exit-code 2 --python "$check" -- "$1" "$2" \
    --tol-m 0.001 > "$tmp/blender.log" 2>&1 && rc=0 || rc=$?
  grep -E '^(Blender .* BVH import|check_bvh)' "$tmp/blender.log" || tail -20 "$tmp/blender.log"
  return $rc
}

"$cli" demo -o "$tmp/demo" > /dev/null
run_check "$tmp/demo/motion.bvh" "$tmp/demo/poses.json"

python3 - "$tmp/demo/keypoints.json" "$tmp/gaps.json" <<'PY'
import json, sys
k = json.load(open(sys.argv[1]))
for f in k["frames"]:
    if 100 <= f["index"] < 120:
        f["joints"].pop("left_wrist", None)
    if 150 <= f["index"] < 155:
        f["joints"] = {}
# Frames 200-209 absent (a detector's files missing): the BVH fills them.
k["frames"] = [f for f in k["frames"] if not 200 <= f["index"] < 210]
json.dump(k, open(sys.argv[2], "w"))
PY
"$cli" lift "$tmp/gaps.json" --skeleton "$tmp/demo/skeleton.json" --focal-px 850 -o "$tmp/gaps" > /dev/null
python3 - "$tmp/gaps/poses.json" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))["frames"]
assert not f[110]["joints"]["left_wrist"]["valid"], "left wrist of frame 110 should be invalid"
assert not f[152]["joints"]["pelvis"]["valid"], "pelvis of frame 152 should be invalid"
assert len(f) == 290 and f[200]["index"] == 210, "frames 200-209 should be absent"
PY
run_check "$tmp/gaps/motion.bvh" "$tmp/gaps/poses.json"

"$cli" synth --spiral --frames 60 -o "$tmp/synth" > /dev/null
"$cli" track "$tmp/synth/video.mp4" --init "$tmp/synth/init.json" --focal-px 850 --no-overlay \
  -o "$tmp/track" > /dev/null 2>&1
run_check "$tmp/track/motion.bvh" "$tmp/track/poses.json"

cmu="$source_dir/../shared/data/mocap/cmu_131/131_02.bvh"
if [ -f "$cmu" ]; then
  "$cli" project "$cmu" --fps 60 --noise-px 1 -o "$tmp/cmu" > /dev/null
  "$cli" lift "$tmp/cmu/keypoints.json" --skeleton "$tmp/cmu/skeleton.json" --focal-px 850 \
    -o "$tmp/cmu_lift" > /dev/null
  run_check "$tmp/cmu_lift/motion.bvh" "$tmp/cmu_lift/poses.json"
else
  echo "note: $cmu absent (../shared/data), the CMU walk is not checked"
fi

# tools/blender/import_bvh.py: the motion alone in a saved .blend, the
# scene's range and rate the file's.
blender --background --factory-startup --python-exit-code 2 \
  --python "$source_dir/tools/blender/import_bvh.py" -- "$tmp/demo/motion.bvh" \
  --save "$tmp/demo.blend" > "$tmp/import.log" 2>&1 || { cat "$tmp/import.log"; exit 1; }
grep '^import_bvh' "$tmp/import.log"
blender --background "$tmp/demo.blend" --python-exit-code 2 --python-expr '
import bpy, sys
s = bpy.context.scene
objs = [(o.name, o.type) for o in bpy.data.objects]
print("saved:", objs, s.frame_start, s.frame_end, s.render.fps / s.render.fps_base)
sys.exit(0 if objs == [("motion", "ARMATURE")] and (s.frame_start, s.frame_end) == (1, 300)
         and abs(s.render.fps / s.render.fps_base - 30) < 1e-6 else 1)' > "$tmp/saved.log" 2>&1 ||
  { cat "$tmp/saved.log"; echo "FAIL: the saved .blend is not the motion alone, frames 1-300 at 30 fps"; exit 1; }
grep '^saved:' "$tmp/saved.log"

# The check can fail: a joint 5 mm off in poses.json.
python3 - "$tmp/demo/poses.json" "$tmp/moved.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
p["frames"][3]["joints"]["left_elbow"]["camera"][2] += 0.005
json.dump(p, open(sys.argv[2], "w"))
PY
if run_check "$tmp/demo/motion.bvh" "$tmp/moved.json"; then
  echo "FAIL: a joint moved by 5 mm passed the check"; exit 1
fi
echo "ok: Blender imports every BVH where poses.json puts the joints"
