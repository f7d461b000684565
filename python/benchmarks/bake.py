"""Benchmark (not a test): a distributed bake of a scene on 1 and on 2 Dask workers (one thread
each) on this machine, side by side, with the single-process CLI on one thread for reference.

  PYTHONPATH=build/release/python /usr/bin/python3 python/benchmarks/bake.py [SCENE] [SECONDS]
"""

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from distributed import Client, LocalCluster

import anemone

def main():
    root = Path(__file__).resolve().parents[2]
    scene = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "scenes" / "reef.toml"
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 4.0
    cli = root / "build" / "release" / "apps" / "anemone" / "anemone"
    loaded = anemone.load_scene(scene)
    steps = round(seconds / loaded.time_step)

    with tempfile.TemporaryDirectory() as folder:
        started = time.perf_counter()
        subprocess.run([str(cli), "simulate", str(scene), "-n", str(steps), "--threads", "1",
                        "-o", f"{folder}/single.bin"], check=True, capture_output=True)
        single = time.perf_counter() - started
        timings = {}
        for workers in (1, 2):
            with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster, Client(cluster) as client:
                started = time.perf_counter()
                anemone.bake(scene, f"{folder}/bake{workers}", duration=seconds, partitions=workers,
                             client=client)
                timings[workers] = time.perf_counter() - started
    print(f"{scene.name}: {loaded.node_count} nodes, {steps} steps; CLI 1 thread {single:.2f} s; "
          f"bake 1 worker {timings[1]:.2f} s, 2 workers {timings[2]:.2f} s "
          f"(speed-up {timings[1] / timings[2]:.2f})")


# Dask starts its workers by re-importing this file: only the main process may run the benchmark.
if __name__ == "__main__":
    main()
