# Imports an anemone .glb into Blender (3.4, `blender -b`) and reports what came in, then checks
# that the animation plays: a fiber's tip vertex moves between the first and a later frame.
#   blender -b --factory-startup --python-exit-code 1 --python tools/gltf/blender_check.py -- FILE.glb
import sys

import bpy
import numpy

numpy.bool = bool  # Blender 3.4's glTF importer still uses np.bool, which numpy 1.24 removed

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
actions = list(bpy.data.actions)
vertices = sum(len(o.data.vertices) for o in meshes)
end = max(a.frame_range[1] for a in actions)
print(f"RESULT meshes={len(meshes)} armatures={len(armatures)} actions={len(actions)} "
      f"vertices={vertices} frames=0..{end:g}")

fiber = next(o for o in meshes if o.find_armature() is not None)
def tip(frame):
    bpy.context.scene.frame_set(frame)
    evaluated = fiber.evaluated_get(bpy.context.evaluated_depsgraph_get())
    return (evaluated.matrix_world @ evaluated.data.vertices[-1].co).copy()
start, later = tip(0), tip(int(end))
moved = (later - start).length
print(f"RESULT tip of {fiber.name} moved {moved:.4g} between frame 0 and {int(end)}")
if not meshes or not actions or moved <= 0.0:
    sys.exit(1)
