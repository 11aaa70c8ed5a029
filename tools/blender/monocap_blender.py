# What the Blender scripts beside this file share: importing a monocap BVH
# the way docs/bvh.md tells users to.
#
# Axes: the BVH's base frame is x right, y up, z toward the camera; with
# Forward -Z and Up Y, Blender's (x, y, z) is monocap's camera (x, z, -y):
# the camera at the origin, the performer in front of it along +Y. Units:
# the file's (metres for a metric skeleton), Scale 1.

import builtins
import os
import sys

import bpy

# monocap's 16 joints; Blender makes one bone per BVH joint, its head at
# the joint.
JOINTS = [
    "pelvis", "chest", "neck_base", "right_shoulder", "right_elbow", "right_wrist",
    "left_shoulder", "left_elbow", "left_wrist", "right_hip", "right_knee", "right_ankle",
    "left_hip", "left_knee", "left_ankle", "head",
]


class BvhImportFailed(Exception):
    """The file could not be imported (the message says why)."""


def allow_rU_mode():
    # Debian 12's Blender 3.4.1 runs on the system's Python 3.11, where the
    # BVH importer's open(file_path, 'rU') raises "invalid mode: 'rU'" (the
    # mode was removed in 3.11; Blender's own builds bundle 3.10). The
    # importer's module gets an open() that reads 'rU' as 'r', which is what
    # it meant; nothing else of the importer is touched.
    from io_anim_bvh import import_bvh

    def open_text(file, mode="r", *args, **kwargs):
        return builtins.open(file, "r" if mode == "rU" else mode, *args, **kwargs)

    import_bvh.open = open_text


def bvh_frame_rate(path):
    """The file's frame rate, from its "Frame Time:" line."""
    try:
        with open(path, encoding="utf-8") as f:
            for line in f:
                if line.strip().lower().startswith("frame time:"):
                    return 1.0 / float(line.split(":", 1)[1])
    except (OSError, ValueError, ZeroDivisionError) as e:
        raise BvhImportFailed(f"cannot read {path}: {e}")
    raise BvhImportFailed(f"{path}: no Frame Time line")


def import_motion(path):
    """Imports `path` with File > Import > Motion Capture's settings from
    docs/bvh.md (Scale 1, Forward -Z, Up Y, Native rotations, the scene's
    frame rate and range set from the file, starting at frame 1). Returns
    the armature object; raises BvhImportFailed with the reason."""
    bvh_frame_rate(path)  # readable, with a frame time
    allow_rU_mode()
    scene = bpy.context.scene
    try:
        result = bpy.ops.import_anim.bvh(
            filepath=path, global_scale=1.0, axis_forward="-Z", axis_up="Y",
            rotate_mode="NATIVE", frame_start=1, use_fps_scale=False,
            update_scene_fps=True, update_scene_duration=True)
    except RuntimeError as e:
        raise BvhImportFailed(f"Blender could not import {path}: {e}")
    if "FINISHED" not in result:
        raise BvhImportFailed(f"Blender could not import {path}: {result}")
    arm = bpy.context.view_layer.objects.active
    if arm is None or arm.type != "ARMATURE":
        arm = next((o for o in scene.objects if o.type == "ARMATURE"), None)
    if arm is None:
        raise BvhImportFailed(f"{path}: the import made no armature")
    missing = [name for name in JOINTS if name not in arm.pose.bones]
    if missing:
        raise BvhImportFailed(f"{path}: no bone named {missing[0]} (not a monocap export?)")
    if not arm.animation_data or not arm.animation_data.action:
        raise BvhImportFailed(f"{path}: the import made no action")
    arm.name = os.path.splitext(os.path.basename(path))[0]
    return arm


def fail(tool, message):
    """Exit 2 (bad usage or input) with `tool: message` on stderr."""
    print(f"{tool}: {message}", file=sys.stderr)
    sys.exit(2)


def script_args(sys_argv):
    """The arguments after Blender's "--"."""
    return sys_argv[sys_argv.index("--") + 1:] if "--" in sys_argv else []
