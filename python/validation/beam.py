"""The beam bending law against classical solutions of a cantilever (docs/validation.md).

Every case builds one straight fiber with anemone's Python module, loads it, lets the solver
settle and compares the result with a reference computed here independently of the solver:

* small deflections against Euler-Bernoulli's closed forms, P L^3 / (3 E I) and q L^4 / (8 E I);
* large deflections under a tip load against the elastica's exact solution (quadratures, with
  Bisshopp and Drucker's 1945 table as a check of the quadratures themselves);
* a blade bent by a uniform current and lifted by its buoyancy, with the linear and the quadratic
  drag, against the elastica boundary-value problem solved by SciPy's solve_bvp;
* the convergence of the tip-load error with the node count;
* the paper's bending law on the same cases, as a comparison;
* the dynamic mode's sway in still water against Euler-Bernoulli's first natural frequency.

Run it as a script to write the tables (validation.md, a Markdown fragment), results.json and the
plots into a folder:

    /usr/bin/python3 python/validation/beam.py --out build/validation

python/tests/test_validation.py runs the same functions and holds them to their tolerances.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import quad, solve_bvp
from scipy.optimize import brentq

import anemone

WATER = 1025.0  # kg/m^3, the default fluid density
SCENES = pathlib.Path(__file__).resolve().parents[2] / "scenes"
GRAVITY = 9.81  # m/s^2


@dataclass
class Cantilever:
    """A straight, round fiber standing on the z axis, clamped at its root."""

    length: float = 0.5  # m
    radius: float = 0.005  # m
    young_modulus: float = 1e6  # Pa
    density: float = 0.0  # kg/m^3, 0 = the fluid's (no weight)
    nodes: int = 40

    @property
    def second_moment(self) -> float:
        return math.pi * self.radius**4 / 4.0

    @property
    def bending_stiffness(self) -> float:  # E I, N m^2
        return self.young_modulus * self.second_moment

    @property
    def spacing(self) -> float:
        return self.length / (self.nodes - 1)


@dataclass
class Settings:
    bending: str = "beam"
    mode: str = "paper"
    drag: str = "linear"
    relaxation: float = 0.3  # the fixed point oscillates at 0.5 for P L^2 / (E I) = 10
    stiffness: float = 1.0  # K of the paper's law
    current: float = 0.0  # m/s along +x
    drag_direction: str = "flow"  # the cases against dead loads; "normal" against elastica_flow
    skin_friction: float = 0.01


def build(beam: Cantilever, settings: Settings) -> anemone.World:
    world = anemone.World(bending=settings.bending, mode=settings.mode, drag=settings.drag,
                          relaxation=settings.relaxation, max_joint_turn=0.15, threads=1,
                          drag_direction=settings.drag_direction,
                          skin_friction=settings.skin_friction)
    z = np.linspace(0.0, beam.length, beam.nodes)
    nodes = np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1)
    world.add_fiber(nodes, np.full(beam.nodes, beam.radius), stiffness=settings.stiffness,
                    exponent=2.0, density=beam.density, young_modulus=beam.young_modulus)
    if settings.current > 0.0:
        world.field.add_singularity("directional", phi=settings.current, axis=[1.0, 0.0, 0.0])
    return world


def settle(world: anemone.World, max_steps: int = 20000, tolerance: float = 1e-13) -> np.ndarray:
    """Steps until no node moves more than tolerance (relative to the fiber's size)."""
    previous = world.positions().copy()
    size = float(np.abs(previous).max())
    for _ in range(max_steps):
        world.step()
        now = world.positions()
        if float(np.abs(now - previous).max()) <= tolerance * size:
            return now.copy()
        previous[:] = now
    raise RuntimeError(f"did not settle in {max_steps} steps")


def tip_loaded(beam: Cantilever, load: float, settings: Settings | None = None) -> np.ndarray:
    """The settled shape under a dead load `load` (N) along +x on the tip."""
    world = build(beam, settings or Settings())
    world.set_external_force(0, beam.nodes - 1, [load, 0.0, 0.0])
    return settle(world)


def uniformly_loaded(beam: Cantilever, load: float, settings: Settings | None = None):
    """The settled shape under a dead load `load` (N/m) along +x, lumped at the nodes as the
    trapezoidal rule does (half a segment's worth on the tip)."""
    world = build(beam, settings or Settings())
    h = beam.spacing
    for i in range(1, beam.nodes):
        world.set_external_force(0, i, [load * h * (0.5 if i == beam.nodes - 1 else 1.0), 0, 0])
    return settle(world)


# ---- references -------------------------------------------------------------------------------

# Bisshopp and Drucker (1945), "Large deflection of cantilever beams", Quarterly of Applied
# Mathematics 3(3), 272-275: tip load P on a cantilever of length L, alpha = P L^2 / (E I); the
# tip's deflection across the beam and its position along it, over L.
BISSHOPP_DRUCKER = {1.0: (0.3017, 0.9436), 2.0: (0.4935, 0.8394), 5.0: (0.7138, 0.6124),
                    10.0: (0.8106, 0.4450)}


def elastica_tip_load(alpha: float) -> tuple[float, float, float]:
    """The exact elastica of a cantilever under a dead tip load across it: (tip angle, tip
    deflection / L, tip position along the beam / L), alpha = P L^2 / (E I).

    E I theta'' = -P cos(theta) with theta(0) = 0 and theta'(L) = 0 integrates once to
    theta'^2 = 2 P / (E I) (sin theta_0 - sin theta); with sin theta = sin theta_0 - u^2 the
    integrals over theta have smooth integrands."""

    def integral(f, s0):
        return quad(lambda u: 2.0 * f(s0 - u * u) / math.sqrt(1.0 - (s0 - u * u) ** 2), 0.0,
                    math.sqrt(s0), epsabs=1e-13, epsrel=1e-12)[0]

    def length_error(theta0):
        return integral(lambda s: 1.0, math.sin(theta0)) - math.sqrt(2.0 * alpha)

    # Up to 0.06 degrees short of a right angle: alpha ~ 40 (the smooth substitution needs
    # cos theta_0 > 0).
    theta0 = brentq(length_error, 1e-12, math.pi / 2 - 1e-3, xtol=1e-15)
    s0 = math.sin(theta0)
    deflection = integral(lambda s: s, s0) / math.sqrt(2.0 * alpha)
    return theta0, deflection, math.sqrt(2.0 * s0 / alpha)


def elastica_bvp(beam: Cantilever, distributed=(0.0, 0.0), tip=(0.0, 0.0), points: int = 400):
    """The elastica of a cantilever under dead loads in the x-z plane, solved by solve_bvp:
    a load per length (qx, qz) along the whole fiber and a tip load (Px, Pz).

    With theta the tangent's angle from z, the force carried at s is N(s) = (L - s) q + P, and
    E I theta'' = N(s) x t, t = (sin theta, cos theta), theta(0) = 0, theta'(L) = 0. The shape
    x(s), z(s) integrates t. Returns s and (x, z) at `points` arc lengths."""
    L, EI = beam.length, beam.bending_stiffness
    qx, qz = distributed
    px, pz = tip

    def rhs(s, y):
        theta, dtheta, x, z = y
        nx, nz = (L - s) * qx + px, (L - s) * qz + pz
        return np.vstack([dtheta, (nz * np.sin(theta) - nx * np.cos(theta)) / EI, np.sin(theta),
                          np.cos(theta)])

    def boundary(y0, y1):
        return np.array([y0[0], y1[1], y0[2], y0[3]])

    s = np.linspace(0.0, L, 50)
    guess = np.zeros((4, s.size))
    guess[3] = s
    solution = solve_bvp(rhs, boundary, s, guess, tol=1e-10, max_nodes=100000)
    if not solution.success:
        raise RuntimeError(f"solve_bvp: {solution.message}")
    at = np.linspace(0.0, L, points)
    y = solution.sol(at)
    return at, np.stack([y[2], y[3]], axis=1)


def normal_drag_coefficients(beam: Cantilever, drag: str, skin_friction: float):
    """The solver's normal-drag law per length (docs/validation.md#drag-direction): the
    coefficient on the flow across the fiber and on the flow along it, for |V| V (quadratic) or V
    (linear)."""
    if drag == "linear":
        across = 0.5 * WATER * beam.radius  # eq. 9: A V per length
        return across, across * math.pi * skin_friction / 1.2
    across = WATER * beam.radius * 1.2  # 1/2 rho 2r C_D, C_D = 1.2 (Re < 5e5)
    return across, 0.5 * WATER * skin_friction * math.pi * 2.0 * beam.radius


def elastica_flow_bvp(beam: Cantilever, drag: str, current: float, skin_friction: float,
                      points: int = 400, continuation: int = 1):
    """The elastica of a buoyant cantilever in a uniform current U along +x whose drag acts on
    the flow's component across the fiber, with skin friction along it: the loads follow the
    shape. With theta the tangent's angle from z, t = (sin theta, cos theta) and
    n = (cos theta, -sin theta), U_n = U cos(theta) n and U_t = U sin(theta) t. The force carried
    at s, N(s), obeys N' = -q(theta), N(L) = 0, and E I theta'' = N x t as in elastica_bvp.
    Strong currents are reached by continuation from weak ones. Returns s, (x, z) and the
    horizontal force at the root, N_x(0)."""
    L, EI = beam.length, beam.bending_stiffness
    across, along = normal_drag_coefficients(beam, drag, skin_friction)
    fiber_density = beam.density if beam.density > 0 else WATER
    qz_buoyancy = (WATER - fiber_density) * math.pi * beam.radius**2 * GRAVITY

    def loads(theta, u):
        un, ut = u * np.cos(theta), u * np.sin(theta)
        if drag == "linear":
            fn, ft = across * un, along * ut
        else:
            fn, ft = across * np.abs(un) * un, along * np.abs(ut) * ut
        return fn * np.cos(theta) + ft * np.sin(theta), -fn * np.sin(theta) + ft * np.cos(
            theta) + qz_buoyancy

    def solve(u, mesh, guess):
        def rhs(t, y):
            theta, dtheta, x, z, nx, nz = y
            qx, qz = loads(theta, u)
            return np.vstack([dtheta, (nz * np.sin(theta) - nx * np.cos(theta)) / EI,
                              np.sin(theta), np.cos(theta), -qx, -qz])

        def boundary(y0, y1):
            return np.array([y0[0], y1[1], y0[2], y0[3], y1[4], y1[5]])

        return solve_bvp(rhs, boundary, mesh, guess, tol=1e-8, max_nodes=20000)

    mesh = np.linspace(0.0, L, 60)
    guess = np.zeros((6, mesh.size))
    guess[3] = mesh
    # Continuation in the drag (U^2, as the Cauchy number): `continuation` even steps, each
    # halved where solve_bvp does not find the next shape from the last one.
    targets = list(current * np.sqrt(np.linspace(1.0 / continuation, 1.0, continuation)))
    done, solution = 0.0, None
    while targets:
        u = targets[0]
        attempt = solve(u, mesh, guess)
        if attempt.success:
            solution, done = attempt, targets.pop(0)
            mesh, guess = attempt.x, attempt.y
        elif u - done > 1e-6 * current:
            targets.insert(0, math.sqrt(0.5 * (done**2 + u**2)))
        else:
            raise RuntimeError(f"solve_bvp at U = {u:g}: {attempt.message}")
    at = np.linspace(0.0, L, points)
    y = solution.sol(at)
    return at, np.stack([y[2], y[3]], axis=1), float(y[4, 0])


def natural_frequency(beam: Cantilever) -> float:
    """Euler-Bernoulli's first natural frequency of a cantilever, Hz, with the mass per length of
    the fiber plus the water it carries along (rho_fluid pi r^2)."""
    fiber_density = beam.density if beam.density > 0 else WATER
    mass = (fiber_density + WATER) * math.pi * beam.radius**2
    return 1.875104**2 / (2.0 * math.pi) * math.sqrt(beam.bending_stiffness / (mass * beam.length**4))


# ---- the cases ----------------------------------------------------------------------------------


def small_deflection(beam: Cantilever, settings: Settings | None = None) -> dict:
    """Tip deflections at 1e-3 L, against P L^3 / (3 E I) and q L^4 / (8 E I)."""
    EI, L = beam.bending_stiffness, beam.length
    tip_load = 3.0 * EI * 1e-3 / L**2
    uniform_load = 8.0 * EI * 1e-3 / L**3
    tip = tip_loaded(beam, tip_load, settings)[-1, 0]
    uniform = uniformly_loaded(beam, uniform_load, settings)[-1, 0]
    return {"tip_load": tip / (tip_load * L**3 / (3 * EI)) - 1.0,
            "uniform_load": uniform / (uniform_load * L**4 / (8 * EI)) - 1.0}


def large_deflection(beam: Cantilever, alphas, settings: Settings | None = None) -> list[dict]:
    """Tip load P = alpha E I / L^2: the tip against the exact elastica."""
    rows = []
    for alpha in alphas:
        _, deflection, along = elastica_tip_load(alpha)
        shape = tip_loaded(beam, alpha * beam.bending_stiffness / beam.length**2, settings)
        rows.append({"alpha": alpha, "deflection": deflection, "along": along,
                     "solver_deflection": shape[-1, 0] / beam.length,
                     "solver_along": shape[-1, 2] / beam.length,
                     "error_deflection": shape[-1, 0] / beam.length / deflection - 1.0,
                     "error_along": shape[-1, 2] / beam.length / along - 1.0})
    return rows


def drag_loads(beam: Cantilever, drag: str, current: float) -> tuple[float, float]:
    """The loads per length (qx, qz) the solver's drag law and the buoyancy put on the blade."""
    if drag == "linear":
        qx = 0.5 * WATER * beam.radius * current  # eq. 9: A V per length
    else:
        qx = WATER * beam.radius * 1.2 * current**2  # 1/2 rho V^2 2 r C_D, C_D = 1.2 (Re < 5e5)
    qz = (WATER - beam.density) * math.pi * beam.radius**2 * GRAVITY
    return qx, qz


def drag_bent(beam: Cantilever, drag: str, current: float,
              settings: Settings | None = None) -> dict:
    """A buoyant blade in a uniform current, against solve_bvp's elastica."""
    settings = settings or Settings()
    settings.drag, settings.current = drag, current
    shape = settle(build(beam, settings))
    if settings.drag_direction == "normal":
        s, reference, _ = elastica_flow_bvp(beam, drag, current, settings.skin_friction,
                                            continuation=8)
    else:
        s, reference = elastica_bvp(beam, drag_loads(beam, drag, current))
    arc = np.linspace(0.0, beam.length, beam.nodes)
    x_at = np.interp(arc, s, reference[:, 0])
    z_at = np.interp(arc, s, reference[:, 1])
    tip_distance = math.hypot(reference[-1, 0], reference[-1, 1])
    return {"drag": drag, "direction": settings.drag_direction, "current": current,
            "tip": [float(reference[-1, 0]), float(reference[-1, 1])],
            "solver_tip": [float(shape[-1, 0]), float(shape[-1, 2])],
            "error_tip": math.hypot(shape[-1, 0] - reference[-1, 0],
                                    shape[-1, 2] - reference[-1, 1]) / tip_distance,
            "error_shape": float(np.max(np.hypot(shape[:, 0] - x_at, shape[:, 2] - z_at)))
            / beam.length, "reference_shape": reference, "solver_shape": shape}


def drag_direction(beam: Cantilever, drag: str, load: float) -> dict:
    """A neutrally buoyant cantilever in a current whose along-the-flow drag per length would be
    q = load E I / L^3: the tip under the paper's along-the-flow drag and under the normal drag,
    both against the elastica with normal drag (no skin friction)."""
    EI, L = beam.bending_stiffness, beam.length
    q = load * EI / L**3
    current = q / (0.5 * WATER * beam.radius) if drag == "linear" else math.sqrt(
        q / (WATER * beam.radius * 1.2))
    _, reference, _ = elastica_flow_bvp(beam, drag, current, 0.0, continuation=10)
    row = {"drag": drag, "load": load, "current": current,
           "tip": [float(reference[-1, 0]), float(reference[-1, 1])]}
    for direction in ("flow", "normal"):
        settings = Settings(drag=drag, current=current, drag_direction=direction,
                            skin_friction=0.0)
        tip = settle(build(beam, settings))[-1]
        row[direction] = math.hypot(tip[0] - reference[-1, 0], tip[2] - reference[-1, 1]) / L
    return row


def convergence(beam: Cantilever, alpha: float, counts) -> list[dict]:
    """The tip-load error at alpha against the node count, with the order it shows."""
    _, deflection, _ = elastica_tip_load(alpha)
    rows = []
    for n in counts:
        b = Cantilever(beam.length, beam.radius, beam.young_modulus, beam.density, n)
        tip = tip_loaded(b, alpha * b.bending_stiffness / b.length**2)[-1, 0] / b.length
        rows.append({"nodes": n, "error": abs(tip / deflection - 1.0)})
    for previous, row in zip(rows, rows[1:]):
        row["order"] = math.log(previous["error"] / row["error"]) / math.log(
            (row["nodes"] - 1) / (previous["nodes"] - 1))
    return rows


def paper_law(beam: Cantilever, alphas) -> dict:
    """The paper's law on the same cases: K chosen so that it matches the small tip deflection,
    then the uniform load and the large deflections compared as the beam's are."""
    tip_load = 3.0 * beam.bending_stiffness * 1e-3 / beam.length**2
    # A first guess from the law's small-angle form (every joint turns by about P / (k L),
    # k = r^2 K), then two corrections: in the small-deflection range the tip moves as 1 / K.
    h = beam.spacing
    stiffness = tip_load * beam.length / (2.0 * beam.radius**2 * h * h * 1e-3)
    for _ in range(2):
        probe = Settings(bending="paper", stiffness=stiffness)
        tip = tip_loaded(beam, tip_load, probe)[-1, 0]
        stiffness *= tip / (1e-3 * beam.length)
    matched = Settings(bending="paper", stiffness=stiffness)
    return {"stiffness": stiffness, "small": small_deflection(beam, matched),
            "large": large_deflection(beam, alphas, matched)}


def released(beam: Cantilever, drag: str, seconds: float, time_step: float, substeps: int):
    """A fiber released from a small tip deflection in still water: the tip's deflection every
    step after the release, in the dynamic mode."""
    world = anemone.World(bending="beam", mode="paper", drag=drag, time_step=time_step,
                          substeps=substeps, structural_damping=0.0, threads=1)
    z = np.linspace(0.0, beam.length, beam.nodes)
    world.add_fiber(np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=1),
                    np.full(beam.nodes, beam.radius), density=beam.density,
                    young_modulus=beam.young_modulus)
    # Bent by a tip load to 1e-2 L by the quasi-static solver, then let go at rest in the
    # dynamic mode (which keeps the shape and starts with every rate at zero).
    world.set_external_force(0, beam.nodes - 1,
                             [3.0 * beam.bending_stiffness * 1e-2 / beam.length**2, 0.0, 0.0])
    settle(world)
    world.set_solver_mode("dynamic")
    world.clear_external_forces()
    steps = int(round(seconds / time_step))
    times = time_step * np.arange(1, steps + 1)
    tips = np.empty(steps)
    for k in range(steps):
        world.step()
        tips[k] = world.positions()[-1, 0]
    return times, tips


def sway_frequency(beam: Cantilever, seconds: float = 5.0) -> dict:
    """The first natural frequency in still water against Euler-Bernoulli's. The quadratic drag
    is zero at rest and damps nothing to first order, so the sway is free: its period is the
    mean spacing of the upward zero crossings."""
    time_step = 0.01
    times, tips = released(beam, "quadratic", seconds, time_step, substeps=10)
    up = np.nonzero((tips[:-1] < 0.0) & (tips[1:] >= 0.0))[0]
    crossings = times[up] - tips[up] * time_step / (tips[up + 1] - tips[up])
    frequency = 1.0 / float(np.mean(np.diff(crossings))) if crossings.size >= 2 else math.nan
    expected = natural_frequency(beam)
    return {"frequency": frequency, "euler_bernoulli": expected,
            "error": frequency / expected - 1.0, "times": times, "tips": tips}


def sway_damping(beam: Cantilever, seconds: float = 2.0) -> dict:
    """The sway's decay under the linear drag against the linearised drag's: a drag c = 1/2 rho r
    per length on a fiber of mass mu per length (with the added mass) damps every mode alike,
    its amplitude as exp(-c t / (2 mu)). Measured from successive peaks; fine substeps, so that
    backward Euler's own damping (about omega^2 h / 2) stays small."""
    time_step, substeps = 0.005, 20
    times, tips = released(beam, "linear", seconds, time_step, substeps)
    peaks = np.nonzero((tips[1:-1] > tips[:-2]) & (tips[1:-1] >= tips[2:]) & (tips[1:-1] > 0))[0]
    peaks += 1
    rate = -np.polyfit(times[peaks], np.log(tips[peaks]), 1)[0] if peaks.size >= 3 else math.nan
    fiber_density = beam.density if beam.density > 0 else WATER
    mass = (fiber_density + WATER) * math.pi * beam.radius**2
    expected = 0.5 * WATER * beam.radius / (2.0 * mass)
    # What backward Euler itself gives a mode x'' + 2 sigma x' + omega^2 x = 0 at the substep h:
    # the decay of the largest eigenvalue of its update of (x', x).
    h, omega = time_step / substeps, 2.0 * math.pi * natural_frequency(beam)
    d = 1.0 + 2.0 * expected * h + (omega * h) ** 2
    update = np.array([[1.0 / d, -h * omega**2 / d], [h / d, 1.0 - (h * omega) ** 2 / d]])
    discrete = -math.log(max(abs(np.linalg.eigvals(update)))) / h
    return {"decay_rate": float(rate), "expected": expected, "error": rate / expected - 1.0,
            "backward_euler": discrete, "error_backward_euler": rate / discrete - 1.0,
            "times": times, "tips": tips}


def kelp_scene() -> dict:
    """scenes/kelp-beam.toml's stipe, as the scene describes it (length, radius, E, density,
    nodes), released in still water: its free sway period against Euler-Bernoulli's."""
    scene = anemone.load_scene(SCENES / "kelp-beam.toml")
    world = anemone.World(scene.select_fibers([0]))
    fiber, rest = world.fiber(0), world.positions()
    stipe = Cantilever(length=float(np.sum(np.linalg.norm(np.diff(rest, axis=0), axis=1))),
                       radius=fiber["radii"][0], young_modulus=fiber["young_modulus"],
                       density=fiber["density"], nodes=fiber["node_count"])
    sway = sway_frequency(stipe, seconds=12.0)
    return {"young_modulus": stipe.young_modulus, "length": stipe.length,
            "radius": stipe.radius, "period": 1.0 / sway["frequency"],
            "euler_bernoulli_period": 1.0 / sway["euler_bernoulli"]}


# ---- the report ---------------------------------------------------------------------------------

ALPHAS = (0.1, 0.5, 1.0, 2.0, 5.0, 10.0)
NODE_COUNTS = (10, 20, 40, 80)


def run_all() -> dict:
    beam = Cantilever()
    blade = Cantilever(length=0.5, radius=0.004, young_modulus=2e7, density=950.0)
    return {
        "beam": {"length": beam.length, "radius": beam.radius,
                 "young_modulus": beam.young_modulus, "nodes": beam.nodes},
        "small": small_deflection(beam),
        "large": large_deflection(beam, ALPHAS),
        "drag": [drag_bent(blade, "linear", 0.2), drag_bent(blade, "quadratic", 0.2),
                 drag_bent(blade, "linear", 0.2, Settings(drag_direction="normal")),
                 drag_bent(blade, "quadratic", 0.2, Settings(drag_direction="normal"))],
        "direction": [drag_direction(beam, "linear", 10.0), drag_direction(beam, "quadratic", 30.0)],
        "convergence": convergence(beam, 1.0, NODE_COUNTS),
        "paper": paper_law(beam, ALPHAS),
        "sway": sway_frequency(Cantilever(length=0.5, radius=0.005, young_modulus=6.5e7,
                                          nodes=20)),
        "damping": sway_damping(Cantilever(length=0.5, radius=0.02, young_modulus=3.7e7,
                                           nodes=20)),
        "kelp": kelp_scene(),
    }


def percent(x: float) -> str:
    return f"{100.0 * x:+.3f} %"


def markdown(results: dict) -> str:
    small, paper = results["small"], results["paper"]
    lines = ["| case | beam law | paper law (K matched on the tip load) |", "|---|---|---|",
             f"| tip load, P L^3 / (3 E I) | {percent(small['tip_load'])} "
             f"| {percent(paper['small']['tip_load'])} |",
             f"| uniform load, q L^4 / (8 E I) | {percent(small['uniform_load'])} "
             f"| {percent(paper['small']['uniform_load'])} |", "",
             "| P L^2 / (E I) | elastica deflection / L | beam law | error | paper law error |",
             "|---|---|---|---|---|"]
    for row, paper_row in zip(results["large"], paper["large"]):
        lines.append(f"| {row['alpha']:g} | {row['deflection']:.5f} | "
                     f"{row['solver_deflection']:.5f} | {percent(row['error_deflection'])} | "
                     f"{percent(paper_row['error_deflection'])} |")
    lines += ["", "| drag | direction | tip (x, z), solve_bvp, m | beam law, m | tip error / tip "
              "distance | largest shape error / L |", "|---|---|---|---|---|---|"]
    for row in results["drag"]:
        lines.append(f"| {row['drag']} | {row['direction']} | "
                     f"({row['tip'][0]:.4f}, {row['tip'][1]:.4f}) | "
                     f"({row['solver_tip'][0]:.4f}, {row['solver_tip'][1]:.4f}) | "
                     f"{100 * row['error_tip']:.3f} % | {100 * row['error_shape']:.3f} % |")
    lines += ["", "| drag, load q L^3 / (E I) | current, m/s | tip error / L, along-the-flow drag "
              "| tip error / L, normal drag |", "|---|---|---|---|"]
    for row in results["direction"]:
        lines.append(f"| {row['drag']}, {row['load']:g} | {row['current']:.3f} | "
                     f"{100 * row['flow']:.2f} % | {100 * row['normal']:.3f} % |")
    lines += ["", "| nodes | tip error at P L^2 / (E I) = 1 | order |", "|---|---|---|"]
    for row in results["convergence"]:
        order = f"{row['order']:.2f}" if "order" in row else ""
        lines.append(f"| {row['nodes']} | {row['error']:.2e} | {order} |")
    sway, damping = results["sway"], results["damping"]
    lines += ["", "| dynamic mode, 20 nodes | reference | beam law | error |", "|---|---|---|---|",
              f"| first natural frequency, Hz | {sway['euler_bernoulli']:.4f} (Euler-Bernoulli) "
              f"| {sway['frequency']:.4f} | {percent(sway['error'])} |",
              f"| decay rate of the sway, 1/s | {damping['expected']:.4f} (c / (2 mu)) "
              f"| {damping['decay_rate']:.4f} | {percent(damping['error'])} |",
              f"| same, with backward Euler's own damping at the substep | "
              f"{damping['backward_euler']:.4f} | {damping['decay_rate']:.4f} | "
              f"{percent(damping['error_backward_euler'])} |"]
    kelp = results["kelp"]
    lines += ["", "| scenes/kelp-beam.toml, free sway in still water | period, s |", "|---|---|",
              f"| Euler-Bernoulli, E = {kelp['young_modulus']:.3g} Pa | "
              f"{kelp['euler_bernoulli_period']:.3f} |",
              f"| dynamic mode, beam law | {kelp['period']:.3f} |"]
    return "\n".join(lines) + "\n"


def plot(results: dict, out: pathlib.Path) -> list[pathlib.Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def save(figure, path: pathlib.Path) -> pathlib.Path:
        figure.tight_layout()
        figure.savefig(path, dpi=110)
        plt.close(figure)
        return path

    written = []
    figure, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    alphas = [r["alpha"] for r in results["large"]]
    fine = np.linspace(0.05, 10.0, 200)
    axes[0].plot(fine, [elastica_tip_load(a)[1] for a in fine], "k-", label="elastica (exact)")
    axes[0].plot(alphas, [r["solver_deflection"] for r in results["large"]], "o",
                 label="beam law, 40 nodes")
    axes[0].plot(alphas, [r["solver_deflection"] for r in results["paper"]["large"]], "s",
                 mfc="none", label="paper law, K matched at small loads")
    axes[0].plot(list(BISSHOPP_DRUCKER), [v[0] for v in BISSHOPP_DRUCKER.values()], "x",
                 color="tab:red", label="Bisshopp & Drucker (1945)")
    axes[0].set_xlabel("P L² / (E I)")
    axes[0].set_ylabel("tip deflection / L")
    axes[0].set_title("Cantilever under a tip load")
    axes[0].legend(fontsize=8)
    for row, colour in zip(results["drag"], ("tab:blue", "tab:orange")):
        axes[1].plot(row["reference_shape"][:, 0], row["reference_shape"][:, 1], "-",
                     color=colour, label=f"solve_bvp, {row['drag']} drag")
        axes[1].plot(row["solver_shape"][:, 0], row["solver_shape"][:, 2], "o", ms=3,
                     color=colour, label=f"beam law, {row['drag']} drag")
    axes[1].set_aspect("equal")
    axes[1].set_xlabel("x (m), along the current")
    axes[1].set_ylabel("z (m)")
    axes[1].set_title("Buoyant blade in a 0.2 m/s current")
    axes[1].legend(fontsize=8)
    written.append(save(figure, out / "validation-elastica.png"))

    figure, axis = plt.subplots(figsize=(5, 3.6))
    rows = results["convergence"]
    counts = [r["nodes"] for r in rows]
    axis.loglog(counts, [r["error"] for r in rows], "o-", label="beam law")
    axis.loglog(counts, [rows[0]["error"] * ((counts[0] - 1) / (n - 1)) ** 2 for n in counts],
                "k--", label="second order")
    axis.set_xlabel("nodes")
    axis.set_ylabel("|tip error| at P L² / (E I) = 1")
    axis.legend()
    written.append(save(figure, out / "validation-convergence.png"))

    figure, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    sway, damping = results["sway"], results["damping"]
    axes[0].plot(sway["times"], 1e3 * sway["tips"], "-", lw=1)
    axes[0].set_title(f"Free sway: {sway['frequency']:.4f} Hz "
                      f"(Euler-Bernoulli {sway['euler_bernoulli']:.4f} Hz)")
    axes[0].set_xlabel("s after the release")
    axes[0].set_ylabel("tip deflection (mm)")
    envelope = damping["tips"][0] * np.exp(-damping["expected"] * damping["times"])
    axes[1].plot(damping["times"], 1e3 * damping["tips"], "-", lw=1, label="beam law")
    axes[1].plot(damping["times"], 1e3 * envelope, "k--", lw=1,
                 label="exp(-c t / (2 mu)), linearised drag")
    axes[1].set_title("Sway damped by the linear drag")
    axes[1].set_xlabel("s after the release")
    axes[1].legend(fontsize=8)
    written.append(save(figure, out / "validation-sway.png"))
    return written


def write_report(results: dict, out: pathlib.Path) -> None:
    """validation.md (the tables), results.json and the plots, into `out`."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "validation.md").write_text(markdown(results))
    plot(results, out)

    def plain(value):
        if isinstance(value, np.ndarray):
            return value.tolist()
        raise TypeError(type(value))

    (out / "results.json").write_text(json.dumps(results, default=plain, indent=1))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, required=True, help="folder for the report")
    args = parser.parse_args(argv)
    results = run_all()
    write_report(results, args.out)
    print(markdown(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
