"""The twin's tangent map: centred differences of the engine step in the physical tangent space."""

from __future__ import annotations

import numpy as np
import pytest

from linkage import geometry
from linkage.reduced import make_reduced
from linkage.twin import make_twin
from linkage.twin import state as st

DT = 1e-3


@pytest.fixture(scope="module")
def twin():
    return make_twin(torque="self", mu=0.06, nu=1.5)


@pytest.fixture(scope="module")
def x(twin):
    x0 = twin.initial_state(3)
    return twin.advance(twin.project(np.concatenate([x0[:3], 30 * x0[3:]])), 0.0, DT, 20)


def _normal(x: np.ndarray) -> np.ndarray:
    """(6, 2) orthonormal complement of the physical tangent space at x."""
    B = st.physical_basis(x, 0.1, 1.0)
    return np.linalg.qr(B, mode="complete")[0][:, 4:]


def _exact_field(y: np.ndarray, r: float = 0.1, R: float = 1.0, mu: float = 0.06, nu: float = 1.5):
    """Massless rods, unit disks, law (18): theta'' = M - lam grad F, lam keeping d2F/dt2 = 0."""
    th, w = y[:3], y[3:]
    _F, g, H = geometry.closure_derivs_nb(np.ascontiguousarray(th), r, R)
    M = (mu - nu * w * w) * w
    lam = (g @ M + w @ H @ w) / (g @ g)
    return np.concatenate([w, M - lam * g])


def _exact_flow(y: np.ndarray, n: int, h: float = DT) -> np.ndarray:
    for _ in range(n):
        k1 = _exact_field(y)
        k2 = _exact_field(y + 0.5 * h * k1)
        k3 = _exact_field(y + 0.5 * h * k2)
        k4 = _exact_field(y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


def test_tangent_map_matches_the_exact_equations(twin, x):
    """Light rods, stiff closure: the twin's physical tangent map is that of the exact constrained
    ODE (massless rods, same r, R; a plain RK4 reference here, differenced along the basis)."""
    B = twin.tangent_basis(x)
    n = 300
    xt, Jt = twin.advance_tangent(x, 0.0, DT, n, B)
    y = twin.project(x)
    xe = _exact_flow(y, n)
    h = 1e-6
    Je = np.column_stack([(_exact_flow(y + h * B[:, j], n) - _exact_flow(y - h * B[:, j], n)) / (2 * h)
                          for j in range(4)])
    assert np.abs(Je - B).max() > 1e-2  # the map is not the identity over the interval
    assert np.abs(xt - xe).max() < 1e-5  # O(rod energy share 1.4e-4) times the motion
    assert np.abs(Jt - Je).max() < 1e-4  # the same, and the finite-difference errors


@pytest.mark.slow
def test_tangent_map_matches_the_reduced_exact_model(twin, x):
    """The same against linkage.reduced's ``exact`` (its analytic variational equations)."""
    e = make_reduced("exact", r=0.1, R=1.0, torque="self", mu=0.06, nu=1.5)
    B = twin.tangent_basis(x)
    xt, Jt = twin.advance_tangent(x, 0.0, DT, 300, B)
    xe, Je = e.advance_tangent(twin.project(x), 0.0, DT, 300, B)
    assert np.abs(xt - xe).max() < 1e-5
    assert np.abs(Jt - Je).max() < 1e-4


def test_tangent_map_is_linear_and_cheap(twin, x):
    B = twin.tangent_basis(x)
    C = np.random.default_rng(0).normal(size=(4, 5))
    n0 = twin.engine_steps
    _x1, JB = twin.advance_tangent(x, 0.0, DT, 50, B)
    assert twin.engine_steps - n0 == 9 * 50  # 8 perturbed + 1 nominal engine steps per step
    _x1, JV = twin.advance_tangent(x, 0.0, DT, 50, B @ C)
    np.testing.assert_allclose(JV, JB @ C, atol=1e-12)
    n0 = twin.engine_steps
    _x1, Jv = twin.advance_tangent(x, 0.0, DT, 50, B @ C[:, :1])  # one column: 2 perturbed runs
    assert twin.engine_steps - n0 == 3 * 50
    np.testing.assert_allclose(Jv, JB @ C[:, :1], atol=1e-7)


def test_tangent_state_equals_advance(twin, x):
    """The nominal run inside the finite differences is advance's, engine state (warmstart) included."""
    B = twin.tangent_basis(x)
    x1, _J = twin.advance_tangent(x, 0.0, DT, 40, B)
    assert np.array_equal(x1, twin.advance(x, 0.0, DT, 40))
    assert np.array_equal(twin.advance(x1, 0.04, DT, 30), twin.advance(x, 0.0, DT, 70))


def test_finite_difference_step_does_not_matter(twin, x):
    B = twin.tangent_basis(x)
    old = twin.fd_eps
    try:
        out = []
        for eps in (1e-4, 1e-5, 1e-6):
            twin.fd_eps = eps
            out.append(twin.advance_tangent(x, 0.0, DT, 100, B)[1])
    finally:
        twin.fd_eps = old
    assert np.abs(out[0] - out[1]).max() < 1e-7 and np.abs(out[1] - out[2]).max() < 1e-6


def test_tangent_vectors_stay_physical_and_violations_collapse(twin, x):
    """Physical perturbations stay in the tangent space; constraint-violating ones are absorbed."""
    B = twin.tangent_basis(x)
    Nb = _normal(x)
    x1, JB = twin.advance_tangent(x, 0.0, DT, 200, B)
    N1 = _normal(x1)
    assert np.abs(N1.T @ JB).max() < 1e-5  # the closure's compliance (gap ~ 1e-8) varies with x
    _x1, JN = twin.advance_tangent(x, 0.0, DT, 200, Nb)
    assert np.abs(N1.T @ JN).max() < 1e-5  # the soft closure pulled them back onto the surface
    assert np.abs(JN).max() > 1e-3  # ... to a displaced point (the map is not zero there)


def test_long_calls_compose_segments(twin, x):
    """Longer than one finite-difference segment: the same map as two calls."""
    B = twin.tangent_basis(x)
    x2, J2 = twin.advance_tangent(x, 0.0, DT, 1500, B)
    xa, Ja = twin.advance_tangent(x, 0.0, DT, 1000, B)
    Ba = twin.tangent_basis(xa)
    xb, Jb = twin.advance_tangent(xa, 1.0, DT, 500, Ba @ (Ba.T @ Ja))  # as the analysis projects
    assert np.array_equal(x2, xb)
    np.testing.assert_allclose(J2, Jb, atol=1e-7)


def test_full_state_tangent_map(twin, x):
    f = make_twin(full_state=True)
    z = f.lift(twin.project(x))
    B12 = f.tangent_basis(z)
    np.testing.assert_allclose(B12.T @ B12, np.eye(4), atol=1e-13)
    z1, J = f.advance_tangent(z, 0.0, DT, 200, np.eye(12))
    s = np.linalg.svd(J, compute_uv=False)
    assert np.all(s[:4] > 0.1) and np.all(s[4:] < 1e-6)  # 4 physical, 8 absorbed violations
    # the disk part of the lifted physical map equals the 6-D twin's map
    six = make_twin()
    y = twin.project(x)
    B6 = np.concatenate([B12[[0, 1, 2]], B12[[6, 7, 8]]])
    _y1, J6 = six.advance_tangent(y, 0.0, DT, 200, B6)
    J12 = J @ B12
    np.testing.assert_allclose(np.concatenate([J12[[0, 1, 2]], J12[[6, 7, 8]]]), J6, atol=1e-6)
    # the closure surface's constraint along the rod part
    assert abs(geometry.closure(z1[:3], 0.1, 1.0)) < 1e-7
