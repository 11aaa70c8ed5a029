# Independent check of a monocap BVH export with Blender's own importer.
#
# Usage (Blender 3.x, Debian's `blender` package, no display needed):
#   blender --background --factory-startup --python-exit-code 2 \
#       --python tools/blender/check_bvh.py -- motion.bvh poses.json [--tol-m 0.001]
#
# Imports the BVH as docs/bvh.md tells users to (monocap_blender.py: Scale 1,
# Forward -Z, Up Y, Native rotations), then, for every frame, sets the scene
# to it and reads the world position of the head of each pose bone named
# like one of monocap's 16 joints. These are converted from Blender's axes
# to monocap's camera axes, camera = (x, -z, y), and compared with
# poses.json frames[i].joints[name].camera where that joint is valid, in the
# file's units (metres for a metric skeleton). It also checks what an
# animator sees after the import: the action spans the file's frames and
# the scene plays at the file's frame rate.
#
# Exit codes: 0 all within tolerance, 1 some joint above it (or nothing to
# compare), 2 bad usage or input (unreadable file, import failed, frame count
# mismatch, missing bone).

import json
import math
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import monocap_blender as mb  # noqa: E402

USAGE = ("usage: blender -b --python tools/blender/check_bvh.py -- motion.bvh poses.json "
         "[--tol-m 0.001]")


def fail(message):
    mb.fail("check_bvh", message)


def parse_args(argv):
    positional = []
    tolerance = 0.001
    i = 0
    while i < len(argv):
        if argv[i] == "--tol-m":
            i += 1
            try:
                tolerance = float(argv[i])
            except (IndexError, ValueError):
                fail("--tol-m needs a non-negative number")
            if not (tolerance >= 0 and math.isfinite(tolerance)):
                fail("--tol-m needs a non-negative number")
        elif argv[i] in ("-h", "--help"):
            print(USAGE)
            sys.exit(0)
        else:
            positional.append(argv[i])
        i += 1
    if len(positional) != 2:
        fail(USAGE)
    return positional[0], positional[1], tolerance


def main():
    bvh_path, poses_path, tolerance = parse_args(mb.script_args(sys.argv))
    try:
        with open(poses_path, encoding="utf-8") as f:
            poses = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"cannot read {poses_path}: {e}")
    if not isinstance(poses, dict) or not isinstance(poses.get("frames"), list):
        fail(f'{poses_path}: no "frames" array')
    try:
        fps = mb.bvh_frame_rate(bvh_path)
        arm = mb.import_motion(bvh_path)
    except mb.BvhImportFailed as e:
        fail(str(e))

    scene = bpy.context.scene
    num_frames = len(poses["frames"])
    first, last = (int(round(v)) for v in arm.animation_data.action.frame_range)
    bvh_frames = last - first + 1
    # Which BVH frame each poses.json frame is (metadata.bvh: the BVH fills
    # the frames absent from the input, so frame k is index first_index + k).
    timeline = (poses.get("metadata") or {}).get("bvh") or {}
    expected_frames = timeline.get("frames", num_frames)
    if timeline.get("gaps_filled"):
        base = timeline.get("first_index", 0)
        bvh_frame_of = [f["index"] - base for f in poses["frames"]]
    else:
        bvh_frame_of = list(range(num_frames))
    # (A one-frame action's range is two frames wide in Blender.)
    if expected_frames > 1 and bvh_frames != expected_frames:
        fail(f"{bvh_path} imports as {bvh_frames} frames but {poses_path} says {expected_frames}")
    scene_fps = scene.render.fps / scene.render.fps_base
    fps_ok = abs(scene_fps - fps) <= 1e-3 * fps

    max_error = 0.0
    worst = "none"
    compared = 0
    for i in range(num_frames):
        scene.frame_set(first + bvh_frame_of[i])
        joints = poses["frames"][i].get("joints") or {}
        for name in mb.JOINTS:
            expected = joints.get(name)
            if (not expected or expected.get("valid") is False or
                    not isinstance(expected.get("camera"), list)):
                continue
            head = arm.matrix_world @ arm.pose.bones[name].head
            error = math.dist((head.x, -head.z, head.y), expected["camera"])
            compared += 1
            if not (error <= max_error):
                max_error = error
                worst = f"frame {i} joint {name}"
    ok = compared > 0 and max_error <= tolerance and fps_ok
    if compared == 0:
        print("check_bvh: no valid joint to compare", file=sys.stderr)
    if not fps_ok:
        print(f"check_bvh: scene frame rate {scene_fps:g} after the import, "
              f"the file's is {fps:g}", file=sys.stderr)
    print(f"Blender {bpy.app.version_string} BVH import: {bvh_frames} frames at {scene_fps:g} fps, "
          f"{compared} joint positions compared, max error {max_error:.3e} ({worst}), "
          f"tolerance {tolerance}: {'ok' if ok else 'FAILED'}")
    sys.stdout.flush()
    sys.exit(0 if ok else 1)


main()
