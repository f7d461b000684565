"""A buoyant blade's reconfiguration against Luhar and Nepf's (2011) model
(python/validation/luhar_nepf.py, docs/validation.md#luhar-and-nepf): the effective length and
the deflected height within 2 % of their model's exact answer, on a coarse set of cases; the
script runs the full grid (Ca 0.1 to 1000, B 0 to 100)."""

import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "validation"))
import luhar_nepf  # noqa: E402


@pytest.mark.parametrize("ca,b", [(1.0, 0.0), (100.0, 0.0), (1000.0, 0.0), (10.0, 10.0),
                                  (100.0, 100.0)])
def test_the_blade_reconfigures_as_their_model(ca, b):
    row = luhar_nepf.compare(ca, b)
    assert row["steps"] is not None, "did not settle"
    assert abs(row["error"]) < 0.02, row
    assert abs(row["height_error"]) < 0.02, row


def test_their_fit_is_close_to_their_model():
    # The reference itself: their fit is within the scatter they report (about 10 %) of the
    # model it summarises, and l_e / l falls from about 1 towards Ca^(-1/3).
    for ca, b in [(0.1, 0.0), (10.0, 1.0), (1000.0, 0.0), (100.0, 100.0)]:
        exact = luhar_nepf.reference(ca, b)["effective_length"]
        assert exact == pytest.approx(luhar_nepf.luhar_nepf_fit(ca, b), rel=0.1)
    assert luhar_nepf.reference(0.1, 0.0)["effective_length"] > 0.99
