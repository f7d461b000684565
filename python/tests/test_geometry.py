"""The module's geometry and host support: the skin, the scenery meshes, point caches read back
by the PC2 layout, the Timeline, key paths set from Python and scene files written back."""

import os
import struct
from pathlib import Path

import numpy as np
import pytest

import anemone

SOURCE = Path(os.environ.get("ANEMONE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SCENES = SOURCE / "scenes"


def fig16():
    return anemone.World(anemone.load_scene(SCENES / "fig16-fish-pass.toml"))


def test_the_skin_rings_sit_on_their_nodes_and_follow_the_world():
    world = fig16()
    skin = anemone.Skin(world, ring_vertices=8)
    assert skin.positions.dtype == np.float32 and skin.positions.shape[1] == 3
    assert skin.triangles.max() < len(skin.positions)
    ranges = skin.fiber_ranges
    assert ranges.shape == (world.fiber_count, 4)
    assert ranges[-1, 0] + ranges[-1, 1] == len(skin.positions)
    # A tube's ring i (8 vertices from the fiber's first) is centred on node i.
    for _ in range(20):
        world.step()
    skin.update(world)
    nodes = world.positions()[world.fiber_offsets[3]:world.fiber_offsets[4]]
    first = ranges[3, 0]
    for node in (0, 5, 11):
        ring = skin.positions[first + 8 * node:first + 8 * node + 8]
        assert np.abs(ring.mean(axis=0) - nodes[node]).max() < 1e-4
    # The arrays are views of the skin: update() rewrites what they show.
    view = skin.positions
    before = view.copy()
    for _ in range(5):
        world.step()
    skin.update(world)
    assert np.abs(view - before).max() > 1e-3
    assert np.shares_memory(view, skin.positions)
    assert np.allclose(np.linalg.norm(skin.normals, axis=1), 1.0, atol=1e-5)


def test_scenery_meshes_have_the_terrain_rocks_and_fish_of_the_reef():
    world = anemone.World(anemone.load_scene(SCENES / "reef.toml"))
    terrain = anemone.terrain_mesh(world)
    assert terrain["positions"].shape[1] == 3 and terrain["triangles"].max() < len(
        terrain["positions"])
    rocks = anemone.rock_meshes(world)
    assert len(rocks) >= 1 and all(r["positions"].shape[1] == 3 for r in rocks)
    fish = anemone.fish_mesh(world, 0)
    extent = fish["positions"].max(axis=0) - fish["positions"].min(axis=0)
    assert extent[0] == pytest.approx(extent.max())  # nose along +x, its own frame
    assert anemone.terrain_mesh(fig16()) is None
    with pytest.raises(IndexError):
        anemone.fish_mesh(world, 99)


def read_pc2(path):
    data = Path(path).read_bytes()
    magic, version, count, start, rate, samples = struct.unpack("<12siiffi", data[:32])
    assert magic == b"POINTCACHE2\0" and version == 1
    frames = np.frombuffer(data[32:], dtype="<f4").reshape(samples, count, 3)
    return start, rate, frames


def test_a_point_cache_is_written_in_full_or_not_at_all(tmp_path):
    target = tmp_path / "cache.pc2"
    frames = [np.random.default_rng(k).normal(size=(5, 3)).astype(np.float32) for k in range(3)]
    writer = anemone.PointCacheWriter(target, 5, start_frame=1.0, sample_rate=1.0)
    for f in frames:
        writer.append(f)
    with pytest.raises(ValueError, match="wants 15"):
        writer.append(np.zeros((4, 3), dtype=np.float32))  # refused, and the cache goes on
    del writer  # never committed: nothing is left
    assert not target.exists() and list(tmp_path.iterdir()) == []
    writer = anemone.PointCacheWriter(target, 5, start_frame=1.0)
    for f in frames:
        writer.append(f)
    with pytest.raises(ValueError):
        writer.append(np.zeros((5, 2), dtype=np.float32))
    assert not target.exists()  # nothing before commit
    writer.commit()
    start, rate, read = read_pc2(target)
    assert (start, rate) == (1.0, 1.0) and np.array_equal(read, np.stack(frames))
    assert list(tmp_path.iterdir()) == [target]
    with pytest.raises(OSError):
        anemone.PointCacheWriter(tmp_path / "no-such-folder" / "x.pc2", 5)
    with pytest.raises(ValueError, match="2147483647"):
        anemone.PointCacheWriter(tmp_path / "huge.pc2", 2**31)


def test_the_timeline_scrubs_back_to_the_bits_of_a_straight_run():
    world, straight = fig16(), fig16()
    timeline = anemone.Timeline(interval=0.5)
    timeline.record(world)
    for _ in range(60):
        world.step()
        timeline.record(world)
    assert len(timeline) == 7  # t = 0, 0.5, ..., 3
    assert timeline.restore_before(world, 1.3)
    assert world.time == pytest.approx(1.0)
    for _ in range(6):
        world.step()
    for _ in range(26):
        straight.step()
    assert np.array_equal(world.positions(), straight.positions())
    timeline.drop_after(1.0)
    assert len(timeline) == 3


def test_a_path_set_frame_by_frame_moves_as_the_same_keys_in_a_file(tmp_path):
    still = (SCENES / "fig12-source.toml").read_text()
    keyed = still.replace(
        "position = [40.0, 0.0, 80.0]",
        'position = { keys = [[0.0, 40.0, 0.0, 80.0], [2.0, 40.0, 30.0, 80.0]], '
        'interpolation = "linear" }')
    assert keyed != still
    (tmp_path / "keyed.toml").write_text(keyed)
    (tmp_path / "still.toml").write_text(still)
    from_file = anemone.World(anemone.load_scene(tmp_path / "keyed.toml"))
    hosted = anemone.World(anemone.load_scene(tmp_path / "still.toml"))
    a, b = np.array([40.0, 0.0, 80.0]), np.array([40.0, 30.0, 80.0])
    for k in range(40):
        t0, t1 = 0.05 * k, 0.05 * (k + 1)
        hosted.field.set_center_path(0, [t0, t1], np.array([a + (b - a) * t0 / 2,
                                                            a + (b - a) * t1 / 2]))
        hosted.step()
        from_file.step()
    assert np.abs(hosted.positions() - from_file.positions()).max() < 1e-9
    with pytest.raises(ValueError, match="increase"):
        hosted.field.set_center_path(0, [1.0, 1.0], np.zeros((2, 3)))


def test_a_scene_written_back_keeps_the_edits(tmp_path):
    path = SCENES / "fig16-fish-pass.toml"
    scene = anemone.load_scene(path)
    world = anemone.World(scene)
    world.field.set_phi(0, 123.0)
    world.field.set_carrier_path(0, [0.0, 4.0], np.array([[0.0, 0.0, 50.0], [40.0, 0.0, 50.0]]))
    out = tmp_path / "edited.toml"
    out.write_text(anemone.rewrite_scene(path.read_text(), scene, world.field))
    edited = anemone.World(anemone.load_scene(out))
    assert edited.field.singularity(0)["phi"] == 123.0
    assert edited.field.carrier_pose(0, 2.0)["position"] == pytest.approx([20.0, 0.0, 50.0])
    assert edited.fiber_count == world.fiber_count
    stiff = scene.with_stiffness("", 2.0e5)
    assert anemone.World(stiff).fiber(0)["stiffness"] == 2.0e5
    assert world.fiber(0)["stiffness"] == 1.0e5


def test_a_world_described_in_python_equals_the_same_scene_file(tmp_path):
    (tmp_path / "described.toml").write_text('''
[terrain]
size = [1.0, 1.0]
cell_size = 0.05
amplitude = 0.03
seed = 3

[[rock]]
position = [0.3, 0.3, 0.0]
radius = 0.08

[[anemone]]
species = "actinia-fragacea"
position = [-0.1, 0.05, 0.0]
seed = 4

[[seagrass]]
size = [0.3, 0.3]
center = [0.2, -0.2, 0.0]
shoot_density = 60
seed = 2

[[carrier]]
name = "fish"
path = { keys = [[0.0, -0.4, 0.0, 0.15], [2.0, 0.4, 0.0, 0.15]], interpolation = "linear" }

[[singularity]]
kind = "hole"
carrier = "fish"
phi = 0.002
phi_max = 0.3

[[singularity]]
kind = "directional"
direction = [1.0, 0.0, 0.0]
phi = 0.05
''')
    from_file = anemone.World(anemone.load_scene(tmp_path / "described.toml"))
    desc = anemone.WorldDesc()
    desc.set_terrain(size=[1.0, 1.0], cell_size=0.05, amplitude=0.03, seed=3)
    desc.add_rock([0.3, 0.3, desc.ground_height(0.3, 0.3)], radius=0.08)
    made = desc.add_anemone("actinia-fragacea", [-0.1, 0.05, desc.ground_height(-0.1, 0.05)],
                            seed=4)
    assert made["foot"] == 0 and made["tentacle_count"] > 10
    assert desc.add_seagrass([0.3, 0.3], center=[0.2, -0.2, 0.0], shoot_density=60, seed=2) > 0
    fish = desc.field.add_carrier("fish", [0.0, 2.0], np.array([[-0.4, 0, 0.15], [0.4, 0, 0.15]]))
    desc.field.add_singularity("hole", phi=0.002, phi_max=0.3, carrier=fish)
    desc.field.add_singularity("directional", phi=0.05, axis=[1.0, 0.0, 0.0])
    built = anemone.World(desc)
    assert built.fiber_count == from_file.fiber_count and built.node_count == from_file.node_count
    assert np.array_equal(built.positions(), from_file.positions())
    for _ in range(20):
        built.step()
        from_file.step()
    assert np.array_equal(built.positions(), from_file.positions())
    assert np.abs(built.positions() - anemone.World(desc).positions()).max() > 1e-4


def test_hostile_descriptions_raise_instead_of_crashing():
    desc = anemone.WorldDesc()
    with pytest.raises(ValueError, match="unknown species"):
        desc.add_anemone("kraken", [0, 0, 0])
    with pytest.raises(ValueError, match="nodes in one world"):
        desc.add_seagrass([1e4, 1e4], shoot_density=1e5)
    with pytest.raises(ValueError, match="finite"):
        desc.add_rock([0, 0, 0], radius=float("nan"))
    with pytest.raises(ValueError, match="samples"):
        desc.set_terrain(size=[1e6, 1e6], cell_size=1e-3)
    with pytest.raises(ValueError):
        desc.field.add_singularity("source", carrier=3)
    assert set(anemone.species_names()) >= {"actinia-fragacea", "stomphia-coccinea"}


def test_marine_snow_drifts_along_the_field_in_its_box():
    world = anemone.World(anemone.load_scene(SCENES / "fig16-fish-pass.toml"))
    snow = anemone.MarineSnow(world, count=2000, seed=7)
    start = snow.positions
    low, high = (np.array(v) for v in snow.box)
    assert start.shape == (2000, 3)
    assert np.all(start >= low) and np.all(start < high)
    # A short step against the field's own velocities: the specks move by V dt to first order
    # (RK4 and Euler part by O(dt^2); tests/marine_snow_test.cpp checks the integration itself).
    dt = 1e-3
    snow.advance_to(world.field, dt)
    expected = start + dt * world.field.velocity(start, 0.0)
    stayed = np.all(np.abs(snow.positions - start) < 0.5 * (high - low), axis=1)  # not wrapped
    assert stayed.sum() > 1990
    moved = np.abs(snow.positions - start)[stayed].max()
    assert moved > 0.0
    assert np.abs(snow.positions - expected)[stayed].max() < 1e-2 * moved
    snow.advance_to(world.field, 2.0)
    assert np.all(snow.positions >= low) and np.all(snow.positions < high)
    with pytest.raises(ValueError):
        snow.advance_to(world.field, 3.0, max_step=0.0)


def test_an_anemone_takes_its_tentacles_in_cycles_or_by_the_papers_spiral():
    desc = anemone.WorldDesc()
    cycles = desc.add_anemone("actinia-fragacea", [0.0, 0.0, 0.0])  # the species' own: cycles
    spiral = desc.add_anemone("actinia-fragacea", [0.3, 0.0, 0.0], arrangement="spiral")
    assert cycles["tentacle_count"] == 175 and spiral["tentacle_count"] == 212
    # The first cycle's bases touch the rim: its tentacles' roots all lie at one radius.
    world = anemone.World(desc)
    offsets, positions = world.fiber_offsets, world.positions()
    roots = [positions[offsets[cycles["first_tentacle"] + k]] for k in range(20)]
    radii = [float(np.hypot(p[0], p[1])) for p in roots]
    assert max(radii) - min(radii) < 1e-9
    with pytest.raises(ValueError, match="arrangement"):
        desc.add_anemone("actinia-fragacea", [0.6, 0.0, 0.0], arrangement="rings")
