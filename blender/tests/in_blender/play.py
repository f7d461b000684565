"""Imports a scene, plays to a frame, scrubs back, and compares the fiber meshes with the Python
module's skin at the same times; optionally renders the frame with Workbench."""

import time

import bpy
import numpy as np

from common import arguments, enable_addon, evaluated_vertices, reference_groups, result

args = arguments()
bpy.ops.wm.read_factory_settings(use_empty=True)
enable_addon(args)
import anemone_blender

started = time.perf_counter()
collection = anemone_blender.import_scene(bpy.context, args["scene"])
import_seconds = time.perf_counter() - started
frame, back = int(args["frame"]), int(args["back"])
scene = bpy.context.scene


def worst_difference(steps):
    reference = reference_groups(args["scene"], steps)
    objects = {o["anemone_group"]: o for o in collection.objects if "anemone_group" in o}
    assert set(objects) == set(reference), (sorted(objects), sorted(reference))
    return max(float(np.abs(evaluated_vertices(objects[name]) - reference[name]).max())
               for name in reference)


started = time.perf_counter()
scene.frame_set(frame)
play_seconds = time.perf_counter() - started
forward = worst_difference(frame)
moved = float(np.abs(evaluated_vertices(next(o for o in collection.objects if "anemone_group" in o))
                     - reference_groups(args["scene"], 0)[next(
                         o for o in collection.objects if "anemone_group" in o)["anemone_group"]]
                     ).max())
session = anemone_blender.session_of(scene)
started = time.perf_counter()
scene.frame_set(back)
back_simulated = session.frame - session.frame_start
scrub_seconds = time.perf_counter() - started
backward = worst_difference(back)

rendered = None
if "render" in args:
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.shading.light = "STUDIO"
    scene.display.shading.color_type = "VERTEX"
    scene.render.resolution_x, scene.render.resolution_y = 960, 540
    scene.render.filepath = args["render"]
    scene.frame_set(frame)
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(args["render"])
    pixels = np.array(image.pixels[:]).reshape(image.size[1], image.size[0], 4)[:, :, :3]
    rendered = {"std": float(pixels.std()), "width": image.size[0], "height": image.size[1]}

result(objects=len(collection.objects), mesh_objects=sum(o.type == "MESH" for o in collection.objects),
       vertices=sum(len(o.data.vertices) for o in collection.objects if o.type == "MESH"),
       forward=forward, backward=backward, moved=moved, import_seconds=import_seconds,
       play_seconds=play_seconds, scrub_seconds=scrub_seconds, rendered=rendered,
       fps=scene.render.fps, frame_end=scene.frame_end)
