"""Tangent maps, Jacobians and divergence against finite differences and analytic identities."""

from __future__ import annotations

import numpy as np
import pytest
from reduced_helpers import lively_state, wrap

from linkage.reduced import make_reduced


def _fd_flow(s, x, t, dt, n, h=1e-6):
    J = np.empty((s.dim, s.dim))
    for j in range(s.dim):
        e = np.zeros(s.dim)
        e[j] = h
        J[:, j] = wrap(s.advance(x + e, t, dt, n) - s.advance(x - e, t, dt, n)) / (2 * h)
    return J


def test_tangent_map_is_the_derivative_of_the_flow(system):
    """advance_tangent equals central differences of advance.

    advance_tangent's V equals central differences of advance (including, for the constrained
    systems, the projection: off-surface perturbations are projected back first).
    """
    x = lively_state(system)
    t, dt, n = 0.3, system.default_dt, 40
    x1, V = system.advance_tangent(x, t, dt, n, np.eye(system.dim))
    np.testing.assert_array_equal(x1, system.advance(x, t, dt, n))
    Vfd = _fd_flow(system, x, t, dt, n)
    assert np.max(np.abs(V - Vfd)) < 1e-7 * max(1.0, np.max(np.abs(V)))


@pytest.mark.parametrize("name", ["hinge", "exact"])
def test_unprojected_tangent_map_is_the_derivative_of_the_unprojected_flow(name):
    s = make_reduced(name, project=False, drift_tol=1.0)
    x = lively_state(make_reduced(name))
    _x1, V = s.advance_tangent(x, 0.0, 0.02, 40, np.eye(6))
    Vfd = _fd_flow(s, x, 0.0, 0.02, 40)
    assert np.max(np.abs(V - Vfd)) < 1e-7 * max(1.0, np.max(np.abs(V)))
    # without projection the normal directions survive (the paper's two neutral exponents)
    assert np.linalg.matrix_rank(V, tol=1e-6) == 6


def test_projected_tangent_vectors_stay_in_the_physical_tangent_space(system):
    x = lively_state(system)
    k = 3
    V0 = np.random.default_rng(0).normal(size=(system.dim, k))
    x1, V = system.advance_tangent(x, 0.0, system.default_dt, 200, V0)
    B = system.tangent_basis(x1)
    np.testing.assert_allclose(B @ (B.T @ V), V, atol=1e-10 * np.abs(V).max())
    if system.constrained:
        assert np.linalg.matrix_rank(system.advance_tangent(x, 0.0, 0.01, 5, np.eye(6))[1],
                                     tol=1e-9) == 4


def test_jacobian_and_divergence_against_finite_differences(system):
    x = lively_state(system)
    t = 0.21
    J = system.jacobian(x, t)
    h = 1e-6
    Jfd = np.column_stack([(system.vector_field(x + h * e, t) - system.vector_field(x - h * e, t)) / (2 * h)
                           for e in np.eye(system.dim)])
    np.testing.assert_allclose(J, Jfd, atol=1e-8 * max(1.0, np.abs(J).max()))
    assert system.divergence(x, t) == pytest.approx(np.trace(Jfd), abs=1e-8)


@pytest.mark.parametrize("torque", ["none", "energy", "self"])
def test_divergence_of_the_hinge_model_has_its_closed_form(torque):
    """The divergence of the hinge model in closed form.

    With S = sum sin^2 theta and S_dot = 2 sum sin cos w, on the surface (derivation in
    docs/systems.md): none: -S_dot/S; energy: 2 mu - 8 nu W - S_dot/S; self:
    3 mu - 3 nu |w|^2 - S_dot/S - sum sin^2(theta_i) (mu - 3 nu w_i^2) / S.
    """
    mu, nu = 0.3, 1.5
    s = make_reduced("hinge", torque=torque) if torque == "none" else \
        make_reduced("hinge", torque=torque, mu=mu, nu=nu)
    for seed in range(5):
        x = s.initial_state(seed)
        x[3:6] *= 0.5 / np.linalg.norm(x[3:6])
        sn, cs, w = np.sin(x[:3]), np.cos(x[:3]), x[3:6]
        S = sn @ sn
        Sd = 2 * (sn * cs) @ w
        W = 0.5 * w @ w
        ref = {"none": -Sd / S,
               "energy": 2 * mu - 8 * nu * W - Sd / S,
               "self": 3 * mu - 3 * nu * (w @ w) - Sd / S - (sn**2) @ (mu - 3 * nu * w**2) / S}[torque]
        assert s.divergence(x) == pytest.approx(ref, abs=1e-12)


def test_mean_divergence_is_the_sum_of_the_physical_exponents():
    """Geodesic: 0 (the divergence is -d log S / dt); energy law on its attractor: -2 mu."""
    g = make_reduced("geodesic")
    e = make_reduced("hinge", torque="energy", mu=0.12)
    for s, target in ((g, 0.0), (e, -0.24)):
        x = s.advance(s.initial_state(1), 0.0, 0.02, 20_000)  # 400 time units: on the attractor
        X = s.trajectory(x, 0.0, 0.02, 20_000, 5)  # 2000 time units
        div = np.array([s.divergence(y) for y in X])
        sn = np.sin(X[:, :3])
        S = (sn * sn).sum(axis=1)
        assert div.mean() == pytest.approx(target, abs=5e-3)
        # the remainder is a total derivative: mean = target - (log S(T) - log S(0)) / T
        assert div.mean() == pytest.approx(target - (np.log(S[-1]) - np.log(S[0])) / 2000, abs=2e-3)


def test_unprojected_tangent_along_the_projected_orbit_keeps_the_two_neutral_directions():
    """project_tangent=False: the unprojected variational step.

    project_tangent=False: the variational RK4 step without the projection's linearisation,
    along the projected orbit; it agrees with the unprojected system to the residual level.
    """
    s = make_reduced("hinge", torque="energy", project_tangent=False)
    free = make_reduced("hinge", torque="energy", project=False, drift_tol=1.0)
    x = lively_state(s)
    x1, V = s.advance_tangent(x, 0.0, 0.02, 40, np.eye(6))
    _y1, W = free.advance_tangent(x, 0.0, 0.02, 40, np.eye(6))
    assert s.residual(x1) < 1e-13
    np.testing.assert_allclose(V, W, atol=1e-10)
    assert np.linalg.matrix_rank(V, tol=1e-6) == 6


@pytest.mark.parametrize("name", ["hinge", "potential"])
def test_compiled_benettin_loop_equals_advance_tangent_and_qr(name):
    s = make_reduced(name)
    x = lively_state(s)
    V0 = s.tangent_basis(x)  # physical frame (k = 4 for the hinge, 6 for the potential model)
    x1, Q, R, div = s.tangent_qr(x, 0.0, 0.02, 10, 30, V0)
    y, W = x, V0
    ref, refR, refd = [], [], []
    for i in range(30):
        y, W = s.advance_tangent(y, 0.2 * i, 0.02, 10, W)
        q, r = np.linalg.qr(W)
        sg = np.where(np.diag(r) < 0, -1.0, 1.0)
        W = q * sg
        refR.append(sg[:, None] * r)
        ref.append(np.log(np.abs(np.diag(r))))
        refd.append(s.divergence(y))
    np.testing.assert_allclose(x1, y, atol=1e-13)
    np.testing.assert_allclose(Q, W, atol=1e-12)
    np.testing.assert_allclose(np.log(np.diagonal(R, axis1=1, axis2=2)), np.array(ref), atol=1e-12)
    np.testing.assert_allclose(R, np.array(refR), atol=1e-11)   # the whole triangle, V = Q R
    np.testing.assert_allclose(div, refd, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(Q.T @ Q, np.eye(Q.shape[1]), atol=1e-14)
    with pytest.raises(ValueError, match="nintervals"):
        s.tangent_qr(x, 0.0, 0.02, 10, 0, V0)
    with pytest.raises(TypeError, match="physical"):
        s.tangent_qr(x, 0.0, 0.02, 10, 1, V0, physical=1)


def test_compiled_orthogonal_projection_equals_tangent_basis():
    """physical=True is the orthogonal projection onto the tangent basis.

    physical=True projects orthogonally onto span(tangent_basis): B B^T V, here for vectors off it
    (project_tangent=False keeps the unprojected RK4 tangent map).
    """
    s = make_reduced("hinge", project_tangent=False)
    x = lively_state(s)
    V0 = np.random.default_rng(3).standard_normal((6, 4))
    x1, Q, R, _ = s.tangent_qr(x, 0.0, 0.02, 10, 1, V0, physical=True)
    _y, W = s.advance_tangent(x, 0.0, 0.02, 10, V0)
    B = s.tangent_basis(x1)
    q, r = np.linalg.qr(B.T @ W)
    sg = np.where(np.diag(r) < 0, -1.0, 1.0)
    np.testing.assert_allclose(Q, B @ (q * sg), atol=1e-11)
    np.testing.assert_allclose(R[0], sg[:, None] * r, atol=1e-11)


@pytest.mark.parametrize("name", ["potential", "hinge"])
def test_dop853_step_is_eighth_order_and_its_tangent_is_the_maps_jacobian(name):
    """The fixed-step DOP853 step: 8th order, and its tangent is the map's Jacobian.

    Fixed-step DOP853 (scheme="dop853"): the error over 4 time units falls ~2^8 per halving of dt
    (against the adaptive DOP853 at rtol 1e-13), and its tangent map equals central differences of
    the same fixed-step map (not of the flow: the map's own Jacobian, to the differences' 1e-8).
    """
    s = make_reduced(name, mu=0.2, nu=1.5) if name == "potential" else make_reduced(name)
    x = lively_state(s)
    ref = s.solve(x, [4.0], rtol=1e-13, atol=1e-13)[0][0]
    V0 = s.tangent_basis(x)
    errs = []
    for n in (4, 8):  # dt = 1, 0.5: errors 1e-7..1e-12, far above the reference's 1e-13
        x1 = s.tangent_qr(x, 0.0, 4.0 / n, n, 1, V0, scheme="dop853")[0]
        errs.append(np.max(np.abs(wrap(x1 - ref))))
    assert errs[1] < 1e-8
    assert 2 ** 6.5 < errs[0] / errs[1] < 2 ** 9.5, errs
    dt, n, h = 0.1, 20, 1e-6
    k = V0.shape[1]
    x1, Q, R, _ = s.tangent_qr(x, 0.0, dt, n, 1, V0, scheme="dop853")
    M = Q @ R[0]  # the map applied to V0
    fd = np.empty_like(M)
    for j in range(k):
        p_ = s.tangent_qr(x + h * V0[:, j], 0.0, dt, n, 1, V0[:, :1], scheme="dop853")[0]
        m_ = s.tangent_qr(x - h * V0[:, j], 0.0, dt, n, 1, V0[:, :1], scheme="dop853")[0]
        fd[:, j] = wrap(p_ - m_) / (2 * h)
    np.testing.assert_allclose(M, fd, atol=1e-7 * max(1.0, np.abs(M).max()))
    with pytest.raises(ValueError, match="scheme"):
        s.tangent_qr(x, 0.0, dt, n, 1, V0, scheme="rk8")
