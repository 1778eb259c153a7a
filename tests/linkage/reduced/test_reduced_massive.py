"""The massive-rod linkage (linkage.reduced.massive): the m -> 0 limit, the mechanics against an independent formulation, energy, phase volume, tangents, constraint."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reduced_helpers import wrap

import analysis
from linkage import geometry
from linkage.reduced import ConstraintDriftError, ConstraintDriftWarning, make_reduced
from linkage.reduced.massive import make_massive

#: (torque law, mechanism) cases of the pointwise checks: the defaults, and heavy rods on a bigger pin.
CASES = [
    ("self", {}),
    ("energy", {"rod_mass": 0.5, "r": 0.2, "R": 1.05, "rod_radius": 0.03, "disk_inertia": 0.7}),
    ("none", {"rod_mass": 0.2, "r": 0.3, "rod_radius": 0.0, "disk_inertia": 1.3}),
]


def _moving(s, seed, speed=0.5):
    """initial_state(seed) with |theta_dot| = speed (on the surface)."""
    x = s.initial_state(seed)
    x[3:6] *= speed / np.linalg.norm(x[3:6])
    return s.project(x)


def _kkt(s, x):
    """Independent formulation: coordinates (theta, phi) (6), the 4 hinge constraints E_k = E_0.

    Rod k: centre C_k = P_k + (R/2) e^{i phi_k}, so T_k = m (r^2 th'^2 + R^2 ph'^2 / 4
    - r R cos(theta_k + gamma_k - phi_k) th' ph') / 2 + J ph'^2 / 2, with gamma_k = arg c_k; the
    rods' angles and rates from linkage.geometry (place, placement_rates). Torques on theta only.
    Returns (theta_ddot (3,), hinge forces on rods 1, 2 (2, 2) with M q_ddot + c = Q + A^T lambda,
    rod directions u (3, 2)).
    """
    P = s.params
    r, R, m, a, inertia = P["r"], P["R"], P["rod_mass"], P["rod_radius"], P["disk_inertia"]
    th, w = x[:3], x[3:6]
    J = m * (R * R / 12 + a * a / 4)
    _wt, phid, _ = geometry.placement_rates(th, w, r, R)
    phi = geometry.place(th, r, R, tol=1e-12).rod_angles
    c = geometry.CENTRES[:, 0] + 1j * geometry.CENTRES[:, 1]
    q = r * c * np.exp(1j * th)
    M = np.zeros((6, 6))
    cv = np.zeros(6)
    for k in range(3):
        beta = th[k] + np.angle(c[k]) - phi[k]
        M[k, k] = inertia + m * r * r
        M[3 + k, 3 + k] = m * R * R / 4 + J
        M[k, 3 + k] = M[3 + k, k] = -0.5 * m * R * r * np.cos(beta)
        cv[k] = -0.5 * m * R * r * np.sin(beta) * phid[k] ** 2
        cv[3 + k] = 0.5 * m * R * r * np.sin(beta) * w[k] ** 2
    A = np.zeros((4, 6))
    b = np.zeros(4)
    dE = [(-1j * q[k], 1j * R * np.exp(1j * phi[k]), q[k] * w[k] ** 2 - R * np.exp(1j * phi[k]) * phid[k] ** 2)
          for k in range(3)]
    for row, k in enumerate((1, 2)):
        for comp, f in ((0, np.real), (1, np.imag)):
            i = 2 * row + comp
            A[i, k], A[i, 3 + k] = f(dE[k][0]), f(dE[k][1])
            A[i, 0], A[i, 3] = -f(dE[0][0]), -f(dE[0][1])
            b[i] = -(f(dE[k][2]) - f(dE[0][2]))
    law = P["torque"]
    if law == "self":
        Q = (P["mu"] - P["nu"] * w * w) * w
    elif law == "energy":
        Q = (P["mu"] - P["nu"] * (w @ w)) * w
    else:
        Q = np.zeros(3)
    KKT = np.block([[M, -A.T], [A, np.zeros((4, 4))]])
    sol = np.linalg.solve(KKT, np.concatenate([np.concatenate([Q, np.zeros(3)]) - cv, b]))
    u = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    return sol[:3], sol[6:].reshape(2, 2), u


# ------------------------------------------------------------------ the limit m -> 0


@pytest.mark.parametrize("torque", ["self", "energy", "none"])
def test_massless_rods_are_the_exact_model_bit_for_bit(torque):
    e = make_reduced("exact", torque=torque, r=0.15)
    s = make_massive(torque=torque, rod_mass=0.0, rod_radius=0.02, r=0.15)
    x = e.initial_state(4)
    np.testing.assert_array_equal(s.initial_state(4), x)     # the same surface point for the seed
    np.testing.assert_array_equal(s.trajectory(x, 0.0, 0.02, 250, 1), e.trajectory(x, 0.0, 0.02, 250, 1))


def test_massless_rods_with_disk_inertia_I_are_exact_with_the_gains_divided_by_I():
    inertia = 0.5
    s = make_massive(torque="self", rod_mass=0.0, disk_inertia=inertia)
    e = make_reduced("exact", torque="self", mu=0.06 / inertia, nu=1.5 / inertia)
    x = _moving(e, 1, 0.3)
    np.testing.assert_array_equal(s.trajectory(x, 0.0, 0.02, 250, 1), e.trajectory(x, 0.0, 0.02, 250, 1))


@pytest.mark.parametrize("torque", ["self", "none"])
def test_light_rods_tend_to_the_exact_model_linearly_in_the_rod_mass(torque):
    """Rod mass 1e-12 agrees with exact to round-off; the distance grows as m.

    5 time units from the same state; the distance is proportional to m (ratio 10.000 per decade).
    """
    e = make_reduced("exact", torque=torque, r=0.15)
    x = e.initial_state(4)
    X = e.trajectory(x, 0.0, 0.02, 250, 1)
    dist = []
    for m in (1e-12, 1e-6, 1e-5, 1e-4):
        Y = make_massive(torque=torque, rod_mass=m, r=0.15).trajectory(x, 0.0, 0.02, 250, 1)
        dist.append(np.abs(wrap(Y - X)).max())
    assert dist[0] < 1e-13                                    # measured 7e-17 (self), 3e-14 (none)
    assert dist[1] > 1e-12
    np.testing.assert_allclose(np.array(dist[2:]) / dist[1:-1], 10.0, rtol=1e-4)


# ------------------------------------------------------------------ the mechanics


@pytest.mark.parametrize("torque, kw", CASES)
def test_field_is_the_mechanism_of_six_coordinates_and_four_hinge_constraints(torque, kw):
    """theta_ddot equals the KKT solve of the (theta, phi) formulation.

    Torques on the disks only, none on the rods; and Lambda is the sum of the hinge's axial forces on the rods, sum_k F_k . u_k.
    """
    s = make_massive(torque=torque, **kw)
    for seed in range(3):
        x = _moving(s, seed)
        d = s.dynamics(x)
        acc, lam, u = _kkt(s, x)
        np.testing.assert_allclose(d["theta_ddot"], acc, rtol=0, atol=1e-13)
        np.testing.assert_allclose(s.vector_field(x)[3:], acc, rtol=0, atol=1e-13)
        forces = np.stack([-(lam[0] + lam[1]), lam[0], lam[1]])  # on rods 0, 1, 2 at the hinge
        assert d["Lambda"] == pytest.approx(float(np.einsum("kd,kd->", forces, u)), abs=1e-13)
        assert abs(d["Lambda"]) > 1e-3


@pytest.mark.parametrize("torque, kw", CASES)
def test_multiplier_is_the_one_a_finite_difference_of_F_demands(torque, kw):
    """Lambda is the multiplier that central differences of F demand.

    Along theta + w t + a t^2 / 2, F_ddot by central differences of linkage.geometry.closure: the
    unconstrained acceleration a_u = M^-1 (Q - c) gives F_ddot(a_u) = Lambda g . M^-1 g; with
    the field's theta_ddot, F_ddot = 0.
    """
    s = make_massive(torque=torque, **kw)
    r, R = s.params["r"], s.params["R"]
    h = 2e-4
    for seed in range(3):
        x = _moving(s, seed)
        d = s.dynamics(x)
        Minv = np.linalg.inv(d["M"])
        a_u = Minv @ (d["Q"] - d["c"])
        v = Minv @ d["grad_F"]

        def fdd(acc, x=x):
            F = [geometry.closure(x[:3] + x[3:6] * t + 0.5 * acc * t * t, r, R) for t in (-h, 0.0, h)]
            return (F[0] - 2 * F[1] + F[2]) / h**2

        f0 = fdd(a_u)
        gv = f0 - fdd(a_u - v)                                # measured d F_ddot / d Lambda
        assert gv == pytest.approx(d["grad_F"] @ v, rel=1e-5)
        assert d["Lambda"] == pytest.approx(f0 / gv, rel=1e-5, abs=5e-8 / gv)
        assert abs(fdd(d["theta_ddot"])) < 1e-5 * abs(f0) + 5e-8
        np.testing.assert_allclose(d["theta_ddot"], a_u - d["Lambda"] * v, atol=1e-15)


def test_energy_is_the_mechanism_kinetic_energy_and_the_rods_share_is_of_order_m_r2():
    s = make_massive(torque="none", W=0.3, rod_mass=0.05, r=0.2)
    x = s.initial_state(2)
    o = s.observe(x)
    assert o["W"][0] == pytest.approx(0.3, rel=1e-14)          # W: the total, as make_massive says
    assert o["W"][0] == pytest.approx(o["W_disks"][0] + o["W_rods"][0], rel=1e-15)
    # independent: sum over the rods of m |C_dot|^2 / 2 + J phi_dot^2 / 2, C_k = P_k + (R/2) u_k
    r, R, m = 0.2, 1.0, 0.05
    th, w = x[:3], x[3:]
    _wt, phid, _ = geometry.placement_rates(th, w, r, R)
    phi = geometry.place(th, r, R, tol=1e-12).rod_angles
    c = geometry.CENTRES[:, 0] + 1j * geometry.CENTRES[:, 1]
    Cdot = -1j * r * c * np.exp(1j * th) * w + 0.5j * R * np.exp(1j * phi) * phid
    rods = 0.5 * m * np.abs(Cdot) ** 2 + 0.5 * s.rod_inertia * phid**2
    assert o["W_rods"][0] == pytest.approx(rods.sum(), rel=1e-12)
    assert 0 < o["W_rods"][0] / o["W"][0] < 2 * m * r * r
    assert s.rod_inertia == pytest.approx(m * (1 / 12 + 0.01**2 / 4))


def test_energy_without_torque_is_conserved_at_fourth_order_in_the_step():
    """Total energy without torque is conserved at fourth order in the step.

    Largest relative error of the total energy over 20 time units: 6.7e-8, 3.8e-9, 2.4e-10,
    1.6e-11 at dt = 0.08 ... 0.01 (rod mass 0.01, r = 0.2): slope 4.0.
    """
    s = make_massive(torque="none", W=0.3, r=0.2)
    x0 = s.initial_state(2)
    dts = np.array([0.08, 0.04, 0.02, 0.01])
    errs = []
    for dt in dts:
        X = s.trajectory(x0, 0.0, dt, 250, round(0.08 / dt))
        errs.append(np.abs(s.observe(X)["W"] / 0.3 - 1).max())
    slopes = np.diff(np.log(errs)) / np.diff(np.log(dts))
    assert np.all((slopes > 3.7) & (slopes < 4.3)), (errs, slopes)
    assert errs[-1] < 1e-10


@pytest.mark.parametrize("torque", ["self", "energy"])
def test_torque_laws_act_on_the_disks_only_energy_balance(torque):
    """dW/dt = sum_k M_k theta_dot_k for the total energy (rods included).

    Integrated over 5 time units; the disks' energy alone does not balance (the rods' share moves).
    """
    s = make_massive(torque=torque, rod_mass=0.05, r=0.2)
    x0 = _moving(s, 3, 0.35)
    dt, every, n = 1e-3, 10, 500
    X = np.vstack([x0, s.trajectory(x0, 0.0, dt, n, every)])
    o = s.observe(X)
    hs = dt * every
    P = o["power"]
    work = hs / 3 * (P[0] + P[-1] + 4 * P[1:-1:2].sum() + 2 * P[2:-1:2].sum())   # Simpson, n even
    dW = o["W"][-1] - o["W"][0]
    assert abs(dW) > 1e-4
    assert dW == pytest.approx(work, rel=1e-8)
    assert abs((o["W_disks"][-1] - o["W_disks"][0]) - work) > 1e3 * 1e-8 * abs(work)
    # pointwise, by 4th-order central differences of W along the orbit
    W = o["W"]
    dWdt = (W[:-4] - 8 * W[1:-3] + 8 * W[3:-1] - W[4:]) / (12 * hs)
    np.testing.assert_allclose(dWdt, P[2:-2], rtol=0, atol=1e-7 * np.abs(P).max())


def _omega(s, x, V):
    """Omega_ij = omega(V_i, V_j) of the canonical form omega = sum_i d theta_i ^ d p_i, p = M(theta) w."""
    def p(y):
        return s.dynamics(y)["M"] @ y[3:6]

    dP = []
    for j in range(V.shape[1]):
        e = 1e-4 / np.linalg.norm(V[:, j])            # a step of 1e-4 in the state: FD error ~1e-8
        dP.append((p(x + e * V[:, j]) - p(x - e * V[:, j])) / (2 * e))
    dP = np.stack(dP, axis=1)
    return V[:3].T @ dP - dP.T @ V[:3]


@pytest.mark.parametrize("m", [0.01, 0.5])
def test_flow_without_torque_preserves_phase_volume_on_the_physical_space(m):
    """Without torque the flow preserves phase volume on the physical space.

    The tangent map over 10 time units keeps the canonical 2-form of (theta, p = M w) on the
    physical space (Liouville), so its log-determinant in orthonormal physical bases is the
    boundary term (log det Omega(B0) - log det Omega(B1)) / 2 (measured to 5e-11 .. 1.3e-10).
    """
    s = make_massive(torque="none", W=0.3, rod_mass=m, r=0.2)
    x0 = s.initial_state(1)
    B0 = s.tangent_basis(x0)
    x1, V = s.advance_tangent(x0, 0.0, 0.01, 1000, B0)
    O0, O1 = _omega(s, x0, B0), _omega(s, x1, V)
    assert np.abs(V).max() > 10                                 # the map stretches (chaos)
    np.testing.assert_allclose(O1, O0, rtol=0, atol=1e-7 * np.abs(O0).max())
    B1 = s.tangent_basis(x1)
    logdet = np.linalg.slogdet(B1.T @ V)[1]
    boundary = 0.5 * (np.linalg.slogdet(O0)[1] - np.linalg.slogdet(_omega(s, x1, B1))[1])
    assert abs(boundary) > 1e-2
    assert logdet == pytest.approx(boundary, abs=1e-9)


# ------------------------------------------------------------------ tangents and constraint


def test_jacobian_is_the_derivative_of_the_field():
    s = make_massive(torque="self", rod_mass=0.3, r=0.2)
    x = _moving(s, 1, 0.6)
    J = s.jacobian(x)
    h = 1e-3
    Jfd = np.empty((6, 6))
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        d1 = (s.vector_field(x + e) - s.vector_field(x - e)) / (2 * h)
        d2 = (s.vector_field(x + 2 * e) - s.vector_field(x - 2 * e)) / (4 * h)
        Jfd[:, k] = (4 * d1 - d2) / 3
    np.testing.assert_allclose(J, Jfd, rtol=0, atol=1e-11)      # measured 5e-13
    assert s.divergence(x) == pytest.approx(np.trace(J), rel=1e-14)


@pytest.mark.parametrize("torque", ["self", "none"])
def test_tangent_map_is_the_derivative_of_advance(torque):
    s = make_massive(torque=torque, rod_mass=0.3, r=0.2)
    x = _moving(s, 1, 0.6)
    dt, n, eps = 0.01, 200, 1e-5
    B = s.tangent_basis(x)
    _x1, V = s.advance_tangent(x, 0.0, dt, n, B)
    Vfd = np.empty_like(V)
    for j in range(4):
        xp, xm = s.project(x + eps * B[:, j]), s.project(x - eps * B[:, j])
        Vfd[:, j] = (s.advance(xp, 0.0, dt, n) - s.advance(xm, 0.0, dt, n)) / (2 * eps)
    np.testing.assert_allclose(V, Vfd, rtol=0, atol=1e-7 * np.abs(V).max())   # measured 9e-10
    # and V stays in the physical tangent space
    B1 = s.tangent_basis(_x1)
    np.testing.assert_allclose(B1 @ (B1.T @ V), V, atol=1e-12 * np.abs(V).max())


def test_closure_and_its_rate_stay_zero_along_the_orbit():
    s = make_massive(torque="self", mu=0.3, r=0.2, rod_mass=0.05)
    X = s.trajectory(s.initial_state(1), 0.0, 0.02, 2000, 50)    # 1e5 steps
    o = s.observe(X)
    assert np.max(o["residual"]) < 1e-12
    assert np.max(np.abs(geometry.closure(X[:, :3], 0.2, 1.0))) < 1e-12
    assert np.max(o["W"]) > 1e-2                                  # it moved


# ------------------------------------------------------------------ the interface


def test_interface_initial_state_and_defaults():
    s = make_massive()
    analysis.check_system(s)
    assert (s.name, s.dim, s.phys_dim, s.default_dt) == ("massive", 6, 4, 0.02)
    assert s.params == {"torque": "self", "mu": 0.06, "nu": 1.5, "r": 0.1, "R": 1.0, "rod_mass": 0.01,
                        "rod_radius": 0.01, "disk_inertia": 1.0}
    e = make_reduced("exact")
    for seed in (0, 5):
        x, y = s.initial_state(seed), e.initial_state(seed)
        np.testing.assert_array_equal(x[:3], y[:3])              # the same surface point
        np.testing.assert_allclose(x[3:], y[3:], atol=1e-17)     # the same velocity direction, |w| = 0.01
    c = make_massive(torque="none", W=0.2, rod_mass=0.1)
    x = c.initial_state(3)
    assert c.energy(x) == pytest.approx(0.2, rel=1e-14)
    xe = make_reduced("exact", torque="none", W=0.2).initial_state(3)
    np.testing.assert_allclose(x[:3], xe[:3], atol=0)
    np.testing.assert_allclose(x[3:] / np.linalg.norm(x[3:]), xe[3:] / np.linalg.norm(xe[3:]), atol=1e-15)
    assert c.default_dt == pytest.approx(0.01 * math.sqrt(0.3 / 0.2))
    o = s.observe(s.trajectory(s.initial_state(0), 0.0, 0.02, 3, 10), np.zeros(3))
    assert set(o) >= {"W", "W_disks", "G", "residual", "cos_theta1", "theta_dot1", "Lambda", "F"}
    assert all(v.shape == (3,) for v in o.values())
    np.testing.assert_array_equal(s.advance(s.advance(s.initial_state(0), 0.0, 0.02, 7), 0.14, 0.02, 5),
                                  s.advance(s.initial_state(0), 0.0, 0.02, 12))


def test_parameters_and_states_are_checked_with_errors_that_name_them():
    with pytest.raises(TypeError, match="rod_masss"):
        make_massive(rod_masss=0.1)
    with pytest.raises(TypeError, match="mu"):
        make_massive(torque="none", mu=0.1)
    with pytest.raises(TypeError, match="W"):
        make_massive(torque="self", W=0.1)
    with pytest.raises(ValueError, match="torque"):
        make_massive(torque="lots")
    for name, bad in (("rod_mass", -0.1), ("rod_radius", -1.0), ("disk_inertia", 0.0), ("nu", -1.0),
                      ("mu", math.nan)):
        with pytest.raises(ValueError, match=name):
            make_massive(**{name: bad})
    with pytest.raises(TypeError, match="rod_mass"):
        make_massive(rod_mass="heavy")
    with pytest.raises(ValueError, match="r \\(pin radius\\)"):
        make_massive(r=1.5)
    with pytest.raises(ValueError, match="R \\(rod length\\)"):
        make_massive(R=0.5)
    with pytest.raises(ValueError, match="W"):
        make_massive(torque="none", W=-1.0)
    with pytest.raises(TypeError, match="project"):
        make_massive(project="yes")
    s = make_massive()
    x = s.initial_state(0)
    y = x.copy()
    y[0] += 1e-3
    with pytest.raises(ValueError, match="off the constraint"):
        s.advance(y, 0.0, 0.02, 1)
    y = x.copy()
    y[0] += 1e-9
    assert s.residual(s.advance(y, 0.0, 0.02, 1)) < 1e-14       # near ones are projected first
    with pytest.raises(ValueError, match="shape"):
        s.advance(x[:5], 0.0, 0.02, 1)
    with pytest.raises(ValueError, match="dt"):
        s.advance(x, 0.0, -0.02, 1)
    with pytest.raises(ValueError, match="V"):
        s.advance_tangent(x, 0.0, 0.02, 1, np.eye(5))


def test_without_projection_the_drift_is_refused():
    s = make_massive(project=False, drift_tol=1e-13)
    with pytest.raises(ConstraintDriftError, match="drift_tol"):
        s.advance(s.initial_state(0), 0.0, 0.2, 2000)
    w = make_massive(project=False, on_drift="warn", drift_tol=1e-13)
    with pytest.warns(ConstraintDriftWarning, match="drift_tol"):
        w.advance(w.initial_state(0), 0.0, 0.2, 2000)
    assert w.max_residual > 1e-13


# ------------------------------------------------------------------ slow


@pytest.mark.slow
def test_closure_residual_below_1e_12_over_1e7_steps():
    s = make_massive(torque="self", mu=0.39, r=0.1)
    X = s.trajectory(s.initial_state(0), 0.0, 0.02, 10_000, 1000)
    assert np.max(s.observe(X)["residual"]) < 1e-12


@pytest.mark.slow
def test_energy_drift_over_1e4_time_units_at_the_default_step():
    """Measured 3.7e-10 (the geodesic flow at its default step: 3.5e-10)."""
    s = make_massive(torque="none", W=0.3)
    X = s.trajectory(s.initial_state(0), 0.0, s.default_dt, 1000, 1000)
    assert np.abs(s.observe(X)["W"] / 0.3 - 1).max() < 1e-9


@pytest.mark.slow
def test_physical_exponents_of_the_conservative_flow_sum_to_zero():
    s = make_massive(torque="none", W=0.3, rod_mass=0.2, r=0.2)
    lya = analysis.lyapunov_spectrum(s, dt=0.01, T=1000.0, transient=10.0)
    assert lya.exponents[0] > 0.1
    assert abs(lya.exponents.sum()) < 2e-3, lya.exponents
