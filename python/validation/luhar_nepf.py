"""Flow-induced reconfiguration of a buoyant, flexible blade, after Luhar and Nepf (2011),
"Flow-induced reconfiguration of buoyant and flexible aquatic vegetation", Limnology and
Oceanography 56(6): 2003-2017 (docs/validation.md#luhar-and-nepf).

Their blade is an inextensible Euler-Bernoulli beam, clamped upright in a uniform current U,
with quadratic drag on the velocity normal to it and its buoyancy. Two numbers govern it:

    Ca = 1/2 rho C_D b U^2 l^3 / (E I)           (the Cauchy number: drag against stiffness)
    B  = (rho_w - rho_v) g b t l^3 / (E I)        (buoyancy against stiffness)

and its result is the effective length l_e, defined by the drag F = 1/2 rho C_D b U^2 l_e, with
their fit l_e / l = 1 - (1 - 0.9 Ca^(-1/3)) / (1 + Ca^(-3/2) (8 + B^(3/2))).

The exact answer of their model comes from solve_bvp (beam.elastica_flow_bvp, skin friction 0),
computed here. The solver's blade is a round fiber (b = 2 r, b t = pi r^2: the dimensionless
problem is the same) under the beam law with the normal quadratic drag, settled in the
quasi-static mode; its F is the horizontal root force.

    /usr/bin/python3 python/validation/luhar_nepf.py --out build/validation   # table and plot
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import anemone  # noqa: E402
import beam  # noqa: E402

CAUCHY = (0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0)
BUOYANCY = (0.0, 1.0, 10.0, 100.0)
DRAG_COEFFICIENT = 1.2  # the solver's C_D below Re = 5e5
BLADE = beam.Cantilever(length=0.5, radius=0.005, young_modulus=1e6, nodes=40)


def luhar_nepf_fit(ca: float, b: float) -> float:
    return 1.0 - (1.0 - 0.9 * ca ** (-1.0 / 3.0)) / (1.0 + ca ** (-1.5) * (8.0 + b ** 1.5))


def blade_for(ca: float, b: float, nodes: int = BLADE.nodes) -> tuple[beam.Cantilever, float]:
    """The blade and current that give (Ca, B)."""
    blade = beam.Cantilever(BLADE.length, BLADE.radius, BLADE.young_modulus, 0.0, nodes)
    EI, L, width = blade.bending_stiffness, blade.length, 2.0 * blade.radius
    current = math.sqrt(2.0 * ca * EI / (beam.WATER * DRAG_COEFFICIENT * width * L**3))
    section = math.pi * blade.radius**2
    blade.density = beam.WATER - b * EI / (beam.GRAVITY * section * L**3)
    if blade.density <= 0.0:
        raise ValueError(f"B = {b:g} needs a blade lighter than nothing")
    return blade, current


def drag_scale(blade: beam.Cantilever, current: float) -> float:
    """1/2 rho C_D b U^2 l: the drag of the upright blade."""
    return 0.5 * beam.WATER * DRAG_COEFFICIENT * 2.0 * blade.radius * current**2 * blade.length


def reference(ca: float, b: float) -> dict:
    blade, current = blade_for(ca, b)
    _, shape, force = beam.elastica_flow_bvp(blade, "quadratic", current, 0.0, continuation=24)
    return {"effective_length": force / drag_scale(blade, current),
            "height": float(shape[-1, 1]) / blade.length}


def solver(ca: float, b: float, nodes: int = BLADE.nodes, precision: str = "double",
           max_steps: int = 20000) -> dict:
    blade, current = blade_for(ca, b, nodes)
    world = anemone.World(bending="beam", drag="quadratic", drag_direction="normal",
                          skin_friction=0.0, precision=precision, threads=1)
    z = np.linspace(0.0, blade.length, nodes)
    world.add_fiber(np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1),
                    np.full(nodes, blade.radius), young_modulus=blade.young_modulus,
                    density=blade.density)
    world.field.add_singularity("directional", phi=current, axis=[1.0, 0.0, 0.0])
    tolerance = (1e-10 if precision == "double" else 1e-6) * blade.length
    previous = world.positions().copy()
    steps = None
    for step in range(1, max_steps + 1):
        world.step()
        now = world.positions()
        if float(np.abs(now - previous).max()) <= tolerance:
            steps = step
            break
        previous[:] = now
    force = float(world.root_forces()[0, 0])
    return {"effective_length": force / drag_scale(blade, current),
            "height": float(world.positions()[-1, 2]) / blade.length, "steps": steps,
            "current": current}


def compare(ca: float, b: float, **options) -> dict:
    exact, run = reference(ca, b), solver(ca, b, **options)
    return {"ca": ca, "b": b, "current": run["current"], "steps": run["steps"],
            "fit": luhar_nepf_fit(ca, b), "exact": exact["effective_length"],
            "solver": run["effective_length"],
            "error": run["effective_length"] / exact["effective_length"] - 1.0,
            "exact_height": exact["height"], "solver_height": run["height"],
            "height_error": run["height"] / exact["height"] - 1.0}


def drag_exponent(rows) -> float:
    """The slope of log F against log U over the largest Cauchy numbers at B = 0 (F ~ U^(4/3)
    in their scaling)."""
    points = [(math.log(r["current"]), math.log(r["solver"] * r["current"]**2))
              for r in rows if r["b"] == 0.0 and r["ca"] >= 100.0]
    x, y = np.array(points).T
    return float(np.polyfit(x, y, 1)[0])


def markdown(rows) -> str:
    lines = ["| Ca | B | U, m/s | l_e / l, their fit | l_e / l, their model (solve_bvp) | solver "
             "| error | height / l, model | solver | error | steps |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        steps = "did not settle" if r["steps"] is None else str(r["steps"])
        lines.append(f"| {r['ca']:g} | {r['b']:g} | {r['current']:.3f} | {r['fit']:.4f} | "
                     f"{r['exact']:.4f} | {r['solver']:.4f} | {100 * r['error']:+.2f} % | "
                     f"{r['exact_height']:.4f} | {r['solver_height']:.4f} | "
                     f"{100 * r['height_error']:+.2f} % | {steps} |")
    return "\n".join(lines)


def plot(rows, out: pathlib.Path) -> pathlib.Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure, axis = plt.subplots(figsize=(7, 4.5))
    ca_fine = np.geomspace(0.1, 1000.0, 200)
    for b, colour in zip(BUOYANCY, ("C0", "C1", "C2", "C3")):
        axis.plot(ca_fine, [luhar_nepf_fit(c, b) for c in ca_fine], color=colour, lw=1,
                  label=f"B = {b:g}: Luhar & Nepf's fit")
        mine = [r for r in rows if r["b"] == b]
        axis.plot([r["ca"] for r in mine], [r["exact"] for r in mine], "x", color=colour,
                  label="their model (solve_bvp)" if b == 0 else None)
        axis.plot([r["ca"] for r in mine], [r["solver"] for r in mine], "o", mfc="none",
                  color=colour, label="anemone, beam law, normal drag" if b == 0 else None)
    axis.set_xscale("log")
    axis.set_yscale("log")
    axis.set_xlabel("Cauchy number Ca")
    axis.set_ylabel("effective length l_e / l")
    axis.set_title("Reconfiguration of a buoyant blade (Luhar & Nepf 2011)")
    axis.legend(fontsize=7)
    figure.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    path = out / "validation-luhar-nepf.png"
    figure.savefig(path, dpi=110)
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, help="folder for the plot")
    parser.add_argument("--nodes", type=int, default=BLADE.nodes)
    args = parser.parse_args(argv)
    rows = []
    for b in BUOYANCY:
        for ca in CAUCHY:
            rows.append(compare(ca, b, nodes=args.nodes))
            print(markdown(rows[-1:]).splitlines()[-1], flush=True)
    print(markdown(rows))
    print(f"F ~ U^{drag_exponent(rows):.3f} over Ca = 100 to 1000 at B = 0 (their scaling: 4/3)")
    if args.out:
        print("wrote", plot(rows, args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
