"""`anemone export -o X.glb` through Blender's glTF importer: each material that reads an image
for its base colour, with the image's size and how much of it is greener than it is red (a
strawberry anemone's spots on its red column)."""

import bpy
import numpy as np

from common import arguments, result

args = arguments()
bpy.ops.wm.read_factory_settings(use_empty=True)
# Blender 3.4's importer still uses the name numpy 1.24 removed.
np.bool = bool
bpy.ops.import_scene.gltf(filepath=args["glb"])

textured = {}
for material in bpy.data.materials:
    if not material.use_nodes:
        continue
    for node in material.node_tree.nodes:
        if node.type != "BSDF_PRINCIPLED":
            continue
        for link in node.inputs["Base Color"].links:
            source = link.from_node
            if source.type != "TEX_IMAGE" or source.image is None:
                continue
            image = source.image
            pixels = np.empty(len(image.pixels), dtype=np.float32)
            image.pixels.foreach_get(pixels)
            rgba = pixels.reshape(-1, 4)
            textured[material.name] = {
                "size": list(image.size),
                "green": float(np.mean(rgba[:, 1] > rgba[:, 0])),
                "objects": sorted(o.name for o in bpy.data.objects
                                  if o.type == "MESH" and material.name in
                                  [s.material.name for s in o.material_slots if s.material]),
            }
result(textured=textured)
