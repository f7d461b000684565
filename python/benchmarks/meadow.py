"""Node-steps per second of a meadow stepped from Python, with positions() read every step
(a benchmark, not a test): /usr/bin/python3 python/benchmarks/meadow.py [BLADES] [STEPS]
with PYTHONPATH at the built package. Compare with `anemone bench --meadow BLADES`."""

import sys
import time

import anemone

blades = int(sys.argv[1]) if len(sys.argv) > 1 else 100000
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 30
world = anemone.meadow_benchmark(blades)
world.step()
out = world.positions()
for read in (False, "new", "out"):
    rates = []
    for _ in range(3):
        start = time.perf_counter()
        for _ in range(steps):
            world.step()
            if read == "new":
                world.positions()
            elif read == "out":
                world.positions(out=out)
        rates.append(steps * world.node_count / (time.perf_counter() - start))
    rates.sort()
    how = {False: "without positions()", "new": "with positions() every step",
           "out": "with positions(out=) every step"}[read]
    print(f"{rates[1]:.3g} node-steps/s ({how}; median of 3 x {steps} steps; "
          f"{world.node_count} nodes, kernels {world.instruction_set})")
