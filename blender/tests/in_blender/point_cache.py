"""`anemone export -o X.pc2` played by Blender's own importers: the OBJ mesh (z up, as written)
with a Mesh Cache modifier reading the PC2; frame --frame against the Python module's skin
after the same number of solver steps, and the playback rate over the cache."""

import time

import bpy
import numpy as np

from common import arguments, evaluated_vertices, result

args = arguments()
bpy.ops.wm.read_factory_settings(use_empty=True)
sys_path = args["module-path"]
import sys
sys.path.insert(0, sys_path)
import anemone

bpy.ops.wm.obj_import(filepath=args["obj"], forward_axis="Y", up_axis="Z")
obj = bpy.context.selected_objects[0]
modifier = obj.modifiers.new("cache", "MESH_CACHE")
modifier.cache_format = "PC2"
modifier.filepath = args["pc2"]
scene = bpy.context.scene
frame = int(args["frame"])
scene.frame_set(frame)
played = evaluated_vertices(obj)

world = anemone.World(anemone.load_scene(args["scene"]))
rest = anemone.Skin(world).positions.copy()
for _ in range(frame * int(args["steps-per-frame"])):
    world.step()
skin = anemone.Skin(world)
assert len(played) == len(skin.positions), (len(played), len(skin.positions))

frames = int(args["frames"])
started = time.perf_counter()
for f in range(frames):
    scene.frame_set(f)
    evaluated_vertices(obj)
playback_fps = frames / (time.perf_counter() - started)
result(worst=float(np.abs(played - skin.positions).max()),
       moved=float(np.abs(skin.positions - rest).max()), vertices=len(played),
       playback_fps=playback_fps)
