"""Bakes an imported scene into a saved .blend (Mesh Cache modifiers on PC2 files beside it) and
writes the Python module's skin at --frame for the check after reopening."""

import bpy
import numpy as np

from common import arguments, enable_addon, reference_groups, result

args = arguments()
bpy.ops.wm.read_factory_settings(use_empty=True)
enable_addon(args)
import anemone_blender

collection = anemone_blender.import_scene(bpy.context, args["scene"])
bpy.ops.wm.save_as_mainfile(filepath=args["blend"])
bpy.context.scene.frame_end = int(args["frame"]) + 5  # bake only what the check needs
result_ops = bpy.ops.anemone.bake()
assert result_ops == {"FINISHED"}, result_ops
bpy.ops.wm.save_mainfile()
reference = reference_groups(args["scene"], int(args["frame"]))
np.savez(args["reference"], **reference)
result(groups=sorted(reference), baked=bool(bpy.context.scene.get("anemone_baked")))
