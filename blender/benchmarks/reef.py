"""Benchmark (not a test): the reef in Blender, headless. Import time; live playback (the
add-on simulating each frame); bake time; and playback of the bake (Mesh Cache modifiers),
as frames per second of scene.frame_set plus the depsgraph evaluation of every mesh, which is
what the viewport waits for before it draws (drawing itself needs a display and is not timed).

  blender -b --factory-startup --python blender/benchmarks/reef.py -- [SCENE] [FRAMES]
"""

import os
import sys
import tempfile
import time

import addon_utils
import bpy

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
here = os.path.dirname(os.path.abspath(__file__))
scene_path = argv[0] if argv else os.path.join(here, "..", "..", "scenes", "reef.toml")
frames = int(argv[1]) if len(argv) > 1 else 48

bpy.ops.wm.read_factory_settings(use_empty=True)
addon_utils.enable("anemone_blender", default_set=True)
import anemone_blender


def evaluate_all():
    depsgraph = bpy.context.evaluated_depsgraph_get()
    for obj in bpy.context.scene.objects:
        if obj.type == "MESH":
            obj.evaluated_get(depsgraph).to_mesh()
            obj.evaluated_get(depsgraph).to_mesh_clear()


def play(count):
    scene = bpy.context.scene
    started = time.perf_counter()
    for f in range(1, count + 1):
        scene.frame_set(f)
        evaluate_all()
    return count / (time.perf_counter() - started)


started = time.perf_counter()
collection = anemone_blender.import_scene(bpy.context, scene_path)
import_seconds = time.perf_counter() - started
meshes = [o for o in collection.objects if o.type == "MESH"]
vertices = sum(len(o.data.vertices) for o in meshes)
live_fps = play(frames)
folder = tempfile.mkdtemp(prefix="anemone-bench-")
bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "reef.blend"))
bpy.context.scene.frame_end = frames
started = time.perf_counter()
bpy.ops.anemone.bake()
bake_seconds = time.perf_counter() - started
bpy.context.scene.frame_set(0)
baked_fps = play(frames)
print("BENCH scene=%s objects=%d meshes=%d vertices=%d import_s=%.2f live_fps=%.1f "
      "bake_s=%.1f (%d frames) baked_fps=%.1f" % (
          os.path.basename(scene_path), len(collection.objects), len(meshes), vertices,
          import_seconds, live_fps, bake_seconds, frames + 1, baked_fps))
