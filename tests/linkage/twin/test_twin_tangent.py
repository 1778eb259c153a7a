"""The twin's tangent map: finite differences (forward by default, central) of the engine step in the physical tangent space."""

from __future__ import annotations

import math

import numpy as np
import pytest

from analysis import lyapunov_spectrum
from linkage import geometry
from linkage.reduced import make_reduced
from linkage.twin import make_twin
from linkage.twin import state as st

DT = 1e-3
SCHEMES = ("forward", "central")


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
    """Light rods, stiff closure.

    The twin's physical tangent map is that of the exact constrained ODE (massless rods, same r,
    R; a plain RK4 reference here, differenced along the basis).
    """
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


@pytest.mark.parametrize(("scheme", "runs", "one_column", "tol"), [
    ("forward", 5, 2, 1e-5),   # 4 perturbed + 1 nominal engine steps per step; one column: 1 + 1
    ("central", 9, 3, 1e-7),   # 8 perturbed + 1 nominal; one column: 2 + 1
])
def test_tangent_map_is_linear_and_cheap(x, scheme, runs, one_column, tol):
    """Engine steps counted per step, not timed.

    A single column is differenced along itself, so it carries its own finite-difference error
    (forward: O(h) ~ 1e-6 of |J| times |column| ~ 2; central O(h^2) ~ 1e-8), not the basis'
    exactly.
    """
    twin = make_twin(torque="self", mu=0.06, nu=1.5, fd_scheme=scheme)
    assert twin.fd_runs == runs
    x = twin.project(x)  # exactly on the surface: no constraint-violating part in the basis' columns
    B = twin.tangent_basis(x)
    C = np.random.default_rng(0).normal(size=(4, 5))
    n0 = twin.engine_steps
    _x1, JB = twin.advance_tangent(x, 0.0, DT, 50, B)
    assert twin.engine_steps - n0 == runs * 50
    _x1, JV = twin.advance_tangent(x, 0.0, DT, 50, B @ C)
    np.testing.assert_allclose(JV, JB @ C, atol=1e-12)
    n0 = twin.engine_steps
    _x1, Jv = twin.advance_tangent(x, 0.0, DT, 50, B @ C[:, :1])
    assert twin.engine_steps - n0 == one_column * 50
    np.testing.assert_allclose(Jv, JB @ C[:, :1], atol=tol)


def test_default_costs_at_most_five_engine_steps_per_step(twin, x):
    """The issue's goal, counted.

    The default (forward) tangent map of the 4 physical columns, over a QR interval of 0.1 time
    units as the analysis calls it, <= 5 engine steps per step.
    """
    assert twin.fd_scheme == "forward"
    B = twin.tangent_basis(x)
    n0 = twin.engine_steps
    y, V = x, B
    for _ in range(3):
        y, V = twin.advance_tangent(y, 0.0, DT, 100, V)
        Bn = twin.tangent_basis(y)
        V = Bn @ np.linalg.qr(Bn.T @ V)[0]
    assert (twin.engine_steps - n0) / 300 <= 5


def _reference(system, x: np.ndarray, n: int) -> np.ndarray:
    """The engine's own tangent map along the basis to ~1e-8.

    Richardson-extrapolated central differences (h = 1e-4 and 5e-5: truncation O(h^4), round-off
    ~1e-13 / h).
    """
    old = (system.fd_scheme, system.fd_eps)
    B = system.tangent_basis(x)
    try:
        system.fd_scheme = "central"
        out = []
        for h in (1e-4, 5e-5):
            system.fd_eps = h
            out.append(system.advance_tangent(x, 0.0, DT, n, B)[1])
    finally:
        system.fd_scheme, system.fd_eps = old
    return (4 * out[1] - out[0]) / 3


@pytest.mark.parametrize("n", [100, 1000])
def test_forward_differences_against_central(x, n):
    """Forward differences are O(h).

    The error(h) ~ a h + b / h relative to |J|, a ~ 0.06-0.8 (grows with the interval), b ~
    1e-13-5e-13 (the engine's round-off, amplified by the stiff closure). At the default h =
    1e-6 the error is <= a h + b / h ~ 1.3e-6 (measured 2e-7-9e-7 over 5 twins and intervals of
    0.1 and 1 time unit): bound 5e-6. Between h = 1e-4 and 1e-5 the truncation term dominates
    and the error falls 10x (bound 7-14x).
    """
    twin = make_twin(torque="self", mu=0.06, nu=1.5)
    x = twin.project(x)
    ref = _reference(twin, x, n)
    B = twin.tangent_basis(x)
    scale = np.abs(ref).max()
    err = {}
    for h in (1e-4, 1e-5, 1e-6):
        twin.fd_eps = h
        err[h] = np.abs(twin.advance_tangent(x, 0.0, DT, n, B)[1] - ref).max() / scale
    assert err[1e-6] <= 5e-6, err
    assert 7.0 <= err[1e-4] / err[1e-5] <= 14.0, err  # O(h): first order
    assert err[1e-4] >= 1e-6  # ... and that is what is measured (not the reference's error)


def test_forward_differences_start_from_reduced_angles(x):
    """Angles far from [-pi, pi] (|theta| ~ 630).

    The perturbed and nominal runs start from the angles reduced to [-pi, pi], so the error is
    the same as near 0 (bound 5e-6; differenced from the unreduced angles it measured 3e-5,
    ~ulp(630) / h). The state is advance's to round-off: the nominal ran from the reduced angles
    and was shifted back (ulp(630) ~ 1e-13, carried 100 steps).
    """
    tw = make_twin()
    y = tw.project(x)
    y[:3] += 2 * np.pi * np.array([100, -100, 101])
    ref = _reference(tw, y, 100)
    x1, J = tw.advance_tangent(y, 0.0, DT, 100, tw.tangent_basis(y))
    assert np.abs(J - ref).max() / np.abs(ref).max() <= 5e-6
    np.testing.assert_allclose(x1, tw.advance(y, 0.0, DT, 100), rtol=0, atol=1e-10)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_tangent_state_equals_advance(x, scheme):
    """The nominal run inside the finite differences is advance's, engine state (warmstart) included.

    Bit for bit (forward: while the angles are within [-pi, pi], as here; beyond, to round-off).
    """
    twin = make_twin(torque="self", mu=0.06, nu=1.5, fd_scheme=scheme)
    x = twin.project(x)
    assert np.all(np.abs(twin.full_state(x)[0]) <= math.pi)
    B = twin.tangent_basis(x)
    x1, _J = twin.advance_tangent(x, 0.0, DT, 40, B)
    assert np.array_equal(x1, twin.advance(x, 0.0, DT, 40))
    assert np.array_equal(twin.advance(x1, 0.04, DT, 30), twin.advance(x, 0.0, DT, 70))


def test_central_difference_step_does_not_matter(x):
    """Central: O(h^2) truncation (~1e-8 at h = 1e-4) and round-off ~1e-13 / h (1e-7 at h = 1e-6)."""
    twin = make_twin(torque="self", mu=0.06, nu=1.5, fd_scheme="central")
    B = twin.tangent_basis(x)
    out = []
    for eps in (1e-4, 1e-5, 1e-6):
        twin.fd_eps = eps
        out.append(twin.advance_tangent(x, 0.0, DT, 100, B)[1])
    assert np.abs(out[0] - out[1]).max() < 1e-7 and np.abs(out[1] - out[2]).max() < 1e-6


def test_threads_do_not_change_the_numbers(x):
    """Each perturbed run has its own MjData.

    1 and 3 threads give the same bits (state, map, and the warmstart the next call continues
    from).
    """
    a, b = make_twin(threads=1), make_twin(threads=3)
    assert (a.threads, b.threads) == (1, 3)
    y = a.project(x)
    B = a.tangent_basis(y)
    xa, Ja = a.advance_tangent(y, 0.0, DT, 60, B)
    xb, Jb = b.advance_tangent(y, 0.0, DT, 60, B)
    assert np.array_equal(xa, xb) and np.array_equal(Ja, Jb)
    assert np.array_equal(a.advance(xa, 0.06, DT, 20), b.advance(xb, 0.06, DT, 20))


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
    """Longer than one finite-difference segment.

    The same map as two calls, to the forward differences' error. The 1500-step call is cut at
    750, the calls of 1000 and 500 at 500, 1000 and 1250 (segment_lengths); each stretch's map
    errs by ~1e-6 of |J| (O(fd_eps)), so the two compositions differ by a few 1e-7 (measured
    3.6e-7; bound 3e-6), while the nominal state is the same bits (a run restarted from its
    engine state continues it exactly).
    """
    B = twin.tangent_basis(x)
    x2, J2 = twin.advance_tangent(x, 0.0, DT, 1500, B)
    xa, Ja = twin.advance_tangent(x, 0.0, DT, 1000, B)
    Ba = twin.tangent_basis(xa)
    xb, Jb = twin.advance_tangent(xa, 1.0, DT, 500, Ba @ (Ba.T @ Ja))  # as the analysis projects
    assert np.array_equal(x2, xb)
    np.testing.assert_allclose(J2, Jb, atol=3e-6)
    assert np.abs(J2).max() > 0.5  # a map of order one (the bound is not vacuous)


def test_stretches_and_the_two_thread_schedule():
    """Calls are cut by their length alone.

    With 2 threads the 2 stretches of 5 runs end after 2.5 runs (one batch: 3), every thread's
    list is in start order, and no run starts before the nominal run of the stretch before it
    has ended.
    """
    from linkage.twin.system import FD_SEGMENT, MIN_STRETCH, schedule, segment_lengths

    assert segment_lengths(2 * MIN_STRETCH - 1) == [2 * MIN_STRETCH - 1]
    assert segment_lengths(100) == [50, 50] and segment_lengths(101) == [51, 50]
    assert segment_lengths(1500) == [750, 750] and len(segment_lengths(3 * FD_SEGMENT + 1)) == 4
    lists = schedule([50, 50], [5, 5], 2)
    assert sorted(j for lst in lists for j in lst) == sorted([(s, j) for s in (0, 1) for j in range(-1, 4)])
    t_end, nominal_end = [], {}
    for lst in lists:  # replay: each run starts when its thread is free and its stretch is ready
        t = 0.0
        for s, j in lst:
            t = max(t, nominal_end.get(s - 1, 0.0) if s else 0.0) + 50
            if j < 0:
                nominal_end[s] = t
        t_end.append(t)
    assert max(t_end) == 250  # 2.5 runs of 100 steps
    assert schedule([50, 50], [5, 5], 1) == [[(0, -1), (1, -1)] + [(s, j) for s in (0, 1) for j in range(4)]]


@pytest.mark.parametrize(("given", "scheme", "absorbed", "agree"),
                         [(None, "central", 1e-6, 1e-6), ("forward", "forward", 1e-5, 1e-4)])
def test_full_state_tangent_map(twin, x, given, scheme, absorbed, agree):
    """The 8 absorbed violations' singular values are the map's error.

    Their true values, ~1e-8 and below after 0.2 time units, are below it. Central (the 12-D default) errs ~3e-7 of |J| here;
    forward ~5e-5 (measured 2.6e-5 on the physical directions, 1.4e-6 on the absorbed ones):
    differenced along the stiff rod directions the truncation term is large.
    """
    f = make_twin(full_state=True, fd_scheme=given)
    assert f.fd_scheme == scheme
    z = f.lift(twin.project(x))
    B12 = f.tangent_basis(z)
    np.testing.assert_allclose(B12.T @ B12, np.eye(4), atol=1e-13)
    n0 = f.engine_steps
    z1, J = f.advance_tangent(z, 0.0, DT, 200, np.eye(12))
    assert f.engine_steps - n0 == (13 if scheme == "forward" else 25) * 200
    s = np.linalg.svd(J, compute_uv=False)
    assert np.all(s[:4] > 0.1) and np.all(s[4:] < absorbed)  # 4 physical, 8 absorbed violations
    # the disk part of the lifted physical map equals the 6-D twin's map
    six = make_twin(fd_scheme=scheme)
    y = twin.project(x)
    B6 = np.concatenate([B12[[0, 1, 2]], B12[[6, 7, 8]]])
    _y1, J6 = six.advance_tangent(y, 0.0, DT, 200, B6)
    J12 = J @ B12
    np.testing.assert_allclose(np.concatenate([J12[[0, 1, 2]], J12[[6, 7, 8]]]), J6, atol=agree)
    # the closure surface's constraint along the rod part
    assert abs(geometry.closure(z1[:3], 0.1, 1.0)) < 1e-7


def _spectra(x: np.ndarray, T: float, nseg: int, schemes=SCHEMES, ortho_every: int = 100):
    """Physical spectra of the twin (law (18)) from x by Benettin, QR every 0.1 time units, per scheme."""
    out = {}
    for scheme in schemes:
        tw = make_twin(torque="self", mu=0.06, nu=1.5, fd_scheme=scheme)
        out[scheme] = lyapunov_spectrum(tw, tw.project(x), dt=DT, T=T, ortho_every=ortho_every,
                                        nseg=nseg, tangent_transient=1.0, seed=0)
    return out


def test_lyapunov_exponents_forward_equal_central(x):
    """Forward and central differences follow the same trajectory here.

    The forward nominal differs by round-off only once an angle leaves [-pi, pi] (over T = 10 that
    stays ~1e-12), so the exponents differ by the tangent maps' difference alone: ~1e-6 of |J| per QR interval of 0.1,
    so |d lambda| <~ 1e-6 / 0.1 = 1e-5 (bound 2e-5; measured <= 8e-7), far inside the error bars
    (stderr ~0.04-0.07 at T = 10).
    """
    r = _spectra(x, T=10.0, nseg=5)
    f, c = r["forward"], r["central"]
    assert np.all(np.isfinite(f.exponents)) and f.exponents[0] > 0.05  # chaotic: lambda_1 ~ 0.14-0.25
    assert np.abs(f.exponents - c.exponents).max() <= 2e-5


@pytest.mark.slow
def test_lyapunov_exponents_forward_within_error_bars_of_central(x):
    """T = 100: the default's exponents within the error bars of the twin's setting before issue 14.

    The default: forward differences, QR every 0.1, calls cut in two stretches; before: central
    differences with QR every 10 engine steps. Their difference within 2 combined standard errors.
    """
    f = _spectra(x, T=100.0, nseg=5, schemes=("forward",))["forward"]
    c = _spectra(x, T=100.0, nseg=5, schemes=("central",), ortho_every=10)["central"]
    se = np.hypot(f.stderr, c.stderr)
    assert np.all(np.abs(f.exponents - c.exponents) <= 2 * se), (f.exponents, c.exponents, se)
