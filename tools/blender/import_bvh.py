# Opens a monocap BVH in Blender, imported as docs/bvh.md says (Scale 1,
# Forward -Z, Up Y, Native rotations, the scene's frame rate and range from
# the file), with the view set to see the body as the video did. Also works
# around Debian 12's Blender 3.4.1, whose BVH importer fails on Python 3.11
# ("invalid mode: 'rU'") when used from the File menu.
#
#   blender --python tools/blender/import_bvh.py -- motion.bvh
#       (opens Blender with the motion loaded; play it with Space)
#   blender --background --python tools/blender/import_bvh.py -- motion.bvh --save motion.blend
#       (no window: writes a .blend file to open later or elsewhere)
#   --keep-scene: import into the start-up scene (or the .blend given to
#       Blender before --python) instead of an empty one.
#
# Axes: Blender's (x, y, z) is monocap's camera (x, z, -y): the camera at
# the origin, the performer in front of it along +Y, facing -Y when they
# faced the camera; the front view (Numpad 1) shows the video's picture.
# Exit codes (with --background): 0 done, 2 bad usage or the import failed.

import math
import os
import sys

import bpy
from mathutils import Quaternion, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import monocap_blender as mb  # noqa: E402

USAGE = ("usage: blender [--background] --python tools/blender/import_bvh.py -- motion.bvh "
         "[--save out.blend] [--keep-scene]")


def fail(message):
    mb.fail("import_bvh", message)


def body_bounds(arm, scene):
    """The box around the joints over (a sample of) the motion's frames."""
    lo = Vector((float("inf"),) * 3)
    hi = -lo
    first, last = scene.frame_start, scene.frame_end
    step = max(1, (last - first) // 50)
    for f in range(first, last + 1, step):
        scene.frame_set(f)
        for name in mb.JOINTS:
            p = arm.matrix_world @ arm.pose.bones[name].head
            lo = Vector(map(min, lo, p))
            hi = Vector(map(max, hi, p))
    scene.frame_set(first)
    return lo, hi


def main():
    args = mb.script_args(sys.argv)
    save = None
    keep_scene = False
    positional = []
    i = 0
    while i < len(args):
        if args[i] == "--save":
            if i + 1 >= len(args):
                fail("--save needs a .blend path")
            save = args[i + 1]
            i += 1
        elif args[i] == "--keep-scene":
            keep_scene = True
        elif args[i] in ("-h", "--help"):
            print(USAGE)
            sys.exit(0)
        else:
            positional.append(args[i])
        i += 1
    if len(positional) != 1:
        fail(USAGE)
    if save is not None and not save.endswith(".blend"):
        fail(f"--save {save}: expected a path ending in .blend")

    if not keep_scene:
        # The start-up scene's cube, light and camera are not the video's.
        for obj in list(bpy.context.scene.objects):
            bpy.data.objects.remove(obj, do_unlink=True)
    try:
        arm = mb.import_motion(os.path.abspath(positional[0]))
    except mb.BvhImportFailed as e:
        fail(str(e))
    scene = bpy.context.scene
    if not keep_scene:
        # The importer sets the end one frame past the motion's last
        # (frame_start + count); the scene is the motion's alone here.
        first, last = (int(round(v)) for v in arm.animation_data.action.frame_range)
        scene.frame_start, scene.frame_end = first, last
    scene.frame_set(scene.frame_start)
    fps = scene.render.fps / scene.render.fps_base
    frames = scene.frame_end - scene.frame_start + 1
    print(f"import_bvh: {positional[0]}: armature '{arm.name}', {frames} frames at {fps:g} fps")

    if not bpy.app.background:
        # Look as the camera did: the front view, centred on the body's
        # joints over the motion (the armature's own bounds are its rest
        # pose at the origin, not where the motion puts it).
        lo, hi = body_bounds(arm, scene)
        for window in bpy.context.window_manager.windows:
            for area in window.screen.areas:
                if area.type != "VIEW_3D":
                    continue
                region = next((r for r in area.regions if r.type == "WINDOW"), None)
                if region is None:
                    continue
                r3d = area.spaces.active.region_3d
                r3d.view_rotation = Quaternion((1, 0, 0), math.pi / 2)  # the front view
                r3d.view_perspective = "ORTHO"
                r3d.view_location = (lo + hi) / 2
                r3d.view_distance = 1.6 * max(hi.x - lo.x, hi.z - lo.z, 0.5)
    if save is not None:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(save))
        print(f"import_bvh: wrote {save}")


main()
