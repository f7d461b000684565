"""Bakes larger than one machine: a run split by fiber families over a Dask cluster.

Fibers meet only through the analytic field: a tentacle moves with its foot, an interpolated
fiber with its guides, and nothing else couples them (Scene.fiber_families). So a bake splits
into partitions of whole families, each run in its own process, anywhere, and each partition's
positions are the bits the whole run gives them. Every partition writes a shard in the layout of
`anemone simulate` (docs/simulate-format.md) and manifest.json says which fibers each shard holds;
read_bake() and merge_bake() put them back in the scene's order.
"""

import json
import os
import stat
import tempfile
from pathlib import Path

import numpy as np

from . import _anemone

MANIFEST = "manifest.json"


# The largest manifest read_bake() reads (the C++ core's limit): a million fibers' lists are a few
# tens of MB.
MAX_MANIFEST_BYTES = 256 << 20


def _open_regular(path):
    """`path` opened for reading, if it is a regular file: never a FIFO that blocks, a device
    that never ends or a folder (the rules of the command line's input files)."""
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ValueError(f"{path}: not a regular file (a folder, a FIFO or a device); "
                             "give a file")
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_simulation(path):
    """A file written by `anemone simulate` (binary) or SimulationWriter, without copying: a
    dict with node_counts (per fiber), time_step, steps and times (per frame) and positions, a
    (frames, n_nodes, 3) float64 array mapped from the file. A file whose header does not
    match its size or its counts raises ValueError."""
    with _open_regular(path) as file:
        if os.fstat(file.fileno()).st_size == 0:
            raise ValueError(f"{path}: 0 bytes, shorter than the 40-byte header")
        raw = np.memmap(file, dtype=np.uint8, mode="r")
        try:
            header = _anemone._simulation_header(raw)  # the C++ core, fuzzed
        except ValueError as error:
            raise ValueError(f"{path}: {error}") from None
        node_counts = np.asarray(header["node_counts"], dtype=np.int64)
        time_step = header["time_step"]
        record = np.dtype([("step", "<u8"), ("time", "<f8"),
                           ("xyz", "<f8", (header["node_count"], 3))])
        data = np.memmap(file, dtype=record, mode="r", offset=header["frames_offset"],
                         shape=(header["frame_count"],))
    return {"node_counts": node_counts, "time_step": time_step, "steps": data["step"],
            "times": data["time"], "positions": data["xyz"]}


def partition(scene, partitions):
    """Splits the scene's fibers into at most `partitions` lists of whole families, balanced by
    node count (largest family first into the lightest partition)."""
    families = scene.fiber_families
    nodes = np.asarray(scene.fiber_node_counts, dtype=np.int64)
    members = {}
    for fiber, family in enumerate(families):
        members.setdefault(int(family), []).append(fiber)
    weight = sorted(members.values(), key=lambda fibers: -int(nodes[fibers].sum()))
    bins = [[] for _ in range(max(1, min(partitions, len(weight))))]
    loads = [0] * len(bins)
    for fibers in weight:
        lightest = loads.index(min(loads))
        bins[lightest].extend(fibers)
        loads[lightest] += int(nodes[fibers].sum())
    return [sorted(b) for b in bins if b]


def frame_steps(steps, every):
    """The steps a run of `steps` steps records: 0, every `every`-th, and the last."""
    recorded = list(range(0, steps + 1, every))
    if recorded[-1] != steps:
        recorded.append(steps)
    return recorded


def bake_partition(scene_path, fibers, shard_path, steps, every, threads=1,
                   allow_unknown_keys=False):
    """Runs one partition (whole families) of a scene and writes its shard. What each Dask task
    runs; also usable by hand on any machine that sees the scene file and the output folder."""
    from . import load_scene
    scene = load_scene(scene_path, allow_unknown_keys=allow_unknown_keys)
    world = _anemone.World(scene.select_fibers(fibers), threads=threads)
    recorded = frame_steps(steps, every)
    node_counts = [world.fiber(f)["node_count"] for f in range(world.fiber_count)]
    writer = _anemone.SimulationWriter(shard_path, node_counts, len(recorded),
                                       world.settings["time_step"])
    writer.frame(0, world.time, world.positions())
    for step in range(1, steps + 1):
        world.step()
        if step % every == 0 or step == steps:
            writer.frame(step, world.time, world.positions())
    writer.commit()
    return shard_path


def bake(scene_path, out, duration=None, fps=None, partitions=2, client=None, threads=1,
         allow_unknown_keys=False):
    """Simulates `scene_path` for `duration` s (default: the scene's), recording about `fps`
    frames per second (default: every step), split into `partitions` of whole fiber families run
    as tasks on the Dask `client` (default: a LocalCluster with a worker per partition). Writes
    the shards and manifest.json into the folder `out`; returns the manifest.

    The default LocalCluster starts worker processes that re-import the calling script, so a
    script that bakes calls bake() under `if __name__ == "__main__":`, as with multiprocessing."""
    from . import load_scene
    scene = load_scene(scene_path, allow_unknown_keys=allow_unknown_keys)
    time_step = scene.time_step
    duration = scene.duration if duration is None else duration
    steps = int(round(duration / time_step))
    every = 1 if not fps else max(1, int(round(1.0 / (fps * time_step))))
    parts = partition(scene, partitions)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    shards = [{"file": f"shard-{k:04d}.bin", "fibers": fibers} for k, fibers in enumerate(parts)]
    scene_path = os.path.abspath(scene_path)
    tasks = [(scene_path, s["fibers"], str(out / s["file"]), steps, every, threads,
              allow_unknown_keys) for s in shards]
    if client is None:
        from distributed import Client, LocalCluster
        with LocalCluster(n_workers=len(tasks), threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as local:
            _run(local, tasks)
    else:
        _run(client, tasks)
    manifest = {"format": "anemone-bake", "version": 1, "scene": scene_path,
                "fiber_count": scene.fiber_count, "node_count": scene.node_count,
                "time_step": time_step, "steps": steps, "every": every,
                "frame_count": len(frame_steps(steps, every)), "shards": shards}
    _write_whole(out / MANIFEST, json.dumps(manifest, indent=1).encode())
    return manifest


def _write_whole(target, data):
    """`data` into `target` in full or not at all, through a temporary made exclusively under a
    random name beside it (never a planted link or file), removed if anything fails."""
    target = os.path.realpath(target)  # a link stays a link; the file it points at is replaced
    handle, temporary = tempfile.mkstemp(dir=os.path.dirname(target),
                                         prefix=os.path.basename(target)[:200] + ".tmp-")
    try:
        with os.fdopen(handle, "wb") as file:
            file.write(data)
        os.replace(temporary, target)  # the manifest appears only when every shard is there
    except BaseException:
        os.unlink(temporary)
        raise


def _run(client, tasks):
    futures = [client.submit(bake_partition, *task, pure=False) for task in tasks]
    client.gather(futures)  # raises the first task's error, if any


def read_bake(folder):
    """A bake's frames in the scene's fiber order: (steps, times, positions (frames, n_nodes,
    3) float64)."""
    manifest, shards, _, rows = _open_bake(folder)
    positions = np.empty((manifest["frame_count"], manifest["node_count"], 3))
    for shard, shard_rows in zip(shards, rows):
        positions[:, shard_rows] = shard["positions"]
    return np.array(shards[0]["steps"]), np.array(shards[0]["times"]), positions


def merge_bake(folder, out_path):
    """Writes a bake as one file in `anemone simulate`'s layout, frame by frame. The output may
    not be the manifest or one of the shards (ValueError)."""
    manifest, shards, node_counts, rows = _open_bake(folder)
    if os.path.exists(out_path):
        inputs = [Path(folder) / MANIFEST] + [Path(folder) / s["file"] for s in manifest["shards"]]
        for source in inputs:
            if os.path.samefile(out_path, source):
                raise ValueError(f"{out_path}: this is the bake's own {source.name}; writing it "
                                 "would destroy it: choose another output")
    writer = _anemone.SimulationWriter(out_path, [int(n) for n in node_counts],
                                       manifest["frame_count"], manifest["time_step"])
    frame = np.empty((manifest["node_count"], 3))
    for k in range(manifest["frame_count"]):
        for shard, shard_rows in zip(shards, rows):
            frame[shard_rows] = shard["positions"][k]
        writer.frame(int(shards[0]["steps"][k]), float(shards[0]["times"][k]), frame)
    writer.commit()


def _open_bake(folder):
    """A bake's manifest, its shards (mapped), every fiber's node count in scene order, and for
    each shard the rows of the whole scene's node array its nodes go to."""
    folder = Path(folder)
    where = folder / MANIFEST
    with _open_regular(where) as file:
        text = file.read(MAX_MANIFEST_BYTES + 1)
    if len(text) > MAX_MANIFEST_BYTES:
        raise ValueError(f"{where}: over {MAX_MANIFEST_BYTES} bytes; not a bake's manifest")
    try:
        manifest = _anemone._bake_manifest(text.decode("utf-8", "replace"))  # the C++ core, fuzzed
    except ValueError as error:
        raise ValueError(f"{where}: {error}") from None
    fiber_count = manifest["fiber_count"]
    shards = []
    counts = np.zeros(fiber_count, dtype=np.int64)
    for k, s in enumerate(manifest["shards"]):
        shard = read_simulation(folder / s["file"])
        if len(shard["node_counts"]) != len(s["fibers"]):
            raise ValueError(f"{where}: shards[{k}] lists {len(s['fibers'])} fibers, its file "
                             f"{s['file']} holds {len(shard['node_counts'])}")
        if len(shard["steps"]) != manifest["frame_count"]:
            raise ValueError(f"{where}: shards[{k}] has {len(shard['steps'])} frames, the "
                             f"manifest announces {manifest['frame_count']}")
        counts[s["fibers"]] = shard["node_counts"]
        shards.append(shard)
    if int(counts.sum()) != manifest["node_count"]:
        raise ValueError(f"{where}: the shards hold {int(counts.sum())} nodes, the manifest "
                         f"announces {manifest['node_count']}")
    first = np.concatenate([[0], np.cumsum(counts)])
    rows = [np.concatenate([np.arange(first[f], first[f + 1]) for f in s["fibers"]])
            for s in manifest["shards"]]
    return manifest, shards, counts, rows

