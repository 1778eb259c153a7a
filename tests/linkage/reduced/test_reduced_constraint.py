"""The constrained systems stay on their constraint; without projection the drift is reported."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from linkage.reduced import ConstraintDriftError, ConstraintDriftWarning, make_reduced


def _max_residual(s, x0, dt, nsamples, every):
    X = s.trajectory(x0, 0.0, dt, nsamples, every)
    return np.max(s.observe(X)["residual"]), X


@pytest.mark.parametrize("name, kw, dt", [
    ("geodesic", {"W": 1.0}, 0.01),
    ("hinge", {"torque": "self", "mu": 0.39}, 0.02),
    ("hinge", {"torque": "energy", "mu": 0.75}, 0.02),
    ("exact", {"torque": "self", "mu": 0.39, "r": 0.1}, 0.02),
])
def test_residual_below_1e_12_over_1e5_steps(name, kw, dt):
    s = make_reduced(name, **kw)
    res, _X = _max_residual(s, s.initial_state(4), dt, 100_000, 1)  # every step checked
    assert res < 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("name, kw", [("hinge", {"torque": "self", "mu": 0.39}),
                                      ("geodesic", {"W": 1.0}),
                                      ("exact", {"torque": "self", "mu": 0.39, "r": 0.1})])
def test_residual_below_1e_12_over_1e7_steps(name, kw):
    s = make_reduced(name, **kw)
    x = s.initial_state(4)
    worst = 0.0
    for _chunk in range(10):  # 10 x 1e6 steps, every 5th state checked
        res, X = _max_residual(s, x, 0.02, 200_000, 5)
        worst = max(worst, res)
        x = X[-1]
    assert worst < 1e-12


def test_without_projection_the_drift_is_detected_and_raised():
    s = make_reduced("hinge", torque="self", mu=0.39, project=False, drift_tol=1e-9)
    x = s.initial_state(4)
    x = make_reduced("hinge", torque="self", mu=0.39).advance(x, 0.0, 0.05, 10_000)  # lively
    with pytest.raises(ConstraintDriftError, match="drift_tol"):
        s.advance(x, 0.0, 0.05, 200_000)
    # the same run projected stays on the surface: the test above can fail
    p = make_reduced("hinge", torque="self", mu=0.39)
    assert p.residual(p.advance(x, 0.0, 0.05, 200_000)) < 1e-12


def test_without_projection_observe_reports_the_residual_and_warn_mode_warns():
    s = make_reduced("hinge", torque="self", mu=0.39, project=False, drift_tol=1e-9, on_drift="warn")
    x = make_reduced("hinge", torque="self", mu=0.39).advance(s.initial_state(4), 0.0, 0.05, 10_000)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        X = s.trajectory(x, 0.0, 0.05, 100, 2000)
    assert any(issubclass(w.category, ConstraintDriftWarning) for w in rec)
    res = s.observe(X)["residual"]
    assert res[-1] > 1e-9 and s.max_residual > 1e-9
    assert s.max_residual >= res.max() * (1 - 1e-12)


def test_small_drift_within_tolerance_passes_silently_but_is_recorded():
    s = make_reduced("geodesic", project=False, drift_tol=1e-6)
    x = s.advance(s.initial_state(0), 0.0, 0.01, 1000)
    assert 0 < s.max_residual < 1e-6
    assert s.residual(x) <= s.max_residual + 1e-15  # kernel and library trig differ by an ulp


def test_unprojected_run_refuses_an_input_already_beyond_the_tolerance():
    s = make_reduced("hinge", project=False, drift_tol=1e-10)
    x = s.initial_state(0)
    x[0] += 1e-6
    with pytest.raises(ConstraintDriftError):
        s.advance(x, 0.0, 0.01, 1)


def test_projected_run_refuses_far_off_inputs_and_projects_near_ones():
    s = make_reduced("hinge")
    x = s.initial_state(0)
    far = x.copy()
    far[1] += 1e-3
    with pytest.raises(ValueError, match="input_tol"):
        s.advance(far, 0.0, 0.02, 1)
    near = x.copy()
    near[1] += 1e-8
    assert s.residual(s.advance(near, 0.0, 0.02, 1)) < 1e-13
    assert s.residual(s.project(far)) < 1e-14


def test_projection_is_idempotent():
    s = make_reduced("hinge")
    x = s.project(s.initial_state(0) + 1e-7)
    np.testing.assert_array_equal(s.project(x), x)


def test_options_are_checked():
    with pytest.raises(TypeError, match="project"):
        make_reduced("potential", project=False)
    with pytest.raises(ValueError, match="on_drift"):
        make_reduced("hinge", on_drift="ignore")
    with pytest.raises(ValueError, match="drift_tol"):
        make_reduced("hinge", drift_tol=0.0)
