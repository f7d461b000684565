"""An empty keyed by hand drives its singularity: import a scene whose Source stands still, key
the Source's empty from A (frame 0) to B (frame --frame) linearly, play, and compare every node
with a World run on the scene file whose Source has the same path as keys."""

import bpy
import numpy as np

from common import arguments, enable_addon, result

args = arguments()
bpy.ops.wm.read_factory_settings(use_empty=True)
enable_addon(args)
import anemone
import anemone_blender

frame = int(args["frame"])
a, b = [float(x) for x in args["from"].split(",")], [float(x) for x in args["to"].split(",")]
collection = anemone_blender.import_scene(bpy.context, args["still"])
scene = bpy.context.scene
empty = next(o for o in collection.objects if "anemone_singularity" in o)
for key_frame, location in ((0, a), (frame, b)):
    empty.location = location
    empty.keyframe_insert("location", frame=key_frame)
for curve in empty.animation_data.action.fcurves:
    for point in curve.keyframe_points:
        point.interpolation = "LINEAR"
scene.frame_set(frame)
driven = anemone_blender.session_of(scene).world.positions()

keyed = anemone.World(anemone.load_scene(args["keyed"]))
still = anemone.World(anemone.load_scene(args["still"]))
for _ in range(frame):
    keyed.step()
    still.step()
difference = float(np.abs(driven - keyed.positions()).max())
moved_by_path = float(np.abs(keyed.positions() - still.positions()).max())
result(difference=difference, moved_by_path=moved_by_path,
       empty_at_end=list(empty.matrix_world.translation))
