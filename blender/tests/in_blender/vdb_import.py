"""`anemone export-field -o X.vdb` in Blender's own VDB importer (a Volume object): the grids it
finds, their type, each grid's voxel-to-object matrix and the object's bounds."""

import bpy

from common import arguments, result

args = arguments()
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.object.volume_import(filepath=args["vdb"])
volume = bpy.context.active_object
assert volume is not None and volume.type == "VOLUME", volume
assert volume.data.grids.load(), "Blender could not load the file's grids"
grids = [{"name": g.name, "type": g.data_type, "channels": g.channels,
          "matrix": [list(row) for row in g.matrix_object]} for g in volume.data.grids]
corners = [list(corner) for corner in volume.bound_box]
result(grids=grids, low=[min(c[a] for c in corners) for a in range(3)],
       high=[max(c[a] for c in corners) for a in range(3)])
