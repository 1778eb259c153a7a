"""The exact linkage model on F(theta; r, R) = 0: multiplier, constraint, and the limit r -> 0."""

from __future__ import annotations

import numpy as np
import pytest
from reduced_helpers import wrap

from linkage.geometry import closure, closure_grad
from linkage.reduced import make_reduced


@pytest.mark.parametrize("torque, r, R", [("self", 0.1, 1.0), ("energy", 0.3, 1.0), ("none", 0.2, 1.05)])
def test_exact_multiplier_is_the_one_a_finite_difference_of_F_demands(torque, r, R):
    """The exact model's multiplier keeps F_ddot = 0.

    F_ddot(lambda) = F_ddot(0) - lambda |grad F|^2 along theta + w t + a t^2 / 2 (central
    differences of linkage.geometry.closure): the demanded multiplier is F_ddot(0) / |grad F|^2.
    """
    s = make_reduced("exact", torque=torque, r=r, R=R)
    for seed in range(4):
        x = s.initial_state(seed)
        x[3:6] *= 0.5 / np.linalg.norm(x[3:6])
        f = s.vector_field(x)
        lam = s.multiplier(x)
        g = closure_grad(x[:3], r, R)
        M = f[3:6] + lam * g
        h = 2e-4

        def fdd(acc, x=x, h=h):
            F = [closure(x[:3] + x[3:6] * t + 0.5 * acc * t * t, r, R) for t in (-h, 0.0, h)]
            return (F[0] - 2 * F[1] + F[2]) / h**2

        f0 = fdd(M)
        gg = f0 - fdd(M - g)
        assert gg == pytest.approx(g @ g, rel=1e-5)
        assert lam == pytest.approx(f0 / gg, rel=1e-5, abs=5e-8 / gg)  # FD error of f0 ~ 1e-8
        assert abs(fdd(f[3:6])) < 1e-5 * abs(f0) + 5e-8  # round-off of F ~ 2e-16 / h^2 ~ 1e-8


def test_exact_model_keeps_F_and_F_dot_zero():
    s = make_reduced("exact", torque="self", mu=0.3, r=0.2)
    X = s.trajectory(s.initial_state(1), 0.0, 0.02, 2000, 50)  # 1e5 steps
    o = s.observe(X)
    assert np.max(o["residual"]) < 1e-12
    F = closure(X[:, :3], 0.2, 1.0)
    assert np.max(np.abs(F)) < 1e-12


def test_exact_model_without_torque_conserves_energy():
    s = make_reduced("exact", torque="none", W=0.3, r=0.1)
    X = s.trajectory(s.initial_state(0), 0.0, 0.01, 100, 1000)
    assert np.max(np.abs(s.observe(X)["W"] / 0.3 - 1)) < 1e-9


def test_exact_model_tends_to_the_hinge_model_at_first_order_in_r():
    """The exact model tends to the hinge model as r -> 0.

    R = 1, r -> 0: F = -(r/3) sum cos theta + O(r^2). From a state on the Schwarz surface
    (projected onto F = 0), the trajectories differ at t = 5 by C r with C ~ 0.8: order 1.
    """
    h = make_reduced("geodesic", W=0.3)
    x0 = h.initial_state(2)
    dt, n = 0.005, 1000
    xh = h.advance(x0, 0.0, dt, n)
    rs = np.array([0.02, 0.01, 0.005])
    err, shift, field = [], [], []
    for r in rs:
        e = make_reduced("exact", torque="none", W=0.3, r=r)
        xe0 = e.project(x0)
        shift.append(np.linalg.norm(wrap(xe0 - x0)))
        field.append(np.linalg.norm(e.vector_field(xe0) - h.vector_field(x0)))
        err.append(np.linalg.norm(wrap(e.advance(xe0, 0.0, dt, n) - xh)))
    for q in (err, shift, field):
        order = np.polyfit(np.log(rs), np.log(q), 1)[0]
        assert 0.95 < order < 1.05, (q, order)
    assert 0.3 < err[-1] / rs[-1] < 3.0


def test_exact_model_refuses_states_off_its_surface_and_projects_near_ones():
    s = make_reduced("exact", r=0.1)
    x = s.initial_state(0)
    y = x.copy()
    y[0] += 1e-3
    with pytest.raises(ValueError, match="off the constraint"):
        s.advance(y, 0.0, 0.02, 1)
    z = s.project(y)
    assert s.residual(z) < 1e-13
    y = x.copy()
    y[0] += 1e-8  # within input_tol: projected first
    assert s.residual(s.advance(y, 0.0, 0.02, 1)) < 1e-13
