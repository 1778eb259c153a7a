"""Exact conversions (theta, theta_dot) <-> qpos/qvel, closure gap, physical tangent basis."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from linkage import geometry
from linkage.twin import TwinParams, build_model
from linkage.twin import builder as B
from linkage.twin import state as st

R_PIN = (0.1, 0.3)


def _surface_state(seed: int, r: float, R: float = 1.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    th = geometry.surface_point(seed, r, R)
    w = geometry.project_velocity(th, rng.normal(size=3), r, R)
    return np.concatenate([th, w])


@pytest.mark.parametrize("r", R_PIN)
def test_lift_closes_the_loops_to_round_off(r):
    p = TwinParams(r=r)
    m = build_model(p)
    d = mujoco.MjData(m)
    for seed in range(6):
        x = _surface_state(seed, r)
        q, v = st.lift_arrays(x[:3], x[3:], r, p.R)
        d.qpos[:], d.qvel[:] = q, v
        mujoco.mj_forward(m, d)
        assert np.abs(d.efc_pos).max() < 1e-14
        assert np.abs(d.efc_J.reshape(d.nefc, m.nv) @ d.qvel).max() < 1e-14
        assert st.closure_gap(q, r, p.R) < 1e-14
        # the disk state comes back bit for bit
        assert np.array_equal(st.disk_state(q, v), x)


def test_lift_agrees_with_geometry_placement():
    r, R = 0.2, 1.0
    for seed in range(5):
        x = _surface_state(seed, r)
        phi, phi_dot, P0, P0_dot_k = st.rod_kinematics(x[:3], x[3:], r)
        pl = geometry.place(x[:3], r, R)
        _wt, rates, P0_dot = geometry.placement_rates(x[:3], x[3:], r, R)
        np.testing.assert_allclose(np.remainder(phi - pl.rod_angles + np.pi, 2 * np.pi) - np.pi, 0, atol=1e-13)
        np.testing.assert_allclose(P0, pl.P0, atol=1e-14)
        np.testing.assert_allclose(phi_dot, rates, rtol=1e-10, atol=1e-14)
        np.testing.assert_allclose(P0_dot_k, P0_dot, rtol=1e-10, atol=1e-14)


def test_lift_velocity_is_the_time_derivative():
    """Qvel of the lift is d/dt of its qpos along theta(t) = theta + omega t (on the surface)."""
    r, R = 0.1, 1.0
    x = _surface_state(3, r)
    h = 1e-6
    q1, _ = st.lift_arrays(x[:3] + h * x[3:], x[3:], r, R)
    q0, _ = st.lift_arrays(x[:3] - h * x[3:], x[3:], r, R)
    _q, v = st.lift_arrays(x[:3], x[3:], r, R)
    dq = np.remainder(q1 - q0 + np.pi, 2 * np.pi) - np.pi
    np.testing.assert_allclose(dq / (2 * h), v, rtol=1e-7, atol=1e-9)


def test_lift_is_vectorised():
    r, R = 0.1, 1.0
    X = np.array([_surface_state(s, r) for s in range(4)])
    Q, V = st.lift_arrays(X[:, :3], X[:, 3:], r, R)
    for i in range(4):
        q, v = st.lift_arrays(X[i, :3], X[i, 3:], r, R)
        np.testing.assert_array_equal(Q[i], q)
        np.testing.assert_array_equal(V[i], v)
    np.testing.assert_array_equal(st.disk_state(Q, V), X)


def test_closure_gap_measures_the_rod_end_distance():
    p = TwinParams()
    m = build_model(p)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(5)
    ends = [m.site(n).id for n in B.END_SITES]
    for _ in range(5):
        d.qpos[:] = rng.uniform(-3, 3, 6)
        mujoco.mj_kinematics(m, d)
        e = d.site_xpos[ends]
        want = max(np.linalg.norm(e[1] - e[0]), np.linalg.norm(e[2] - e[0])) / p.R
        assert st.closure_gap(d.qpos, p.r, p.R) == pytest.approx(want, rel=1e-12)


def test_off_surface_lift_gap_is_about_sqrt3_F():
    r, R = 0.1, 1.0
    th = geometry.surface_point(0, r, R) + np.array([1e-4, 0, 0])
    F = geometry.closure(th, r, R)
    q, _ = st.lift_arrays(th, np.zeros(3), r, R)
    assert st.closure_gap(q, r, R) == pytest.approx(np.sqrt(3) * abs(F) / R, rel=0.5)


@pytest.mark.parametrize("r", R_PIN)
def test_physical_basis_keeps_the_constraint_and_its_rate(r):
    R = 1.0
    for seed in range(4):
        x = _surface_state(seed, r)
        Bm = st.physical_basis(x, r, R)
        assert Bm.shape == (6, 4)
        np.testing.assert_allclose(Bm.T @ Bm, np.eye(4), atol=1e-14)
        for j in range(4):
            h = 1e-5
            for sgn in (1, -1):
                y = x + sgn * h * Bm[:, j]
                F = geometry.closure(y[:3], r, R)
                Fd = geometry.closure_grad(y[:3], r, R) @ y[3:]
                assert abs(F) < 1e-9 and abs(Fd) < 1e-9  # second order in h
        # a normal direction breaks them at first order (the test can fail)
        n = np.concatenate([geometry.closure_grad(x[:3], r, R), np.zeros(3)])
        assert abs(geometry.closure(x[:3] + 1e-5 * n[:3], r, R)) > 1e-9


def test_project_state_lands_on_the_surface():
    r, R = 0.1, 1.0
    x = _surface_state(2, r) + 1e-4
    y = st.project_state(x, r, R)
    dF, rate = st.surface_defect(y, r, R)
    assert dF < 1e-13 and rate < 1e-13
    assert np.abs(y - x).max() < 1e-3


@pytest.mark.parametrize("r", R_PIN)
def test_compiled_basis_spans_the_numpy_references_space(r):
    """The compiled physical_basis spans the space of the numpy reference physical_basis_np.

    Equal projectors, both orthonormal; the test can fail: a basis of another state differs at O(1).
    """
    for seed in range(3):
        x = _surface_state(seed, r)
        Bc, Bn = st.physical_basis(x, r, 1.0), st.physical_basis_np(x, r, 1.0)
        np.testing.assert_allclose(Bc.T @ Bc, np.eye(4), atol=1e-14)
        np.testing.assert_allclose(Bc @ Bc.T, Bn @ Bn.T, atol=1e-13)
    other = st.physical_basis(_surface_state(7, r), r, 1.0)
    assert np.abs(other @ other.T - Bn @ Bn.T).max() > 1e-3


@pytest.mark.parametrize("r", R_PIN)
def test_compiled_lift_derivative_is_the_lifts_derivative(r):
    """The compiled lift derivative along (omega, 0) is the lift's qvel (d/dt of qpos along the motion).

    Along the physical basis it equals numpy central differences of lift_arrays (step 1e-5: both
    are second order, the round-off ~1e-11).
    """
    x = _surface_state(4, r)
    U = np.concatenate([x[3:], np.zeros(3)])[:, None]
    dQ, _dV = st.lift_derivative_nb(x, U, r, 1e-5)
    _q, v = st.lift_arrays(x[:3], x[3:], r, 1.0)
    np.testing.assert_allclose(dQ[0], v, rtol=1e-8, atol=1e-9)
    Bm = st.physical_basis(x, r, 1.0)
    dQ, dV = st.lift_derivative_nb(x, Bm, r, 1e-5)
    h = 1e-5
    Qp, Vp = st.lift_arrays((x[:3] + h * Bm[:3].T), (x[3:] + h * Bm[3:].T), r, 1.0)
    Qm, Vm = st.lift_arrays((x[:3] - h * Bm[:3].T), (x[3:] - h * Bm[3:].T), r, 1.0)
    dq = np.remainder(Qp - Qm + np.pi, 2 * np.pi) - np.pi
    np.testing.assert_allclose(dQ, dq / (2 * h), atol=1e-9)
    np.testing.assert_allclose(dV, (Vp - Vm) / (2 * h), atol=1e-9)
