"""Keys the fish of a scene along a new path and edits a Phi in Blender, then exports the scene
file back; the test checks it with `anemone check` and the Python module."""

import bpy

from common import arguments, enable_addon, result

args = arguments()
bpy.ops.wm.read_factory_settings(use_empty=True)
enable_addon(args)
import anemone_blender

collection = anemone_blender.import_scene(bpy.context, args["scene"])
fish = next(o for o in collection.objects if "anemone_carrier" in o)
for key_frame, location in ((0, (-100.0, -20.0, 60.0)), (100, (100.0, 20.0, 60.0))):
    fish.location = location
    fish.keyframe_insert("location", frame=key_frame)
hole = next(o for o in collection.objects if o.get("kind") == "hole")
hole["phi"] = 2.0 * hole["phi"]
bpy.context.scene.frame_set(10)
result_ops = bpy.ops.anemone.export_scene(filepath=args["out"])
assert result_ops == {"FINISHED"}, result_ops
result(phi=hole["phi"], hole=hole.name, fish=fish.name)
