"""Shared by the scripts that the Blender tests run inside `blender -b`: the paths the test
passes after `--`, the add-on enabled from the source tree, and a RESULT line for the test."""

import json
import sys


def arguments():
    """The script's arguments after Blender's `--`, as a dict of --name value pairs."""
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    return {argv[i].lstrip("-"): argv[i + 1] for i in range(0, len(argv) - 1, 2)}


def enable_addon(args):
    """Imports the anemone module from the build and enables the add-on from the sources."""
    sys.path.insert(0, args["module-path"])
    sys.path.insert(0, args["addon-path"])
    import addon_utils
    addon_utils.enable("anemone_blender", default_set=True, handle_error=_raise)


def _raise(error):
    raise error


def result(**values):
    print("RESULT " + json.dumps(values), flush=True)


def evaluated_vertices(obj):
    """The object's vertices after its modifiers, as an (n, 3) array."""
    import bpy
    import numpy as np
    depsgraph = bpy.context.evaluated_depsgraph_get()
    mesh = obj.evaluated_get(depsgraph).to_mesh()
    out = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", out)
    obj.evaluated_get(depsgraph).to_mesh_clear()
    return out.reshape(-1, 3)


def reference_groups(scene_path, steps):
    """The skin of each fiber group after `steps` solver steps, by the Python module alone."""
    import anemone
    from anemone_blender.session import group_fibers
    world = anemone.World(anemone.load_scene(scene_path))
    for _ in range(steps):
        world.step()
    skin = anemone.Skin(world)
    return {g.name: skin.positions[g.vertex_index].copy() for g in group_fibers(world, skin)}
