"""`anemone export -o X.glb` through Blender's own glTF importer: the scene stands upright (z up
in Blender, as the importer turns glTF's +Y up back), and every bone's head is its segment's
first node as simulated, at keys (--keys, frames at 20 fps: one per solver step) within the bound
that 16-bit rotations keep to, and at the solver step halfway between each and the next key. With
--segments-per-joint, each bone's head is the node it names."""

import sys
import time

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
started = time.perf_counter()
bpy.ops.import_scene.gltf(filepath=args["glb"], import_shading="SMOOTH")
import_seconds = time.perf_counter() - started

world = anemone.World(anemone.load_scene(args["scene"]))
offsets = world.fiber_offsets
lengths = {}  # rest length of the segment each bone is
rest = world.positions()


# KHR_mesh_quantization's 16-bit rotations: each component within half of 1/32767, so each
# joint's rotation within 2 / 32767 rad, and a joint m links up its chain within m times that
# (docs/decisions/0004-gltf-export.md). A chain restarts, keyed in world coordinates, every 64.
ROTATION_STEP = 2.0 / 32767.0


def quantization_bound(fiber, segment):
    """The stated bound on the head of `segment` (1-based) of `fiber`: the sum over the segments
    below it, m links from its chain's head, of m * ROTATION_STEP * their lengths."""
    first = offsets[fiber]
    bound = 0.0
    for s in range(1, segment):
        m = (s - 1) % 64 + 1
        bound += m * ROTATION_STEP * float(np.linalg.norm(rest[first + s] - rest[first + s - 1]))
    # plus float32's rounding of the coordinates themselves
    return bound + 1e-6 * max(1.0, float(np.linalg.norm(rest[first + segment - 1])))


def bone_errors(frame):
    """The largest |head - simulated node| over every bone at `frame`, absolute, relative to the
    bone's segment length, and relative to the quantization's bound, with the world stepped to
    that frame's time."""
    steps = round(frame * 20 / fps)  # the solver's 50 ms steps
    while round(world.time * 20) < steps:
        world.step()
    positions = world.positions()
    bpy.context.scene.frame_set(frame)
    absolute = relative = to_bound = 0.0
    bones = 0
    for obj in bpy.context.scene.objects:
        if obj.type != "ARMATURE":
            continue
        for bone in obj.pose.bones:
            # fiber_F_segment_S: a joint per segment, its head at the segment's first node;
            # fiber_F_node_N (--segments-per-joint): its head at node N
            _, fiber, kind, number = bone.name.split("_")
            fiber, number = int(fiber), int(number)
            node = offsets[fiber] + (number - 1 if kind == "segment" else number)
            below = node + 1 if node + 1 < offsets[fiber + 1] else node - 1
            length = float(np.linalg.norm(rest[below] - rest[node]))
            error = float(np.linalg.norm(np.array(obj.matrix_world @ bone.head) - positions[node]))
            absolute, relative = max(absolute, error), max(relative, error / length)
            if kind == "segment":
                to_bound = max(to_bound, error / quantization_bound(fiber, number))
            bones += 1
    return absolute, relative, to_bound, bones


keys, mids = {}, {}
started = time.perf_counter()
for frame in (int(f) for f in args["keys"].split(",")):
    keys[frame] = bone_errors(frame)[:3]
    mids[frame + 1] = bone_errors(frame + 1)[:3]  # a solver step halfway between two keys
result(bones=bone_errors(0)[3], keys=keys, mids=mids, import_seconds=import_seconds,
       armatures=sum(o.type == "ARMATURE" for o in bpy.context.scene.objects))
