"""Convergence orders on a short horizon: twin -> massive in solref and step, twin -> exact in rod mass, exact -> hinge in r."""

from __future__ import annotations

import numpy as np
import pytest

from linkage.compare.common import attractor_point
from linkage.compare.convergence import convergence_study, observed_order


@pytest.fixture(scope="module")
def x_hinge():
    return attractor_point("self", 0.06, 1.5, seed=0, transient=300.0)


def test_observed_order_of_a_power_law():
    h = np.array([0.4, 0.2, 0.1, 0.05])
    fit = observed_order(h, 3.0 * h ** 2.5)
    assert fit["order"] == pytest.approx(2.5, abs=1e-12)
    assert fit["prefactor"] == pytest.approx(3.0, rel=1e-12)
    np.testing.assert_allclose(fit["pairwise"], 2.5, atol=1e-12)
    with pytest.raises(ValueError, match="positive"):
        observed_order(h, np.zeros(4))


def test_twin_converges_to_exact_at_first_order_in_rod_mass(x_hinge):
    c = convergence_study("rod_mass", "self", 0.06, 1.5, x_hinge, values=(0.04, 0.02, 0.01), T=10.0)
    assert c["fit"]["order"] == pytest.approx(1.0, abs=0.1)
    assert np.all(np.diff(c["error"]) < 0)


def test_twin_converges_to_massive_at_second_order_in_solref_and_the_leak_dominates(x_hinge):
    """Twin -> massive in solref: the leak and the compliance are both O(tau^2), the leak dominant.

    Against the model with the twin's rods the rod-mass floor is gone: the leak through MuJoCo's
    regulariser and the calibrated closure's compliance are both O(tau^2) (measured 2.00 over
    tau = 0.08 .. 0.00125), the leak ~6700x larger (measured, law (18) mu = 0.06).
    """
    ship = convergence_study("solref", "self", 0.06, 1.5, x_hinge, values=(0.02, 0.01), T=5.0)
    cal = convergence_study("solref_calibrated", "self", 0.06, 1.5, x_hinge, values=(0.02, 0.01), T=5.0)
    assert ship["reference"] == cal["reference"] == "massive r=0.1"
    for c in (ship, cal):
        assert c["fit"]["order"] == pytest.approx(2.0, abs=0.05), c["fit"]
    assert np.all(ship["error"] > 1e3 * cal["error"])


def test_tied_timestep_converges_to_massive_at_second_order(x_hinge):
    c = convergence_study("timestep_tied", "self", 0.06, 1.5, x_hinge, values=(0.01, 0.005, 0.0025), T=10.0)
    assert c["fit"]["order"] == pytest.approx(2.0, abs=0.05), c["fit"]


def test_twin_step_is_fourth_order_at_fixed_solref(x_hinge):
    c = convergence_study("timestep", "self", 0.06, 1.5, x_hinge, values=(0.01, 0.005, 0.0025), T=10.0)
    assert c["fit"]["order"] == pytest.approx(4.0, abs=0.5)


def test_exact_converges_to_hinge_at_first_order_in_r(x_hinge):
    c = convergence_study("r", "self", 0.06, 1.5, x_hinge, values=(0.1, 0.05, 0.025), T=10.0)
    assert c["fit"]["order"] == pytest.approx(1.0, abs=0.15)
    # the distance at t = 0 alone (the two surfaces) is O(r): r = 0.1 gives about 0.09
    assert 0.01 < c["error"][0] < 1.0


def test_unknown_study_is_refused(x_hinge):
    with pytest.raises(ValueError, match="unknown convergence study"):
        convergence_study("nope", "self", 0.06, 1.5, x_hinge)
