"""anemone: fibers animated in real time by a field of key-framed singularities.

Aliaga and Larboulette, "Physically Based Animation of Sea Anemones in Real-Time", SCCG 2009.
Units are SI and z is up, as in the scene files (docs/scene-format.md)."""

from ._anemone import (Diagnostic, Field, MarineSnow, PointCacheWriter, Scene, SimulationWriter, Skin,
                       Timeline, World, WorldDesc, WorldState, _load_scene, fish_mesh,
                       meadow_benchmark, rewrite_scene, rock_meshes, settings_table, species_names,
                       terrain_mesh)

from .bake import bake, bake_partition, merge_bake, partition, read_bake, read_simulation

__all__ = ["bake", "bake_partition", "merge_bake", "partition", "read_bake", "read_simulation",
           "Diagnostic", "Field", "MarineSnow", "PointCacheWriter", "Scene", "SceneError", "SimulationWriter",
           "Skin", "Timeline",
           "World", "WorldDesc", "WorldState", "species_names", "fish_mesh", "load_scene", "meadow_benchmark", "rewrite_scene",
           "rock_meshes", "settings_table", "terrain_mesh"]


class SceneError(Exception):
    """A scene file that cannot be used; `diagnostics` lists every problem found in it."""

    def __init__(self, path, diagnostics):
        self.path = str(path)
        self.diagnostics = list(diagnostics)
        lines = "\n".join(str(d) for d in self.diagnostics)
        super().__init__(f"{self.path}: the scene has errors:\n{lines}")


def load_scene(path, allow_unknown_keys=False, allow_outside_files=False):
    """Reads a scene file (TOML). Raises SceneError, with every diagnostic (file, line, column,
    key path, message), when the file has errors, or unknown keys unless allow_unknown_keys.
    Imported skeletons must lie in the scene's folder unless allow_outside_files."""
    scene, diagnostics, unknown_keys = _load_scene(str(path), allow_outside_files)
    if scene is None or (unknown_keys and not allow_unknown_keys):
        raise SceneError(path, diagnostics)
    return scene
