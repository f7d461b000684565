"""The Python module against the command-line program and the C++ library: run by ctest
(python_module) with PYTHONPATH at the built package, ANEMONE_CLI and ANEMONE_SOURCE_DIR set."""

import copy
import os
import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

import anemone

SOURCE = Path(os.environ.get("ANEMONE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CLI = os.environ.get("ANEMONE_CLI", str(SOURCE / "build/release/apps/anemone/anemone"))
SCENES = SOURCE / "scenes"


def simulate_csv(scene, steps):
    """Node positions after `steps` steps, as `anemone simulate` writes them (fiber, node order)."""
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "run.csv"
        subprocess.run([CLI, "simulate", str(scene), "-n", str(steps), "--every", str(steps),
                        "-o", str(out)], check=True, capture_output=True)
        rows = np.loadtxt(out, delimiter=",", skiprows=1)
    last = rows[rows[:, 0] == steps]
    order = np.lexsort((last[:, 3], last[:, 2]))  # by fiber, then node
    return last[order][:, 4:7]


@pytest.mark.parametrize("name", ["fig12-source.toml", "fig16-fish-pass.toml"])
def test_positions_equal_the_command_line_run(name):
    world = anemone.World(anemone.load_scene(SCENES / name))
    for _ in range(40):
        report = world.step()
    assert report["ok"]
    assert report["time"] == pytest.approx(2.0)
    expected = simulate_csv(SCENES / name, 40)
    got = world.positions()
    assert got.shape == (world.node_count, 3)
    scale = np.abs(expected).max()
    assert np.abs(got - expected).max() <= 1e-12 * scale


def test_the_field_equals_the_command_line_field():
    scene = SCENES / "fig16-fish-pass.toml"
    rng = np.random.default_rng(3)
    points = rng.uniform(-200.0, 200.0, size=(64, 3))
    text = "\n".join(" ".join(f"{c:.17g}" for c in p) for p in points) + "\n"
    printed = subprocess.run([CLI, "field", str(scene), "--time", "1.5"], input=text,
                             capture_output=True, text=True, check=True).stdout
    expected = np.array([[float(v) for v in line.split()] for line in printed.splitlines()])
    world = anemone.World(anemone.load_scene(scene))
    got = world.field.velocity(points, 1.5)
    assert got.shape == (64, 3)
    np.testing.assert_array_equal(got, expected)  # 17 digits round-trip a double


def test_a_bad_scene_raises_scene_error_at_its_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[scene]\nname = \"bad\"\n\n[[fiber]]\nnodes = [[0, 0, 0], [0, 0, 1]]\n"
                   "radius = -1.0\n")
    with pytest.raises(anemone.SceneError) as caught:
        anemone.load_scene(bad)
    errors = [d for d in caught.value.diagnostics if d.is_error]
    assert errors, caught.value
    assert errors[0].line == 6
    assert errors[0].key_path.startswith("fiber[0].radius")
    assert "bad.toml:6" in str(caught.value)


def test_unknown_keys_raise_unless_allowed(tmp_path):
    typo = tmp_path / "typo.toml"
    typo.write_text("[scene]\nnmae = \"typo\"\n")
    with pytest.raises(anemone.SceneError) as caught:
        anemone.load_scene(typo)
    assert any("nmae" in d.key_path or "nmae" in d.message for d in caught.value.diagnostics)
    assert anemone.load_scene(typo, allow_unknown_keys=True).fiber_count == 0


def test_a_world_built_from_numpy_matches_the_scene_built_in_cpp():
    from_scene = anemone.World(anemone.load_scene(SCENES / "fig12-source.toml"))
    built = anemone.World(density=1000.0)
    nodes = np.zeros((22, 3))
    nodes[:, 2] = 5.0 * np.arange(22)
    built.add_fiber(nodes, 4.0 * 0.94 ** np.arange(22), stiffness=1e5, exponent=2.0)
    built.field.add_singularity("source", center=(40.0, 0.0, 80.0), phi=1e4, phi_max=10.0)
    for _ in range(40):
        from_scene.step()
        built.step()
    a, b = from_scene.positions(), built.positions()
    assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max()
    assert np.abs(a[-1, 0]) > 1.0  # the Source has bent it


def test_save_and_restore_give_the_bits_of_an_uninterrupted_run():
    scene = anemone.load_scene(SCENES / "fig16-fish-pass.toml")
    straight, scrubbed = anemone.World(scene), anemone.World(scene)
    straight.run(20)
    scrubbed.run(20)
    saved = scrubbed.save_state()
    assert saved.time == pytest.approx(1.0)
    scrubbed.run(17)
    scrubbed.restore_state(saved)
    twin = copy.deepcopy(scrubbed)
    a, b, c = straight.run(20, every=5), scrubbed.run(20, every=5), twin.run(20, every=5)
    assert a.shape == (4, straight.node_count, 3)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)


def test_a_host_moves_a_singularity_between_steps():
    world = anemone.World(anemone.load_scene(SCENES / "fig12-source.toml"))
    index = world.field.singularity_names.index("source")
    world.step()
    near = world.positions()[-1].copy()
    world.field.set_center(index, (400.0, 0.0, 80.0))  # far away: the fiber springs back
    for _ in range(40):
        world.step()
    assert abs(world.positions()[-1, 0]) < abs(near[0])
    assert world.field.center_at(index, world.time) == [400.0, 0.0, 80.0]


def test_bulk_reads_have_their_shapes_and_units():
    world = anemone.World(anemone.load_scene(SCENES / "fig01-fish-over-anemones.toml"))
    world.step()
    offsets = world.fiber_offsets
    assert offsets[0] == 0 and offsets[-1] == world.node_count
    assert len(offsets) == world.fiber_count + 1
    assert world.transmitted_moments().shape == (world.node_count,)
    assert world.root_forces().shape == (world.fiber_count, 3)
    frames = world.frames()
    assert frames.shape == (world.node_count, 3, 3)
    np.testing.assert_allclose(np.einsum("nij,nkj->nik", frames, frames),
                               np.broadcast_to(np.eye(3), frames.shape), atol=1e-9)
    assert world.instruction_set in ("baseline", "avx2", "avx512")
    assert world.settings["mode"] == "paper"


def test_errors_from_cpp_are_exceptions():
    world = anemone.World()
    with pytest.raises(ValueError):
        world.add_fiber(np.zeros((3, 3)), np.ones(3))  # collapsed segments
    with pytest.raises(ValueError):
        anemone.World(mode="sideways")
    with pytest.raises(ValueError):
        world.step(-1.0)
    with pytest.raises(IndexError):
        world.field.set_phi(5, 1.0)


def test_positions_can_be_read_into_one_reused_array():
    world = anemone.World(anemone.load_scene(SCENES / "fig16-fish-pass.toml"))
    out = np.empty((world.node_count, 3))
    for _ in range(3):
        world.step()
        assert world.positions(out=out) is out
        assert np.array_equal(out, world.positions())
    for wrong in (np.empty((world.node_count, 3), dtype=np.float32),
                  np.empty((world.node_count + 1, 3)), np.empty((3, world.node_count)).T):
        with pytest.raises(ValueError, match="out must be"):
            world.positions(out=wrong)


def test_world_settings_take_ints_and_refuse_what_a_scene_file_refuses():
    world = anemone.World(density=1000, relaxation=1, time_step=1, gravity=[0, 0, 0],
                          bending="beam")
    assert world.settings["density"] == 1000.0 and world.settings["bending"] == "beam"
    for bad, message in [(dict(relaxation=1.5), "relaxation: 1.5 is out of range (0, 1]"),
                         (dict(substeps=0), "substeps: 0 is out of range [1, 10000]"),
                         (dict(bending="elastic"), "bending: expected"),
                         (dict(gravity=[0, 0]), "gravity")]:
        for build in (anemone.World, anemone.WorldDesc):
            with pytest.raises(ValueError, match=re.escape(message)):
                build(**bad)
