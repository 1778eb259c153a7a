"""The equations of motion hold the properties the mechanics demands (analytic truths, errata 2-6)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reduced_helpers import ALL, IDS, lively_state, wrap

from linkage.reduced import make_reduced


def _surface_states(s, n=5, speed=0.4, seed=11):
    """N states on the constraint (initial states) with their tangent velocities scaled to `speed`."""
    out = []
    for k in range(n):
        x = s.initial_state(seed + k)
        x[3:6] *= speed / np.linalg.norm(x[3:6])
        out.append(x)
    return out


# ---------------------------------------------------------------- the multiplier (errata 2, 4)


@pytest.mark.parametrize("torque", ["none", "energy", "self"])
def test_multiplier_is_the_one_a_finite_difference_of_G_demands(torque):
    """The hinge multiplier is the one that keeps G_ddot = 0.

    Along theta(t) = theta + w t + a t^2 / 2, G_ddot(lambda) = G_ddot(0) + lambda S: the demanded
    multiplier is -G_ddot(0) / S, both measured by central differences in t.
    """
    s = make_reduced("hinge", torque=torque)
    for x in _surface_states(s, speed=0.6):
        f = s.vector_field(x)
        lam = s.multiplier(x)
        M = f[3:6] + lam * np.sin(x[:3])  # the torque part of the field
        h = 1e-4

        def gdd(acc, x=x, h=h):
            G = [np.cos(x[:3] + x[3:6] * t + 0.5 * acc * t * t).sum() for t in (-h, 0.0, h)]
            return (G[0] - 2 * G[1] + G[2]) / h**2

        g0 = gdd(M)
        S = gdd(M - np.sin(x[:3])) - g0  # d G_ddot / d lambda
        assert S == pytest.approx((np.sin(x[:3]) ** 2).sum(), rel=1e-5)
        assert lam == pytest.approx(-g0 / S, rel=1e-6, abs=1e-7)  # FD error ~ 1e-8
        # and with the multiplier of the field, G_ddot vanishes
        assert abs(gdd(f[3:6])) < 1e-6
        # the printed sign of (9)/(14) would leave the surface: G_ddot = 2 Lambda S != 0
        assert abs(gdd(M + lam * np.sin(x[:3]))) == pytest.approx(2 * abs(lam) * S, rel=1e-4)


def test_G_and_G_dot_evolve_linearly_without_projection():
    """Off the surface the field keeps G_ddot = 0: G(t) = G0 + G_dot0 t (two neutral directions)."""
    s = make_reduced("hinge", torque="self", project=False, drift_tol=1.0)
    x = lively_state(s)
    x[0] += 1e-3  # off the surface, G0 ~ 1e-3
    x[3] += 2e-3  # and G_dot0 != 0
    G0 = np.cos(x[:3]).sum()
    Gd0 = -np.sin(x[:3]) @ x[3:6]
    X = s.trajectory(x, 0.0, 0.01, 100, 10)
    t = 0.1 * np.arange(1, 101)
    np.testing.assert_allclose(np.cos(X[:, :3]).sum(axis=1), G0 + Gd0 * t, atol=1e-10)


def test_self_law_is_per_disk_and_field_is_the_corrected_19():
    """Erratum 3: M_i = (mu - nu w_i^2) w_i; erratum 4: the factor cannot leave the sum."""
    s = make_reduced("hinge", torque="self", mu=0.2, nu=1.5)
    mu, nu = 0.2, 1.5
    for x in _surface_states(s, speed=0.7):
        th, w = x[:3], x[3:6]
        M = (mu - nu * w**2) * w
        S = (np.sin(th) ** 2).sum()
        ref = M - (M @ np.sin(th) / S) * np.sin(th) - ((w**2 * np.cos(th)).sum() / S) * np.sin(th)
        np.testing.assert_allclose(s.vector_field(x)[3:6], ref, rtol=1e-13, atol=1e-15)
        J = s.jacobian(x)[3:6, 3:6] + np.outer(np.sin(th), 0)  # d theta_ddot / d w
        # M_i depends on w_i only: the torque part of the Jacobian is diagonal
        dM = J + np.outer(np.sin(th), (2 * w * np.cos(th) + (mu - 3 * nu * w**2) * np.sin(th)) / S)
        np.testing.assert_allclose(dM, np.diag(mu - 3 * nu * w**2), atol=1e-12)


# ---------------------------------------------------------------- energy


def test_energy_law_gives_the_logistic_energy_equation_pointwise():
    """(15) on the surface: W_dot = w . theta_ddot = 2 (mu - 2 nu W) W, exactly (eq. (17))."""
    s = make_reduced("hinge", torque="energy", mu=0.3, nu=1.5)
    for speed in (0.1, 0.5, 1.0):
        for x in _surface_states(s, speed=speed):
            W = 0.5 * x[3:6] @ x[3:6]
            assert x[3:6] @ s.vector_field(x)[3:6] == pytest.approx(2 * (0.3 - 3.0 * W) * W, rel=1e-12)


def test_energy_law_follows_the_logistic_solution_to_its_fixed_point():
    mu, nu = 0.12, 1.5
    s = make_reduced("hinge", torque="energy", mu=mu, nu=nu)
    x0 = s.initial_state(2)
    W0 = s.observe(x0)["W"][0]
    X = s.trajectory(x0, 0.0, 0.02, 200, 50)  # 200 time units
    t = np.arange(1, 201) * 1.0
    Wst = mu / (2 * nu)
    W_exact = Wst / (1 + (Wst / W0 - 1) * np.exp(-2 * mu * t))
    np.testing.assert_allclose(s.observe(X)["W"], W_exact, rtol=1e-7)
    assert s.observe(X[-1])["W"][0] == pytest.approx(Wst, rel=1e-9)


def test_geodesic_flow_conserves_kinetic_energy_over_1e4_time_units():
    s = make_reduced("geodesic", W=0.3)
    x0 = s.initial_state(0)
    X = s.trajectory(x0, 0.0, s.default_dt, 100, 10_000)  # 1e6 steps of dt = 0.01
    W = s.observe(X)["W"]
    assert np.max(np.abs(W / 0.3 - 1)) <= 1e-9
    assert np.max(s.observe(X)["residual"]) < 1e-12


def test_geodesic_time_step_scales_with_the_energy():
    """No time scale in the geodesic flow: the default step is dt(W) = 0.01 sqrt(0.3 / W)."""
    assert make_reduced("geodesic", W=1.2).default_dt == pytest.approx(0.005)


def test_potential_force_is_minus_the_gradient_of_half_G_squared():
    """Erratum 5: the potential model conserves W + G^2 / 2.

    Erratum 5: with torque 'none' the total energy W + G^2 / 2 is conserved (the printed sign
    would conserve W - G^2 / 2 instead).
    """
    s = make_reduced("potential", torque="none", W=0.3)
    x0 = s.initial_state(1)
    x0[0] += 0.3  # off the surface: potential energy at play
    X = s.trajectory(x0, 0.0, 0.01, 200, 100)
    o = s.observe(np.vstack([x0, X]))
    E = o["W"] + 0.5 * o["G"] ** 2
    assert np.ptp(0.5 * o["G"] ** 2) > 1e-3
    assert np.max(np.abs(E / E[0] - 1)) < 1e-8


def test_potential_model_stays_near_the_surface_at_small_mu():
    """The deviation from sum cos theta = 0 shrinks with mu (the energy does too: G_rms / W ~ 1)."""
    rms, Wm = [], []
    for mu in (0.005, 0.02):
        s = make_reduced("potential", mu=mu, nu=1.5)
        x = s.advance(s.initial_state(0), 0.0, 0.02, int(30 / mu / 0.02))  # transient
        o = s.observe(s.trajectory(x, 0.0, 0.02, 1000, 50))
        rms.append(np.sqrt(np.mean(o["G"] ** 2)))
        Wm.append(o["W"].mean())
    assert rms[0] < 0.003 and rms[0] < rms[1] / 2.5
    for r, W in zip(rms, Wm):
        assert 0.2 < r / W < 2.0


# ---------------------------------------------------------------- the uniform rotation


def _uniform_exact(law, mu, nu, phi0, w0, t):
    """theta_k(t) = phi(t) - 2 pi k / 3 with phi_dot = w, w_dot = a w - b w^3 (closed form)."""
    if law == "none":
        return phi0 + w0 * t, w0 + 0 * t
    a, b = mu, (3 * nu if law == "energy" else nu)
    u = np.exp(a * t)
    c = a / w0**2 - b
    assert c > 0
    w = w0 * u / np.sqrt(1 + (b / a) * w0**2 * (u * u - 1))
    phi = phi0 + (np.arcsinh(u * np.sqrt(b / c)) - np.arcsinh(np.sqrt(b / c))) / np.sqrt(a * b)
    return phi, w


@pytest.mark.parametrize("name, kw", [*ALL, ("exact", {"torque": "energy", "r": 0.3}),
                                      ("potential", {"torque": "energy"})],
                         ids=[*IDS, "exact-r0.3", "potential-energy"])
def test_uniform_rotation_is_an_exact_solution(name, kw):
    s = make_reduced(name, **kw)
    law = s.params.get("torque", "none" if name == "geodesic" else "self")  # circuits: cubic (self)
    mu, nu = s.params.get("mu", 0.0), s.params.get("nu", 0.0)
    phi0, w0 = 0.4, 0.05
    k = np.arange(3)
    x0 = np.concatenate([phi0 - 2 * np.pi * k / 3, [w0] * 3, [0.0] * (s.dim - 6)])
    assert s.residual(x0) < 1e-14
    dt = s.default_dt
    n = 100
    X = s.trajectory(x0, 0.0, dt, 20, n)
    t = dt * n * np.arange(1, 21)
    phi, w = _uniform_exact(law, mu, nu, phi0, w0, t)
    ref = np.column_stack([phi[:, None] - 2 * np.pi * k / 3, np.repeat(w[:, None], 3, axis=1)])
    np.testing.assert_allclose(wrap(X[:, :6] - ref), 0.0, atol=1e-8 * max(1.0, t[-1] * w.max()))
    if s.dim == 7:
        np.testing.assert_allclose(X[:, 6], 0.0, atol=1e-12)
    assert np.max(np.abs(np.cos(X[:, :3]).sum(axis=1))) < 1e-12


def test_counter_rotating_order_is_not_a_rigid_motion_of_the_linkage():
    """The rotation theta_k = phi + 2 pi k / 3 is off the exact closure.

    theta_k = phi + 2 pi k / 3 keeps sum cos = 0 (a hinge solution) but is not a translation of
    the pin triangle: it is off the exact closure surface F = 0 (so the test above can fail).
    """
    e = make_reduced("exact", torque="none", W=0.3, r=0.2)
    h = make_reduced("hinge", torque="none", W=0.3)
    k = np.arange(3)
    co = np.concatenate([0.4 + 2 * np.pi * k / 3, [0.1] * 3])
    xh = h.advance(co, 0.0, 0.01, 1000)
    np.testing.assert_allclose(np.diff(xh[3:6]), 0.0, atol=1e-12)
    assert e.residual(co) > 0.01
    with pytest.raises(ValueError, match="off the constraint"):
        e.advance(co, 0.0, 0.01, 1)
    xe = e.advance(e.project(co), 0.0, 0.01, 1000)
    assert np.ptp(xe[3:6]) > 0.01


# ---------------------------------------------------------------- circuits


def test_averaged_circuit_at_zero_leak_is_the_potential_model():
    """Gamma = 0: w - sum cos theta is a first integral of (29), and w = G turns it into (21)."""
    p = make_reduced("potential", mu=0.07497, nu=1.73156)
    x0 = p.advance(p.initial_state(1), 0.0, 0.02, 20_000)
    y0 = np.concatenate([x0, [np.cos(x0[:3]).sum()]])
    xp = p.advance(x0, 0.0, 0.02, 1000)
    errs = []
    for gamma in (1e-3, 1e-4, 0.0):
        a = make_reduced("circuit-averaged", mu=0.07497, nu=1.73156, gamma=gamma)
        Y = a.trajectory(y0, 0.0, 0.02, 1000, 1)
        errs.append(np.linalg.norm(wrap(Y[-1, :6] - xp)))
        wg = np.max(np.abs(Y[:, 6] - np.cos(Y[:, :3]).sum(axis=1)))
        assert wg <= max(gamma * 20 * np.abs(Y[:, 6]).max() * 1.01, 1e-11)
    assert errs[0] / errs[1] == pytest.approx(10.0, rel=0.1)  # first order in gamma
    assert errs[2] < 1e-8


def test_circuit_tends_to_its_average_as_omega_grows():
    """Averaging (28): the distance between (27) and (29) after 10 time units falls as 1 / Omega."""
    a = make_reduced("circuit-averaged")
    y0 = a.advance(a.initial_state(1), 0.0, 0.02, 20_000)
    d = []
    for Om in (20.1062, 40.2124, 80.4248):
        c = make_reduced("circuit", Omega=Om)
        dt = 0.1 / Om
        n = round(10 / dt)
        d.append(np.linalg.norm(wrap(c.advance(y0, 0.0, dt, n) - a.advance(y0, 0.0, dt, n))))
    rate = np.log(d[0] / d[2]) / np.log(4)
    assert 0.85 < rate < 1.15
    assert d[0] < 0.05


def test_circuit_is_periodic_in_time_with_the_carrier():
    """(27) depends on tau only through Omega tau: shifting t by 2 pi / Omega changes nothing."""
    c = make_reduced("circuit")
    x = lively_state(c)
    T = 2 * np.pi / c.params["Omega"]
    np.testing.assert_allclose(c.vector_field(x, 0.3), c.vector_field(x, 0.3 + 5 * T), atol=1e-12)
    assert np.linalg.norm(c.vector_field(x, 0.3) - c.vector_field(x, 0.3 + T / 4)) > 1e-6
    assert math.isclose(c.divergence(x, 0.3), c.divergence(x, 0.3 + T), abs_tol=1e-12)
