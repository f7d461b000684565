"""The simulation behind a Blender scene: a World stepped frame by frame, its skin split into one
mesh per fiber group, and saved states so that scrubbing back restores instead of re-simulating.

Blender-free on purpose (no bpy here): the add-on's handlers ask a Session to go to a frame and
read back arrays; the tests drive a Session the same way without Blender.

Time: frame f is at t = (f - frame_start) / fps seconds. A frame advances the world by
round(1 / (fps * time_step)) solver steps (at least one); when 1 / fps is a whole number of time
steps, these are the solver's own steps, so a frame's shape is the same bits as `anemone simulate`
at that time.
"""

import numpy as np

import anemone


class FiberGroup:
    """The fibers of one kind (a species' tentacles, the seagrass blades): one Blender mesh."""

    def __init__(self, name, vertex_index, triangles, stiffness):
        self.name = name
        self.vertex_index = vertex_index  # rows of Skin.positions, in this mesh's vertex order
        self.triangles = triangles        # (t, 3) indices into vertex_index
        self.stiffness = stiffness        # K of its first fiber, N/m^(n+1)


def group_fibers(world, skin):
    """Splits the skin by World.fiber_groups, in the order groups first appear."""
    names = [g or "fibers" for g in world.fiber_groups]
    ranges = skin.fiber_ranges
    triangles = skin.triangles
    members = {}
    for fiber, name in enumerate(names):
        members.setdefault(name, []).append(fiber)
    groups = []
    local = np.empty(len(skin.positions), dtype=np.int64)
    for name, fibers in members.items():
        vertex_index = np.concatenate(
            [np.arange(ranges[f, 0], ranges[f, 0] + ranges[f, 1]) for f in fibers])
        local[vertex_index] = np.arange(len(vertex_index))
        tri = np.concatenate([triangles[ranges[f, 2] // 3:(ranges[f, 2] + ranges[f, 3]) // 3]
                              for f in fibers])
        groups.append(FiberGroup(name, vertex_index, local[tri].astype(np.int32),
                                 world.fiber(fibers[0])["stiffness"]))
    return groups


class Session:
    """One scene file simulated for one Blender scene."""

    def __init__(self, path, fps=None, frame_start=0, ring_vertices=8):
        self.path = str(path)
        with open(self.path, encoding="utf-8") as f:
            self.text = f.read()
        self.scene = anemone.load_scene(self.path)
        self.ring_vertices = ring_vertices
        self.world = anemone.World(self.scene)
        time_step = self.world.settings["time_step"]
        self.fps = fps if fps else max(1, round(1.0 / time_step))
        self.frame_start = frame_start
        self.frame_end = frame_start + round(self.scene.duration * self.fps)
        self.skin = anemone.Skin(self.world, ring_vertices)
        self.groups = group_fibers(self.world, self.skin)
        self.timeline = anemone.Timeline(interval=0.5)
        self.timeline.record(self.world)
        self.frame = frame_start
        # Edits made from Blender: {(singularity index, "phi" or "phi_max"): value}.
        self.overrides = {}

    # -- time ---------------------------------------------------------------------------------
    def time_of(self, frame):
        return (frame - self.frame_start) / self.fps

    def steps_per_frame(self):
        return max(1, round(1.0 / (self.fps * self.world.settings["time_step"])))

    # -- edits --------------------------------------------------------------------------------
    def set_singularity_value(self, index, what, value):
        """Phi or Phi_max of a singularity, from the next frame on."""
        if self.overrides.get((index, what)) == value:
            return
        self.overrides[(index, what)] = value
        getattr(self.world.field, "set_" + what)(index, value)
        self.timeline.drop_after(self.world.time)

    def set_group_stiffness(self, group, stiffness):
        """K of every fiber of a group, from the next frame on: the world is rebuilt from the
        edited scene and put back at its current state."""
        if group.stiffness == stiffness:
            return
        state = self.world.save_state()
        self.scene = self.scene.with_stiffness(group.name if group.name != "fibers" else "",
                                               stiffness)
        self.world = anemone.World(self.scene)
        self.world.restore_state(state)
        for (index, what), value in self.overrides.items():
            getattr(self.world.field, "set_" + what)(index, value)
        group.stiffness = stiffness
        self.timeline.drop_after(self.world.time)

    # -- stepping -----------------------------------------------------------------------------
    def go_to(self, frame, drivers=()):
        """Puts the world at `frame`: forward by simulating, back by restoring the latest saved
        state before it and simulating from there. `drivers` are what Blender moves: objects
        with a .apply(field, t0, t1, frame) that sets their singularity's or carrier's path
        for the frame from t0 to t1. Returns the frames simulated."""
        frame = max(frame, self.frame_start)
        moved = frame != self.frame
        if frame < self.frame:
            if not self.timeline.restore_before(self.world, self.time_of(frame)):
                raise RuntimeError("no saved state before frame %d" % frame)
            self.frame = self.frame_start + round(self.world.time * self.fps)
        simulated = 0
        while self.frame < frame:
            self.timeline.drop_after(self.world.time)
            self._advance(drivers)
            self.timeline.record(self.world)
            simulated += 1
        if moved:
            self.skin.update(self.world)
        return simulated

    def reset(self):
        """Back to t = 0 with the saved states dropped (after edits to keys)."""
        self.timeline.restore_before(self.world, 0.0)
        self.timeline.drop_after(0.0)
        self.frame = self.frame_start
        self.skin.update(self.world)

    def _advance(self, drivers):
        t0, t1 = self.time_of(self.frame), self.time_of(self.frame + 1)
        for driver in drivers:
            driver.apply(self.world.field, t0, t1, self.frame)
        steps = self.steps_per_frame()
        time_step = self.world.settings["time_step"]
        exact = abs(steps * time_step - (t1 - t0)) <= 1e-12 * max(1.0, t1)
        for _ in range(steps):
            if exact:
                self.world.step()
            else:
                self.world.step((t1 - t0) / steps)
        self.frame += 1

    # -- reading ------------------------------------------------------------------------------
    def group_positions(self, group):
        """The group's skin vertices now, (n, 3) float32, in its mesh's order."""
        return self.skin.positions[group.vertex_index]
