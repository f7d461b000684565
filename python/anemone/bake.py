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


# The largest manifest read_bake() reads: a bake of a million fibers' lists is a few tens of MB.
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
        size = os.fstat(file.fileno()).st_size
        if size < 40:
            raise ValueError(f"{path}: {size} bytes, shorter than the 40-byte header")
        raw = np.memmap(file, dtype=np.uint8, mode="r")
        if bytes(raw[:8]) != b"ANEMSIM\0":
            raise ValueError(f"{path}: not an anemone simulation file (no ANEMSIM magic)")
        version, fibers = (int(v) for v in raw[8:16].view("<u4"))
        if version != 1:
            raise ValueError(f"{path}: format version {version}, this reader knows 1")
        nodes = int(raw[16:24].view("<u8")[0])
        frames = int(raw[24:28].view("<u4")[0])
        time_step = float(raw[32:40].view("<f8")[0])
        offset = 40 + 4 * fibers
        if offset > size:
            raise ValueError(f"{path}: the header announces {fibers} fibers, more than its "
                             f"{size} bytes hold")
        node_counts = raw[40:offset].view("<u4").astype(np.int64)
        if int(node_counts.sum()) != nodes or (fibers and int(node_counts.min()) < 1):
            raise ValueError(f"{path}: the header's node counts add up to "
                             f"{int(node_counts.sum())}, it announces {nodes} nodes")
        record_bytes = 16 + 24 * nodes
        if size != offset + frames * record_bytes:
            raise ValueError(f"{path}: {size} bytes, the header announces "
                             f"{offset + frames * record_bytes}")
        record = np.dtype([("step", "<u8"), ("time", "<f8"), ("xyz", "<f8", (nodes, 3))])
        data = np.memmap(file, dtype=record, mode="r", offset=offset, shape=(frames,))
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
        manifest = json.loads(text)
    except (ValueError, RecursionError) as error:
        raise ValueError(f"{where}: not valid JSON: {error}") from None
    fiber_count = _check_manifest(manifest, where)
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


def _check_manifest(manifest, where):
    """The fiber count of a manifest whose shards are plain file names in its folder that share
    out the fibers 0 .. fiber_count - 1 once each; ValueError naming the key otherwise."""
    def fail(message):
        raise ValueError(f"{where}: {message}")
    if not isinstance(manifest, dict) or manifest.get("format") != "anemone-bake":
        fail("not an anemone bake manifest (format is not \"anemone-bake\")")
    for key in ("fiber_count", "node_count", "frame_count"):
        if not isinstance(manifest.get(key), int) or isinstance(manifest.get(key), bool) \
                or manifest[key] < 0:
            fail(f"{key}: expected a whole number >= 0")
    if not isinstance(manifest.get("time_step"), (int, float)):
        fail("time_step: expected a number")
    shards = manifest.get("shards")
    if not isinstance(shards, list) or not shards:
        fail("shards: expected a list of shards")
    seen = np.zeros(manifest["fiber_count"], dtype=bool)
    for k, s in enumerate(shards):
        name = s.get("file") if isinstance(s, dict) else None
        if not isinstance(name, str) or not name or name in (".", "..") or "/" in name \
                or "\\" in name or "\0" in name:
            fail(f"shards[{k}].file: expected a plain file name inside the bake's folder")
        fibers = s.get("fibers")
        if not isinstance(fibers, list) or not all(
                isinstance(f, int) and not isinstance(f, bool) for f in fibers):
            fail(f"shards[{k}].fibers: expected a list of fiber numbers")
        for f in fibers:
            if not 0 <= f < manifest["fiber_count"] or seen[f]:
                fail(f"shards[{k}].fibers: fiber {f} is out of range or in two shards")
            seen[f] = True
    if not seen.all():
        fail(f"shards: fiber {int(np.argmin(seen))} is in no shard")
    return manifest["fiber_count"]
