"""How much the fibers of a scene move from step to step, and whether any of them flips: the
measure of a quasi-static solve that has settled (docs/validation.md#quasi-static-convergence).

It runs `anemone simulate` on a scene (every step written), then, after the transient, takes per
fiber and step the tip's move over the fiber's length. A fiber flips at a step when its tip moves
back along its last move by at least 90 % of it, and by more than 1 % of its length, twice in a
row: the zig-zag of an unstable fixed point, which a smooth motion (a fish pushing a tentacle
away and letting it go) does not show.

    /usr/bin/python3 python/validation/tip_motion.py scenes/reef.toml --bending beam

prints the median and the largest tip move per step, over all fibers and over the family (a
plant, an anemone, a meadow) that moves most, and the fibers that flip and how often.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

import anemone

FLIP_SIZE = 0.01  # of the fiber's length
FLIP_RATIO = 0.9


def record(cli: str, scene: pathlib.Path, steps: int, out: pathlib.Path, *options: str) -> None:
    subprocess.run([cli, "simulate", str(scene), "--steps", str(steps), "--out", str(out),
                    "-j", "2", *options], check=True, stdout=subprocess.DEVNULL)


def tip_motion(recording: dict, families: np.ndarray, after: float) -> dict:
    counts = recording["node_counts"]
    positions = np.asarray(recording["positions"])
    tips = np.cumsum(counts) - 1
    roots = tips - (counts - 1)
    # Segment lengths at the first frame (lengths are exact); node k to k + 1, so a fiber's
    # are the entries from its root to just below its tip.
    lengths = np.linalg.norm(np.diff(positions[0], axis=0), axis=1)
    summed = np.concatenate([[0.0], np.cumsum(lengths)])
    span = summed[tips] - summed[roots]
    keep = np.asarray(recording["times"]) > after
    tip = positions[:, tips, :] - positions[:, roots, :]
    move = np.diff(tip, axis=0)  # frame to frame
    relative = np.linalg.norm(move, axis=2) / span
    moving = keep[1:]
    along = np.einsum("fij,fij->fi", move[1:], move[:-1])
    size = np.linalg.norm(move, axis=2)
    reversal = ((along < 0) & (size[1:] >= FLIP_RATIO * size[:-1])
                & (size[1:] > FLIP_SIZE * span)) & moving[1:, None]
    flips = reversal[1:] & reversal[:-1]
    per_fiber = flips.sum(axis=0)
    flipping = np.nonzero(per_fiber)[0]
    family_medians = {int(f): float(np.median(relative[moving][:, families == f]))
                      for f in np.unique(families)}
    busiest = max(family_medians, key=family_medians.get)
    return {"median": float(np.median(relative[moving])),
            "largest": float(relative[moving].max()),
            "busiest_family": busiest, "busiest_median": family_medians[busiest],
            "busiest_fibers": int(np.sum(families == busiest)),
            "flipping": {int(f): int(per_fiber[f]) for f in flipping}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", type=pathlib.Path)
    parser.add_argument("--cli", default=os.environ.get(
        "ANEMONE_CLI", "build/release/apps/anemone/anemone"))
    parser.add_argument("--steps", type=int, default=160)
    parser.add_argument("--after", type=float, default=2.0, help="transient to skip, s")
    parser.add_argument("--mode", default="paper")
    parser.add_argument("--bending", default="paper")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        out = pathlib.Path(folder) / "run.bin"
        record(args.cli, args.scene, args.steps, out, "--mode", args.mode,
               "--bending", args.bending)
        families = np.asarray(anemone.load_scene(args.scene).fiber_families)
        result = tip_motion(anemone.read_simulation(out), families, args.after)
    flips = result["flipping"]
    print(f"{args.scene.name} {args.mode} {args.bending}: median tip move {result['median']:.2e} L"
          f" per step, largest {result['largest']:.3g} L; family {result['busiest_family']} "
          f"({result['busiest_fibers']} fibers) median {result['busiest_median']:.2e} L; "
          f"{len(flips)} fibers flip "
          f"({sum(flips.values())} flips)" + (f": {dict(list(flips.items())[:10])}" if flips else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
