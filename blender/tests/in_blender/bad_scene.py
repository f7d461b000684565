"""A bad scene file through the import operator: Blender reports the error with its line and
goes on (the script continues and prints its result)."""

import bpy

from common import arguments, enable_addon, result

args = arguments()
bpy.ops.wm.read_factory_settings(use_empty=True)
enable_addon(args)
try:
    bpy.ops.anemone.import_scene(filepath=args["scene"])
    raised = ""
except RuntimeError as error:  # an operator's ERROR report raises here in background mode
    raised = str(error)
result(raised=raised, objects=len(bpy.data.objects))
