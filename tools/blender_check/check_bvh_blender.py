# Independent check of a monocap BVH export with Blender's own importer.
#
# Usage (Blender 3.x, Debian's `blender` package, no display needed):
#   blender --background --factory-startup --python check_bvh_blender.py -- \
#       motion.bvh poses.json [--tol-m 0.001]
#
# Imports the BVH with File > Import > Motion Capture's defaults as
# docs/bvh.md tells users to (Scale 1, Forward -Z, Up Y, rotation "Native"),
# then, for every frame, sets the scene to it and reads the world position of
# the head of each pose bone named like one of monocap's 16 joints (Blender
# makes one bone per BVH joint, its head at the joint). These are converted
# from Blender's axes (X right, Y away from the camera, Z up, as the import
# settings map the BVH's base frame) to monocap's camera axes (x right, y
# down, z forward): camera = (x, -z, y). They are compared with poses.json
# frames[i].joints[name].camera where that joint is valid, in the file's
# units (metres for a metric skeleton).
#
# It also checks what an animator sees after the import: the armature has
# the BVH's frame count as its action's range, and the scene's frame rate is
# the file's (Update Scene FPS).
#
# Exit codes: 0 all within tolerance, 1 some joint above it (or nothing to
# compare), 2 bad usage or input (unreadable file, import failed, frame count
# mismatch, missing bone).

import json
import math
import sys

import bpy

JOINTS = [
    "pelvis", "chest", "neck_base", "right_shoulder", "right_elbow", "right_wrist",
    "left_shoulder", "left_elbow", "left_wrist", "right_hip", "right_knee", "right_ankle",
    "left_hip", "left_knee", "left_ankle", "head",
]


def fail(message):
    print(f"check_bvh_blender: {message}", file=sys.stderr)
    sys.exit(2)


def parse_args(argv):
    usage = "usage: blender -b --python check_bvh_blender.py -- motion.bvh poses.json [--tol-m 0.001]"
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
            print(usage)
            sys.exit(0)
        else:
            positional.append(argv[i])
        i += 1
    if len(positional) != 2:
        fail(usage)
    return positional[0], positional[1], tolerance


def bvh_frame_rate(path):
    # "Frame Time: 0.0333333" in the MOTION section.
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.strip().lower().startswith("frame time:"):
                return 1.0 / float(line.split(":", 1)[1])
    fail(f"{path}: no Frame Time line")


def allow_rU_mode():
    # Debian 12's Blender 3.4.1 runs on the system's Python 3.11, where the
    # BVH importer's open(file_path, 'rU') raises "invalid mode: 'rU'" (the
    # mode was removed in 3.11; Blender's own builds bundle 3.10). The
    # importer's module gets an open() that reads 'rU' as 'r', which is what
    # it meant; nothing else of the importer is touched.
    import builtins
    from io_anim_bvh import import_bvh

    def open_text(file, mode="r", *args, **kwargs):
        return builtins.open(file, "r" if mode == "rU" else mode, *args, **kwargs)

    import_bvh.open = open_text


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    bvh_path, poses_path, tolerance = parse_args(argv)
    try:
        with open(poses_path, encoding="utf-8") as f:
            poses = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"cannot read {poses_path}: {e}")
    if not isinstance(poses, dict) or not isinstance(poses.get("frames"), list):
        fail(f'{poses_path}: no "frames" array')
    try:
        fps = bvh_frame_rate(bvh_path)
    except (OSError, ValueError) as e:
        fail(f"cannot read {bvh_path}: {e}")

    allow_rU_mode()
    scene = bpy.context.scene
    try:
        result = bpy.ops.import_anim.bvh(
            filepath=bvh_path, global_scale=1.0, axis_forward="-Z", axis_up="Y",
            rotate_mode="NATIVE", frame_start=1, use_fps_scale=False,
            update_scene_fps=True, update_scene_duration=True)
    except RuntimeError as e:
        fail(f"Blender could not import {bvh_path}: {e}")
    if "FINISHED" not in result:
        fail(f"Blender could not import {bvh_path}: {result}")
    arm = next((o for o in scene.objects if o.type == "ARMATURE"), None)
    if arm is None:
        fail(f"{bvh_path}: the import made no armature")
    for name in JOINTS:
        if name not in arm.pose.bones:
            fail(f"{bvh_path}: no bone named {name}")

    action = arm.animation_data.action if arm.animation_data else None
    num_frames = len(poses["frames"])
    if action is None:
        fail(f"{bvh_path}: the import made no action")
    first, last = (int(round(v)) for v in action.frame_range)
    bvh_frames = last - first + 1
    if num_frames > 1 and bvh_frames != num_frames:
        fail(f"{bvh_path} imports as {bvh_frames} frames but {poses_path} has {num_frames}")
    scene_fps = scene.render.fps / scene.render.fps_base
    fps_ok = abs(scene_fps - fps) <= 1e-3 * fps

    max_error = 0.0
    worst = "none"
    compared = 0
    for i in range(num_frames):
        scene.frame_set(first + i)
        joints = poses["frames"][i].get("joints") or {}
        for name in JOINTS:
            expected = joints.get(name)
            if not expected or expected.get("valid") is False or not isinstance(expected.get("camera"), list):
                continue
            head = arm.matrix_world @ arm.pose.bones[name].head
            got = (head.x, -head.z, head.y)
            error = math.dist(got, expected["camera"])
            compared += 1
            if not (error <= max_error):
                max_error = error
                worst = f"frame {i} joint {name}"
    ok = compared > 0 and max_error <= tolerance and fps_ok
    if compared == 0:
        print("check_bvh_blender: no valid joint to compare", file=sys.stderr)
    if not fps_ok:
        print(f"check_bvh_blender: scene frame rate {scene_fps:g} after the import, "
              f"the file's is {fps:g}", file=sys.stderr)
    print(f"Blender {bpy.app.version_string} BVH import: {num_frames} frames at {scene_fps:g} fps, "
          f"{compared} joint positions compared, max error {max_error:.3e} ({worst}), "
          f"tolerance {tolerance}: {'ok' if ok else 'FAILED'}")
    sys.stdout.flush()
    sys.exit(0 if ok else 1)


main()
