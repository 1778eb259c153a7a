"""The adaptive DOP853 integrator for long runs agrees with fine fixed-step RK4 and keeps constraints."""

from __future__ import annotations

import numpy as np
import pytest
from reduced_helpers import wrap

from linkage.reduced import make_reduced


@pytest.mark.parametrize("name, kw", [("hinge", {"torque": "self", "mu": 0.3}), ("circuit", {})])
def test_adaptive_matches_fine_rk4(name, kw):
    s = make_reduced(name, **kw)
    x0 = s.advance(s.initial_state(2), 0.0, s.default_dt, 2000)
    x0[3:6] *= 0.3 / np.linalg.norm(x0[3:6])
    x0 = s.project(x0) if s.constrained else x0
    T = 10.0
    dt = s.default_dt / 4
    ref = s.trajectory(x0, 0.0, dt, 10, round(1.0 / dt))
    X, stats = s.solve(x0, np.arange(1.0, T + 0.5), rtol=1e-11, atol=1e-13)
    assert np.max(np.abs(wrap(X - ref))) < 1e-8
    assert stats["accepted"] > 0 and stats["nfev"] > 13 * stats["accepted"] - 1
    if s.constrained:
        assert np.max(s.observe(X)["residual"]) < 1e-12


def test_adaptive_geodesic_conserves_energy_with_large_steps():
    s = make_reduced("geodesic")
    X, stats = s.solve(s.initial_state(0), [1000.0], rtol=1e-12, atol=1e-14)
    assert abs(s.observe(X)["W"][0] / 0.3 - 1) < 1e-9
    assert stats["accepted"] < 1000 / s.default_dt / 4  # far fewer steps than RK4 needs


def test_adaptive_returns_the_initial_state_at_t0_and_checks_times():
    s = make_reduced("hinge")
    x0 = s.initial_state(0)
    X, _ = s.solve(x0, [0.0, 0.5], t0=0.0)
    np.testing.assert_array_equal(X[0], x0)
    with pytest.raises(ValueError, match="t_eval"):
        s.solve(x0, [2.0, 1.0])
    with pytest.raises(ValueError, match="rtol"):
        s.solve(x0, [1.0], rtol=0.0)
