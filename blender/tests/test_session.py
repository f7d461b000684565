"""The add-on's simulation behind a Blender scene (session.py has no bpy): edits of K and Phi
take effect from the next frame, and scrubbing back after them restores instead of re-running."""

import importlib.util
import os
from pathlib import Path

import numpy as np
import pytest

import anemone

SOURCE = Path(os.environ.get("ANEMONE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
# The file alone: the package's __init__ needs bpy.
_spec = importlib.util.spec_from_file_location(
    "anemone_blender_session", SOURCE / "blender" / "anemone_blender" / "session.py")
_session = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_session)
Session = _session.Session

FIG16 = SOURCE / "scenes" / "fig16-fish-pass.toml"


def test_a_stiffer_group_bends_less_from_the_next_frame_on():
    plain, stiff = Session(FIG16), Session(FIG16)
    plain.go_to(20)
    stiff.go_to(20)
    assert np.array_equal(plain.world.positions(), stiff.world.positions())
    group = stiff.groups[0]
    stiff.set_group_stiffness(group, 10.0 * group.stiffness)
    assert stiff.world.fiber(0)["stiffness"] == pytest.approx(10.0 * plain.groups[0].stiffness)
    assert np.array_equal(plain.world.positions(), stiff.world.positions())  # not yet
    plain.go_to(40)
    stiff.go_to(40)
    rest = anemone.World(anemone.load_scene(FIG16)).positions()
    bend = lambda s: np.abs(s.world.positions() - rest).max()  # noqa: E731
    assert bend(stiff) < 0.9 * bend(plain)


def test_a_phi_edit_changes_the_motion_and_scrubbing_back_restores():
    session, reference = Session(FIG16), Session(FIG16)
    session.go_to(10)
    hole = anemone.World(anemone.load_scene(FIG16)).field.singularity_names.index("tang-hole")
    session.set_singularity_value(hole, "phi", 0.0)
    session.go_to(40)
    reference.go_to(40)
    assert np.abs(session.world.positions() - reference.world.positions()).max() > 1e-3
    at40 = session.world.positions()
    session.go_to(30)  # back: a saved state, then forward with the edit still in force
    session.go_to(40)
    assert np.array_equal(session.world.positions(), at40)
    assert session.frame == 40 and session.time_of(40) == pytest.approx(2.0)
