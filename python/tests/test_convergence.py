"""The quasi-static solve under strong loads, with the default settings
(python/validation/convergence.py, docs/validation.md#quasi-static-convergence): it settles, to
the elastica, and reports the flips it backed off from."""

import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "validation"))
import convergence  # noqa: E402


@pytest.mark.parametrize("case", list(convergence.cases(quick=True)),
                         ids=lambda c: f"{c['precision']}-" + (f"tip{c['tip']:g}" if "tip" in c
                                                               else f"uniform{c['uniform']:g}"))
def test_strong_loads_settle_on_the_elastica(case):
    row = convergence.solve(max_steps=3000, **case)
    assert row["steps"] is not None, "did not settle"
    # 40 nodes: the discretisation's own error grows with the load, to 0.33 % L at w = 1000.
    assert row["tip_error"] < 5e-3


def test_the_reference_matches_bisshopp_and_drucker():
    import beam
    for alpha, (deflection, along) in beam.BISSHOPP_DRUCKER.items():
        across, height = convergence.elastica_tip(alpha, 0.0)
        assert across == pytest.approx(deflection, abs=1.5e-4)
        assert height == pytest.approx(along, abs=1.5e-4)
