"""`anemone export -o X.glb` through Blender's own glTF importer: the scene stands upright (z up
in Blender, as the importer turns glTF's +Y up back), and every bone's head is its segment's
first node as simulated, at keys (--keys, frames at 20 fps: one per solver step) and at the solver
step halfway between each and the next key."""

import sys

import bpy
import numpy as np

from common import arguments, result

args = arguments()
sys.path.insert(0, args["module-path"])
import anemone

bpy.ops.wm.read_factory_settings(use_empty=True)
# Blender 3.4's importer still uses the name numpy 1.24 removed.
np.bool = bool
fps = int(args["fps"])
bpy.context.scene.render.fps = fps  # keys land on whole frames
bpy.ops.import_scene.gltf(filepath=args["glb"], import_shading="SMOOTH")

world = anemone.World(anemone.load_scene(args["scene"]))
offsets = world.fiber_offsets
lengths = {}  # rest length of the segment each bone is
rest = world.positions()


def bone_errors(frame):
    """The largest |head - simulated node| over every bone at `frame`, absolute and relative to
    the bone's segment length, with the world stepped to that frame's time."""
    steps = round(frame * 20 / fps)  # the solver's 50 ms steps
    while round(world.time * 20) < steps:
        world.step()
    positions = world.positions()
    bpy.context.scene.frame_set(frame)
    absolute = relative = 0.0
    bones = 0
    for obj in bpy.context.scene.objects:
        if obj.type != "ARMATURE":
            continue
        for bone in obj.pose.bones:
            _, fiber, _, segment = bone.name.split("_")
            node = offsets[int(fiber)] + int(segment) - 1
            length = float(np.linalg.norm(rest[node + 1] - rest[node]))
            error = float(np.linalg.norm(np.array(obj.matrix_world @ bone.head) - positions[node]))
            absolute, relative = max(absolute, error), max(relative, error / length)
            bones += 1
    return absolute, relative, bones


keys, mids = {}, {}
for frame in (int(f) for f in args["keys"].split(",")):
    keys[frame] = bone_errors(frame)[:2]
    mids[frame + 1] = bone_errors(frame + 1)[:2]  # a solver step halfway between two keys
result(bones=bone_errors(0)[2], keys=keys, mids=mids,
       armatures=sum(o.type == "ARMATURE" for o in bpy.context.scene.objects))
