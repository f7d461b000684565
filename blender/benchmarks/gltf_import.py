"""Benchmark (not a test): Blender's own glTF importer on an `anemone export` .glb, headless. The
import's wall time, the armatures and objects it made, and the playback rate over the clip
(scene.frame_set plus the depsgraph evaluation of every skinned mesh).

  anemone export scenes/reef.toml -o reef.glb --duration 4
  blender -b --factory-startup --python blender/benchmarks/gltf_import.py -- reef.glb [FRAMES]
"""

import sys
import time

import bpy
import numpy as np

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if not argv:
    sys.exit("usage: blender -b --factory-startup --python gltf_import.py -- FILE.glb [FRAMES]")
frames = int(argv[1]) if len(argv) > 1 else 24

bpy.ops.wm.read_factory_settings(use_empty=True)
np.bool = bool  # Blender 3.4's importer still uses the name numpy 1.24 removed
started = time.perf_counter()
bpy.ops.import_scene.gltf(filepath=argv[0], import_shading="SMOOTH")
imported = time.perf_counter() - started
objects = bpy.context.scene.objects
armatures = sum(o.type == "ARMATURE" for o in objects)
print(f"import {imported:.1f} s: {armatures} armatures, {len(objects)} objects")

scene = bpy.context.scene
started = time.perf_counter()
for frame in range(frames):
    scene.frame_set(frame)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    for obj in objects:
        if obj.type == "MESH":
            obj.evaluated_get(depsgraph).to_mesh()
            obj.evaluated_get(depsgraph).to_mesh_clear()
played = time.perf_counter() - started
print(f"playback {frames / played:.1f} frames/s over {frames} frames")
