"""Opened with a baked .blend and without the add-on: the fiber meshes at --frame, as the Mesh
Cache modifiers play them, against the reference the bake wrote; and a Workbench render."""

import addon_utils
import bpy
import numpy as np

from common import arguments, evaluated_vertices, result

args = arguments()
assert not addon_utils.check("anemone_blender")[1], "the add-on must not be enabled here"
scene = bpy.context.scene
scene.frame_set(int(args["frame"]))
reference = np.load(args["reference"])
worst, caches = 0.0, 0
for obj in scene.objects:
    if "anemone_group" not in obj:
        continue
    assert any(m.type == "MESH_CACHE" for m in obj.modifiers), obj.name
    caches += 1
    worst = max(worst, float(np.abs(evaluated_vertices(obj) - reference[obj["anemone_group"]]).max()))
scene.render.engine = "BLENDER_WORKBENCH"
scene.display.shading.color_type = "VERTEX"
scene.render.resolution_x, scene.render.resolution_y = 640, 360
scene.render.filepath = args["render"]
bpy.ops.render.render(write_still=True)
image = bpy.data.images.load(args["render"])
pixels = np.array(image.pixels[:]).reshape(image.size[1], image.size[0], 4)[:, :, :3]
result(worst=worst, caches=caches, groups=len(reference.files), std=float(pixels.std()))
