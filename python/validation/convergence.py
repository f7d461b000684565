"""Does the quasi-static solve reach the beam's equilibrium under strong loads, with the default
settings? (docs/validation.md#quasi-static-convergence)

Each case is a straight cantilever under a dead load across it, either on the tip
(alpha = P L^2 / (E I)) or spread uniformly (w = q L^3 / (E I)), solved with the world's default
relaxation and joint-turn limit. It steps until no node moves more than `tolerance` of the
length in one step, and reports the steps that took, whether the fiber flipped (the step reports'
unsettled count), and the tip against solve_bvp's elastica.

    /usr/bin/python3 python/validation/convergence.py            # the full table
    /usr/bin/python3 python/validation/convergence.py --quick    # the cases the tests run

python/tests/test_convergence.py runs the quick cases and holds them to the thresholds below.
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys

import numpy as np
from scipy.integrate import solve_bvp

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import anemone  # noqa: E402
import beam  # noqa: E402

TIP_LOADS = (1.0, 5.0, 8.0, 10.0, 20.0, 50.0, 100.0)
UNIFORM_LOADS = (10.0, 27.0, 100.0, 300.0, 1000.0)
NODE_COUNTS = (10, 40, 80)
TOLERANCE = {"double": 1e-9, "single": 2e-6}  # a step's largest node move, over L


def elastica_tip(tip: float, uniform: float) -> tuple[float, float]:
    """The tip (across, along) / L of the inextensible elastica, dimensionless: theta'' =
    -(alpha + w (1 - s)) cos(theta) on s in [0, 1], theta(0) = 0, theta'(1) = 0. Large loads
    are reached by continuation from small ones (solve_bvp does not find them from a straight
    guess)."""
    s = np.linspace(0.0, 1.0, 200)
    guess = np.zeros((4, s.size))
    guess[3] = s
    solution = None
    for fraction in np.geomspace(1e-3, 1.0, 40):
        alpha, w = fraction * tip, fraction * uniform

        def rhs(t, y, alpha=alpha, w=w):
            theta, dtheta, x, z = y
            return np.vstack([dtheta, -(alpha + w * (1.0 - t)) * np.cos(theta), np.sin(theta),
                              np.cos(theta)])

        def boundary(y0, y1):
            return np.array([y0[0], y1[1], y0[2], y0[3]])

        solution = solve_bvp(rhs, boundary, s, guess, tol=1e-9, max_nodes=200000)
        if not solution.success:
            raise RuntimeError(f"solve_bvp at alpha {alpha:g}, w {w:g}: {solution.message}")
        s, guess = solution.x, solution.y
    return float(solution.y[2, -1]), float(solution.y[3, -1])


def solve(nodes: int, precision: str, tip: float = 0.0, uniform: float = 0.0,
          max_steps: int = 4000, law: str = "beam") -> dict:
    """Steps the loaded cantilever until it settles (or max_steps)."""
    b = beam.Cantilever(nodes=nodes)
    world = anemone.World(bending=law, precision=precision, threads=1)
    z = np.linspace(0.0, b.length, nodes)
    world.add_fiber(np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1),
                    np.full(nodes, b.radius), young_modulus=b.young_modulus, density=0.0)
    EI, L, h = b.bending_stiffness, b.length, b.spacing
    if tip > 0.0:
        world.set_external_force(0, nodes - 1, [tip * EI / L**2, 0.0, 0.0])
    if uniform > 0.0:
        q = uniform * EI / L**3
        for i in range(1, nodes):
            world.set_external_force(0, i, [q * h * (0.5 if i == nodes - 1 else 1.0), 0.0, 0.0])
    previous = world.positions().copy()
    unsettled, steps = 0, None
    for step in range(1, max_steps + 1):
        report = world.step()
        unsettled += report["unsettled_count"]
        now = world.positions()
        if float(np.abs(now - previous).max()) <= TOLERANCE[precision] * L:
            steps = step
            break
        previous[:] = now
    shape = world.positions()
    reference = elastica_tip(tip, uniform)
    error = math.hypot(shape[-1, 0] / L - reference[0], shape[-1, 2] / L - reference[1])
    return {"nodes": nodes, "precision": precision, "tip": tip, "uniform": uniform,
            "steps": steps, "unsettled": unsettled, "tip_error": error}


def cases(quick: bool):
    if quick:
        for load in (10.0, 100.0):
            yield {"nodes": 40, "precision": "double", "tip": load}
        for load in (100.0, 1000.0):
            yield {"nodes": 40, "precision": "double", "uniform": load}
        yield {"nodes": 40, "precision": "single", "uniform": 1000.0}
        return
    for precision in ("double", "single"):
        for nodes in NODE_COUNTS:
            for load in TIP_LOADS:
                yield {"nodes": nodes, "precision": precision, "tip": load}
            for load in UNIFORM_LOADS:
                yield {"nodes": nodes, "precision": precision, "uniform": load}


def markdown(rows) -> str:
    lines = ["| load | nodes | precision | steps to settle | flips reported | tip error / L |",
             "|---|---:|---|---:|---:|---:|"]
    for r in rows:
        load = f"tip {r['tip']:g}" if r["tip"] > 0 else f"uniform {r['uniform']:g}"
        steps = "did not settle" if r["steps"] is None else str(r["steps"])
        lines.append(f"| {load} | {r['nodes']} | {r['precision']} | {steps} | {r['unsettled']} | "
                     f"{r['tip_error']:.2e} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="only the cases the tests run")
    parser.add_argument("--max-steps", type=int, default=4000)
    args = parser.parse_args(argv)
    rows = []
    for case in cases(args.quick):
        rows.append(solve(max_steps=args.max_steps, **case))
        print(markdown(rows[-1:]).splitlines()[-1], flush=True)
    print(markdown(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
