"""The beam bending law against the classical cantilever solutions (python/validation/beam.py,
docs/validation.md), held to the tolerances the docs state; the report and its plots are written
into a temporary folder, as `beam.py --out` writes them for the docs."""

import math
import pathlib
import re
import sys

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "validation"))
import beam  # noqa: E402


@pytest.fixture(scope="module")
def results():
    return beam.run_all()


def test_the_exact_elastica_reproduces_bisshopp_and_druckers_table():
    # The reference itself, checked against the published values (4 digits).
    for alpha, (deflection, along) in beam.BISSHOPP_DRUCKER.items():
        _, d, a = beam.elastica_tip_load(alpha)
        assert d == pytest.approx(deflection, abs=1.5e-4)
        assert a == pytest.approx(along, abs=1.5e-4)


def test_solve_bvp_agrees_with_the_exact_elastica():
    # The two references agree with each other, so the drag cases' reference is trusted too.
    b = beam.Cantilever()
    for alpha in (1.0, 5.0):
        _, deflection, along = beam.elastica_tip_load(alpha)
        _, shape = beam.elastica_bvp(b, tip=(alpha * b.bending_stiffness / b.length**2, 0.0))
        assert shape[-1, 0] / b.length == pytest.approx(deflection, rel=1e-6)
        assert shape[-1, 1] / b.length == pytest.approx(along, rel=1e-6)


def test_small_deflections_follow_euler_bernoulli_within_half_a_percent(results):
    assert abs(results["small"]["tip_load"]) < 5e-3
    assert abs(results["small"]["uniform_load"]) < 5e-3


def test_large_deflections_follow_the_elastica_within_half_a_percent(results):
    assert [row["alpha"] for row in results["large"]] == list(beam.ALPHAS)
    for row in results["large"]:
        assert abs(row["error_deflection"]) < 5e-3, row
        assert abs(row["error_along"]) < 5e-3, row


def test_a_buoyant_blade_in_a_current_follows_solve_bvp_within_one_percent(results):
    assert {row["drag"] for row in results["drag"]} == {"linear", "quadratic"}
    for row in results["drag"]:
        # Bent well past small deflections, so the case tests the elastica.
        assert row["tip"][0] > 0.2 * beam.Cantilever().length
        assert row["error_tip"] < 1e-2
        assert row["error_shape"] < 1e-2


def test_the_normal_drag_follows_its_elastica_where_the_along_the_flow_drag_does_not(results):
    # The paper's drag pushes a bent blade as hard as a straight one: several % of the length
    # off the elastica whose drag acts across the blade; the normal drag is on it.
    assert {row["direction"] for row in results["drag"]} == {"flow", "normal"}
    for row in results["direction"]:
        assert row["normal"] < 5e-3, row
        assert row["flow"] > 5e-2, row


def test_the_error_falls_as_the_square_of_the_spacing(results):
    rows = results["convergence"]
    assert [r["nodes"] for r in rows] == list(beam.NODE_COUNTS)
    for row in rows[1:]:
        assert row["order"] == pytest.approx(2.0, abs=0.15)


def test_the_paper_law_matched_at_small_loads_departs_from_the_beam(results):
    # A documented comparison: with K fitted to one case, the paper's law misses the others.
    paper = results["paper"]
    assert abs(paper["small"]["tip_load"]) < 1e-3  # the case K was fitted to
    assert abs(paper["small"]["uniform_load"]) > 0.1
    assert max(abs(r["error_deflection"]) for r in paper["large"]) > 0.05


def test_the_dynamic_mode_sways_at_euler_bernoullis_first_frequency_within_two_percent(results):
    sway = results["sway"]
    assert sway["frequency"] == pytest.approx(sway["euler_bernoulli"], rel=2e-2)


def test_the_linear_drag_damps_the_sway_as_its_linearisation_says(results):
    # Against the physics within 3 %, and within 0.5 % once backward Euler's own damping at the
    # substep (about 2 % here) is counted: the scheme is what the docs say it is.
    damping = results["damping"]
    assert damping["decay_rate"] == pytest.approx(damping["expected"], rel=3e-2)
    assert damping["decay_rate"] == pytest.approx(damping["backward_euler"], rel=5e-3)


def test_the_kelp_scene_sways_at_the_period_the_docs_state(results):
    # docs/validation.md states the period; the scene's stipe, released in still water, sways
    # at it (and at Euler-Bernoulli's) within 2 %.
    docs = pathlib.Path(__file__).resolve().parents[2] / "docs" / "validation.md"
    stated = re.search(r"sways freely with a period of \*\*([0-9.]+) s\*\*", docs.read_text())
    assert stated, "docs/validation.md no longer states the kelp scene's period"
    kelp = results["kelp"]
    assert kelp["period"] == pytest.approx(float(stated.group(1)), rel=2e-2)
    assert kelp["period"] == pytest.approx(kelp["euler_bernoulli_period"], rel=2e-2)


def test_the_report_and_its_plots_are_written(results, tmp_path):
    beam.write_report(results, tmp_path)
    text = (tmp_path / "validation.md").read_text()
    assert "| tip load, P L^3 / (3 E I) |" in text
    for name in ("validation-elastica.png", "validation-convergence.png", "validation-sway.png"):
        image = tmp_path / name
        assert image.stat().st_size > 10000
        import matplotlib.image

        pixels = matplotlib.image.imread(image)
        assert float(np.std(pixels[..., :3])) > 0.05  # a drawn figure, not a blank one
