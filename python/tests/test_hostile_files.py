"""The module's file readers and writers under hostile input: the command line's rules (regular
files only, confined to their folder, counts that match the data), bad arguments as ValueError,
failed I/O as OSError, temporaries nobody can steer, and a module still usable afterwards."""

import json
import os

import numpy as np
import pytest

import anemone


def write_recording(path, node_counts, frames=2):
    writer = anemone.SimulationWriter(path, node_counts, frames, 0.05)
    nodes = sum(node_counts)
    for k in range(frames):
        writer.frame(k, 0.05 * k, np.full((nodes, 3), float(k)))
    writer.commit()


def write_bake(folder, fibers_per_shard=((0,), (1,))):
    folder.mkdir()
    shards = []
    for k, fibers in enumerate(fibers_per_shard):
        write_recording(folder / f"shard-{k}.bin", [3] * len(fibers))
        shards.append({"file": f"shard-{k}.bin", "fibers": list(fibers)})
    fiber_count = sum(len(f) for f in fibers_per_shard)
    manifest = {"format": "anemone-bake", "version": 1, "fiber_count": fiber_count,
                "node_count": 3 * fiber_count, "time_step": 0.05, "steps": 1, "every": 1,
                "frame_count": 2, "shards": shards}
    (folder / "manifest.json").write_text(json.dumps(manifest))
    return manifest


@pytest.mark.parametrize("counts", [[-5], [0], [3, -1], [100001], [-(2**31)]])
def test_a_writer_refuses_impossible_node_counts_and_the_module_goes_on(tmp_path, counts):
    with pytest.raises(ValueError, match="a fiber has 1 to 100000 nodes"):
        anemone.SimulationWriter(tmp_path / "x.bin", counts, 2, 0.05)
    assert list(tmp_path.iterdir()) == []
    write_recording(tmp_path / "ok.bin", [3, 4])
    assert anemone.read_simulation(tmp_path / "ok.bin")["positions"].shape == (2, 7, 3)


def test_a_failed_write_raises_oserror_and_a_wrong_frame_valueerror(tmp_path):
    with pytest.raises(OSError):
        anemone.SimulationWriter(tmp_path / "missing" / "x.bin", [3], 1, 0.05)
    writer = anemone.SimulationWriter(tmp_path / "x.bin", [3], 1, 0.05)
    with pytest.raises(ValueError, match="2 nodes for a recording of 3"):
        writer.frame(0, 0.0, np.zeros((2, 3)))


def test_a_writers_temporary_is_not_at_a_name_anyone_can_guess(tmp_path):
    victim = tmp_path / "victim"
    victim.write_text("precious")
    # The old scheme's name: a link planted there must not be followed.
    os.symlink(victim, tmp_path / f"out.bin.tmp-{os.getpid()}.0")
    writer = anemone.SimulationWriter(tmp_path / "out.bin", [3], 1, 0.05)
    names = sorted(p.name for p in tmp_path.iterdir())
    temporaries = [n for n in names if n.startswith("out.bin.tmp-") and not n.endswith(".0")]
    assert len(temporaries) == 1 and str(os.getpid()) not in temporaries[0]
    writer.frame(0, 0.0, np.zeros((3, 3)))
    writer.commit()
    assert victim.read_text() == "precious"
    assert anemone.read_simulation(tmp_path / "out.bin")["positions"].shape == (1, 3, 3)


def test_read_simulation_refuses_counts_that_do_not_match_and_never_blocks(tmp_path):
    write_recording(tmp_path / "good.bin", [3, 4])
    data = bytearray((tmp_path / "good.bin").read_bytes())
    data[40:44] = (5).to_bytes(4, "little")  # fiber 0 now claims 5 nodes: 9 in all, not 7
    (tmp_path / "counts.bin").write_bytes(bytes(data))
    with pytest.raises(ValueError, match="node counts add up to 9"):
        anemone.read_simulation(tmp_path / "counts.bin")
    data = bytearray((tmp_path / "good.bin").read_bytes())
    data[12:16] = (2**31).to_bytes(4, "little")  # 2^31 fibers
    (tmp_path / "fibers.bin").write_bytes(bytes(data))
    with pytest.raises(ValueError, match="more than its"):
        anemone.read_simulation(tmp_path / "fibers.bin")
    os.mkfifo(tmp_path / "fifo.bin")
    with pytest.raises(ValueError, match="not a regular file"):
        anemone.read_simulation(tmp_path / "fifo.bin")  # opening it does not wait for a writer
    (tmp_path / "short.bin").write_bytes(b"ANEMSIM\0")
    with pytest.raises(ValueError, match="shorter than the 40-byte header"):
        anemone.read_simulation(tmp_path / "short.bin")


def test_read_bake_stays_in_its_folder_and_checks_its_shards(tmp_path):
    manifest = write_bake(tmp_path / "bake")
    steps, times, positions = anemone.read_bake(tmp_path / "bake")
    assert positions.shape == (2, 6, 3)

    def refused(change, match):
        folder = tmp_path / f"bake-{len(list(tmp_path.iterdir()))}"
        write_bake(folder)
        edited = json.loads(json.dumps(manifest))
        change(edited, folder)
        (folder / "manifest.json").write_text(json.dumps(edited))
        with pytest.raises(ValueError, match=match):
            anemone.read_bake(folder)

    outside = str(tmp_path / "bake" / "shard-0.bin")
    refused(lambda m, f: m["shards"][0].update(file=outside), "plain file name")
    refused(lambda m, f: m["shards"][0].update(file="../bake/shard-0.bin"), "plain file name")
    refused(lambda m, f: m["shards"][1].update(fibers=[0]), "in two shards")
    refused(lambda m, f: m["shards"][1].update(fibers=[1, 2]), "out of range")
    refused(lambda m, f: m.update(frame_count=3), "the manifest announces 3")

    def other_fibers(m, f):  # a shard of two fibers listed as one
        write_recording(f / "shard-1.bin", [3, 3])
    refused(other_fibers, "lists 1 fibers")
    fifo_bake = tmp_path / "fifo-bake"
    fifo_bake.mkdir()
    os.mkfifo(fifo_bake / "manifest.json")
    with pytest.raises(ValueError, match="not a regular file"):
        anemone.read_bake(fifo_bake)


def test_merge_bake_never_overwrites_its_own_inputs(tmp_path):
    write_bake(tmp_path / "bake")
    before = (tmp_path / "bake" / "shard-0.bin").read_bytes()
    for victim in ("shard-0.bin", "manifest.json"):
        with pytest.raises(ValueError, match="the bake's own"):
            anemone.merge_bake(tmp_path / "bake", tmp_path / "bake" / victim)
    assert (tmp_path / "bake" / "shard-0.bin").read_bytes() == before
    anemone.merge_bake(tmp_path / "bake", tmp_path / "merged.bin")
    assert anemone.read_simulation(tmp_path / "merged.bin")["positions"].shape == (2, 6, 3)


def test_every_entry_point_holds_fibres_to_the_loaders_bounds():
    desc = anemone.WorldDesc()
    nodes = np.array([[0, 0, 0], [0, 0, 0.1], [0, 0, 0.2]], dtype=float)
    radii = np.full(3, 0.01)
    with pytest.raises(ValueError, match="exponent n must be >= 0 and <= 64"):
        desc.add_fiber(nodes, radii, stiffness=1.0, exponent=65.0)
    many = np.zeros((100001, 3))
    many[:, 2] = np.arange(100001) * 1e-3
    with pytest.raises(ValueError, match="at most 100000 nodes"):
        desc.add_fiber(many, np.full(100001, 0.01), stiffness=1.0)
    assert desc.add_fiber(nodes, radii, stiffness=1.0, exponent=64.0) == 0  # still usable


@pytest.mark.parametrize("arguments", [{"threads": 10**6}, {"threads": -1}, {"blades": 0},
                                       {"nodes": 1}, {"nodes": 1001}, {"fish": -1}])
def test_counts_the_command_line_refuses_are_refused_here_too(arguments):
    with pytest.raises(ValueError):
        anemone.meadow_benchmark(**{"blades": 10, **arguments})
    scene = anemone.load_scene(anemone_scene("fig12-hole.toml"))
    if "threads" in arguments:
        with pytest.raises(ValueError, match="threads"):
            anemone.World(scene, threads=arguments["threads"])
    assert anemone.World(scene).fiber_count == 1


def anemone_scene(name):
    source = os.environ.get("ANEMONE_SOURCE_DIR",
                            os.path.join(os.path.dirname(__file__), "..", ".."))
    return os.path.join(source, "scenes", name)


def test_a_skin_refuses_a_world_of_other_fibres_and_ring_counts_that_wrap():
    world = anemone.World(anemone.load_scene(anemone_scene("fig12-hole.toml")))
    skin = anemone.Skin(world)
    other = anemone.World(anemone.load_scene(anemone_scene("fig12-group.toml")))
    with pytest.raises(ValueError, match="other fibers"):
        skin.update(other)
    for ring_vertices in (2, 1025, 2**31 - 1):
        with pytest.raises(ValueError, match="ringVertices must be 3 to 1024"):
            anemone.Skin(world, ring_vertices)
    skin.update(world)  # still usable
    assert len(skin.positions) > 0


def test_rewrite_scene_keeps_the_loaders_nesting_limit():
    scene = anemone.load_scene(anemone_scene("fig12-hole.toml"))
    deep = "a" + ".a" * 1_000_000 + " = 1\n"
    with pytest.raises(ValueError, match="nests more than 64 levels"):
        anemone.rewrite_scene(deep, scene)
    header = "[" + ".".join(["h"] * 1_000_000) + "]\n"
    with pytest.raises(ValueError, match="nests more than 64 levels"):
        anemone.rewrite_scene(header, scene)


def test_a_long_run_stops_at_ctrl_c_and_the_module_goes_on(tmp_path):
    import subprocess
    import sys
    import time
    script = tmp_path / "long.py"
    script.write_text(
        "import anemone, sys\n"
        f"world = anemone.World(anemone.load_scene({anemone_scene('fig12-hole.toml')!r}))\n"
        "print('ready', flush=True)\n"
        "try:\n"
        "    world.run(10**12, every=10**12)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted at', world.time > 0, flush=True)\n"
        "    world.step()\n"
        "    print('usable', flush=True)\n")
    process = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True,
                               env=os.environ)
    assert process.stdout.readline().strip() == "ready"
    time.sleep(0.5)
    started = time.monotonic()
    process.send_signal(2)  # SIGINT, as Ctrl-C
    out, _ = process.communicate(timeout=30)
    assert process.returncode == 0, out
    assert "interrupted at True" in out and "usable" in out
    assert time.monotonic() - started < 5


def test_a_run_that_cannot_fit_in_memory_is_refused_before_it_starts():
    world = anemone.World(anemone.load_scene(anemone_scene("fig12-hole.toml")))
    with pytest.raises(ValueError, match="more than the memory budget"):
        world.run(10**12)
