"""Component values of the circuit (23)-(26) -> the dimensionless parameters (30) (erratum 7)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from linkage.reduced import NOMINAL_COMPONENTS, circuit_parameters
from linkage.reduced.circuit import to_physical


def test_nominal_components_reproduce_30():
    p = circuit_parameters()
    assert p["mu"] == pytest.approx(0.07497, abs=5e-6)
    assert p["nu"] == pytest.approx(1.73156, abs=5e-6)
    assert p["gamma"] == pytest.approx(0.05, abs=5e-7)
    assert p["Omega"] == pytest.approx(20.1062, abs=5e-5)
    assert p["t0_s"] == pytest.approx(1.6e-4)


def test_r1_of_2_5_kohm_gives_the_non_hyperbolic_case():
    assert circuit_parameters(R1=2500.0)["mu"] == pytest.approx(0.4544, abs=5e-5)


def test_the_caption_value_of_alpha_does_not_reproduce_30():
    """Fig. 16's 0.0039 S contradicts its own 2.602 kOhm: with it mu would be far negative."""
    assert circuit_parameters(alpha=0.0039)["mu"] < -10


def test_mu_is_linear_in_the_negative_conductance():
    a, b = circuit_parameters(g=1 / 2530), circuit_parameters(g=2 / 2530)
    slope = 2 * NOMINAL_COMPONENTS["R"] * math.sqrt(
        NOMINAL_COMPONENTS["R0"] * NOMINAL_COMPONENTS["C0"] / (NOMINAL_COMPONENTS["R"] * NOMINAL_COMPONENTS["C"]))
    assert b["mu"] - a["mu"] == pytest.approx(slope / 2530)


def test_bad_components_are_refused():
    with pytest.raises(TypeError, match="R99"):
        circuit_parameters(R99=1.0)
    with pytest.raises(ValueError, match="C0"):
        circuit_parameters(C0=-1e-9)


def test_to_physical_inverts_the_normalisation_25():
    """theta_dot = k U (22) in seconds: u / t0 = k U, and w = 2 k R0 C0 W."""
    p = circuit_parameters()
    X = np.array([[0.1, 0.2, 0.3, 0.5, -0.2, 0.1, 0.7]])
    t_s, th, U, W = to_physical(X, [2.0])
    c = NOMINAL_COMPONENTS
    assert t_s[0] == pytest.approx(2.0 * p["t0_s"])
    np.testing.assert_allclose(X[0, 3:6] / p["t0_s"], c["k"] * U[0])
    assert W[0] * 2 * c["k"] * c["R0"] * c["C0"] == pytest.approx(0.7)
    np.testing.assert_array_equal(th, X[:, :3])
