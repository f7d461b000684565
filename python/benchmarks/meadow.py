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
for read in (False, True):
    rates = []
    for _ in range(3):
        start = time.perf_counter()
        for _ in range(steps):
            world.step()
            if read:
                world.positions()
        rates.append(steps * world.node_count / (time.perf_counter() - start))
    rates.sort()
    print(f"{rates[1]:.3g} node-steps/s ({'with' if read else 'without'} positions() every "
          f"step; median of 3 x {steps} steps; {world.node_count} nodes, "
          f"kernels {world.instruction_set})")
