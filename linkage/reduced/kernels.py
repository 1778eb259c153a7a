"""Compiled integrators of the reduced systems: RK4 (state, tangent, samples), projection, DOP853."""

from __future__ import annotations

import math

import numba
import numpy as np

from linkage.reduced.circuit import (
    averaged_field,
    averaged_field_jac,
    circuit_field,
    circuit_field_jac,
)
from linkage.reduced.exact import exact_constraint, exact_field, exact_field_jac, exact_multiplier
from linkage.reduced.hinge import (
    hinge_field,
    hinge_field_jac,
    schwarz_constraint,
    schwarz_multiplier,
)
from linkage.reduced.layout import (
    CIRCUIT,
    EXACT,
    HINGE,
    MODE_PROJECT,
    MODE_RAISE,
    P_OMEGA,
    POTENTIAL,
)
from linkage.reduced.potential import potential_field, potential_field_jac

# One set of kernels serves every system: they dispatch on the integer system code `kind`, so each
# kernel is compiled once (cache=True) whatever the system. Status codes returned by the kernels:
OK, NONFINITE, DRIFT, MAXSTEPS = 0, 1, 2, 3

#: Position projection stops when |C| <= TOL_POS (C = G or F, both O(1) quantities).
TOL_POS = 1e-14
#: The velocity is projected when |C_dot| > TOL_VEL (1 + |theta_dot|).
TOL_VEL = 1e-15
#: Newton corrections smaller than this (radians) are second-order exact: no re-evaluation needed.
SMALL_STEP = 1e-8
MAXIT = 50
#: Angles leaving [-WRAP, WRAP] are shifted by a multiple of 2 pi into [-pi, pi] (keeps their
#: resolution at 2e-15 rad over any run; compare angles modulo 2 pi).
WRAP = 4.0 * math.pi
TWO_PI = 2.0 * math.pi

# Trigonometry: each RK4 step calls sin/cos of the three angles once (and of Omega t for (27)); the
# stage points and the end point get theirs by the addition theorem from the displacement d, with
# sin d, cos d from their Taylor series (|d| < 0.3: truncation < 3e-17). The step remains a pure
# function of the state (bitwise reproducible), and costs a quarter of the libm calls.



@numba.njit(cache=True)
def _scratch():
    """Scratch arrays of the fields: D (3, 3), g (3,), H (3, 3), th (3,), g2 (3,), H2 (3, 3)."""
    return (np.empty((3, 3)), np.empty(3), np.empty((3, 3)), np.empty(3), np.empty(3),
            np.empty((3, 3)))


@numba.njit(cache=True)
def _trig_scratch():
    """sin/cos at the base point and at a shifted point, and a displacement: 5 arrays (3,)."""
    return np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)


@numba.njit(cache=True)
def _sincos_small(d):
    if abs(d) < 0.3:
        z = d * d
        sd = d * (1.0 + z * (-1.0 / 6.0 + z * (1.0 / 120.0 + z * (-1.0 / 5040.0 + z * (
            1.0 / 362880.0 + z * (-1.0 / 39916800.0))))))
        cd = 1.0 + z * (-0.5 + z * (1.0 / 24.0 + z * (-1.0 / 720.0 + z * (1.0 / 40320.0 + z * (
            -1.0 / 3628800.0 + z * (1.0 / 479001600.0))))))
        return sd, cd
    return math.sin(d), math.cos(d)


@numba.njit(cache=True)
def _trig(x, sn, cs):
    for i in range(3):
        sn[i] = math.sin(x[i])
        cs[i] = math.cos(x[i])


@numba.njit(cache=True)
def _shift(sb, cb, d, sn, cs):
    """sin, cos of (base angles + d) from those of the base angles (sb, cb)."""
    for i in range(3):
        sd, cd = _sincos_small(d[i])
        sn[i] = sb[i] * cd + cb[i] * sd
        cs[i] = cb[i] * cd - sb[i] * sd


@numba.njit(cache=True)
def _wrap(x):
    for i in range(3):
        if abs(x[i]) > WRAP:
            x[i] -= TWO_PI * math.floor(x[i] / TWO_PI + 0.5)


# Field adapters with one signature. The public kernels take `kind` as a literal (numba.literally),
# so each is compiled once per system with the other systems' branches pruned and the small fields
# inlined (a runtime `kind` would cost ~3x: arrays passed to non-inlined calls are refcounted).


@numba.njit(cache=True)
def _f_hinge(x, sn, cs, sO, cO, p, out, sc):
    hinge_field(x, sn, cs, p, out)


@numba.njit(cache=True)
def _f_exact(x, sn, cs, sO, cO, p, out, sc):
    exact_field(x, p, out, sc[1], sc[2], sc[3])


@numba.njit(cache=True)
def _f_potential(x, sn, cs, sO, cO, p, out, sc):
    potential_field(x, sn, cs, p, out)


@numba.njit(cache=True)
def _f_circuit(x, sn, cs, sO, cO, p, out, sc):
    circuit_field(x, sn, cs, sO, cO, p, out)


@numba.njit(cache=True)
def _f_averaged(x, sn, cs, sO, cO, p, out, sc):
    averaged_field(x, sn, p, out)


@numba.njit(cache=True)
def _j_hinge(x, sn, cs, sO, cO, p, out, J, sc):
    hinge_field_jac(x, sn, cs, p, out, J, sc[0])


@numba.njit(cache=True)
def _j_exact(x, sn, cs, sO, cO, p, out, J, sc):
    exact_field_jac(x, p, out, J, sc[0], sc[1], sc[2], sc[3], sc[4], sc[5])


@numba.njit(cache=True)
def _j_potential(x, sn, cs, sO, cO, p, out, J, sc):
    potential_field_jac(x, sn, cs, p, out, J, sc[0])


@numba.njit(cache=True)
def _j_circuit(x, sn, cs, sO, cO, p, out, J, sc):
    circuit_field_jac(x, sn, cs, sO, cO, p, out, J)


@numba.njit(cache=True)
def _j_averaged(x, sn, cs, sO, cO, p, out, J, sc):
    averaged_field_jac(x, sn, cs, p, out, J)


@numba.njit(cache=True)
def _field(kind, x, sn, cs, sO, cO, p, out, sc):
    """The vector field at x into out; sn, cs = sin, cos of x[:3]; sO, cO = sin, cos of Omega t."""
    if kind == HINGE:
        _f_hinge(x, sn, cs, sO, cO, p, out, sc)
    elif kind == EXACT:
        _f_exact(x, sn, cs, sO, cO, p, out, sc)
    elif kind == POTENTIAL:
        _f_potential(x, sn, cs, sO, cO, p, out, sc)
    elif kind == CIRCUIT:
        _f_circuit(x, sn, cs, sO, cO, p, out, sc)
    else:
        _f_averaged(x, sn, cs, sO, cO, p, out, sc)


@numba.njit(cache=True)
def _field_jac(kind, x, sn, cs, sO, cO, p, out, J, sc):
    """The vector field into out and its Jacobian into J (arguments as _field)."""
    if kind == HINGE:
        _j_hinge(x, sn, cs, sO, cO, p, out, J, sc)
    elif kind == EXACT:
        _j_exact(x, sn, cs, sO, cO, p, out, J, sc)
    elif kind == POTENTIAL:
        _j_potential(x, sn, cs, sO, cO, p, out, J, sc)
    elif kind == CIRCUIT:
        _j_circuit(x, sn, cs, sO, cO, p, out, J, sc)
    else:
        _j_averaged(x, sn, cs, sO, cO, p, out, J, sc)


@numba.njit(cache=True)
def _field_at(kind, t, x, p, out, sc, tr):
    """The vector field at (x, t) with library trigonometry (reference path, DOP853)."""
    _trig(x, tr[0], tr[1])
    om = p[P_OMEGA]
    _field(kind, x, tr[0], tr[1], math.sin(om * t), math.cos(om * t), p, out, sc)


@numba.njit(cache=True)
def _constraint(kind, x, p, g, H, th):
    """C (G for the hinge, F for the exact model) at x; writes grad C into g, Hess C into H."""
    if kind == HINGE:
        return schwarz_constraint(x, g, H)
    return exact_constraint(x, p, g, H, th)


@numba.njit(cache=True)
def _residual(kind, x, p, sc):
    """max(|C|, |C_dot|) at state x, C_dot = grad C . theta_dot."""
    g = sc[1]
    C = _constraint(kind, x, p, g, sc[2], sc[3])
    v = g[0] * x[3] + g[1] * x[4] + g[2] * x[5]
    return max(abs(C), abs(v))


@numba.njit(cache=True)
def _residual_sc(x, sn, cs):
    """max(|G|, |G_dot|) of the hinge constraint from the sines and cosines of the angles."""
    G = cs[0] + cs[1] + cs[2]
    v = -(sn[0] * x[3] + sn[1] * x[4] + sn[2] * x[5])
    return max(abs(G), abs(v))


@numba.njit(cache=True)
def _project_velocity(x, g):
    gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2]
    v = g[0] * x[3] + g[1] * x[4] + g[2] * x[5]
    wn = abs(x[3]) + abs(x[4]) + abs(x[5])
    if abs(v) > TOL_VEL * (1.0 + wn):
        f = v / gg
        x[3] -= f * g[0]
        x[4] -= f * g[1]
        x[5] -= f * g[2]


@numba.njit(cache=True)
def _project_hinge(x, sn, cs, sc):
    """Projection onto G = 0, G_dot = 0 given sn, cs = sin, cos of x[:3] (updated in place).

    Newton along grad G = -sin(theta); a correction below SMALL_STEP is second-order exact and the
    sines and cosines are updated by the addition theorem to second order (error < 1e-24). On return
    sc[1], sc[2] hold grad G and Hess G at the projected angles. Returns the evaluations used.
    """
    g = sc[1]
    H = sc[2]
    it = 0
    while True:
        G = cs[0] + cs[1] + cs[2]
        it += 1
        if not abs(G) > TOL_POS:
            break
        if it > MAXIT:
            return it
        gg = sn[0] * sn[0] + sn[1] * sn[1] + sn[2] * sn[2]
        f = G / gg
        for i in range(3):
            x[i] += f * sn[i]
        if abs(f) * math.sqrt(gg) < SMALL_STEP:
            for i in range(3):
                d = f * sn[i]
                s0 = sn[i]
                sn[i] = s0 + cs[i] * d - 0.5 * s0 * d * d
                cs[i] = cs[i] - s0 * d - 0.5 * cs[i] * d * d
            break
        _trig(x, sn, cs)
    for i in range(3):
        g[i] = -sn[i]
        for k in range(3):
            H[i, k] = 0.0
        H[i, i] = -cs[i]
    _project_velocity(x, g)
    return it


@numba.njit(cache=True)
def _project_exact(x, p, sc):
    """Projection onto F = 0, F_dot = 0 (Newton along grad F); sc[1], sc[2] end as grad F, Hess F."""
    g = sc[1]
    H = sc[2]
    th = sc[3]
    it = 0
    while True:
        C = exact_constraint(x, p, g, H, th)
        it += 1
        if not abs(C) > TOL_POS:  # also stops on NaN
            break
        if it > MAXIT:
            return it
        gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2]
        f = C / gg
        d0 = -f * g[0]
        d1 = -f * g[1]
        d2 = -f * g[2]
        x[0] += d0
        x[1] += d1
        x[2] += d2
        if abs(f) * math.sqrt(gg) < SMALL_STEP:
            # second-order exact: update grad F to first order (error O(d^2) ~ 1e-16 |d|)
            e0 = g[0] + H[0, 0] * d0 + H[0, 1] * d1 + H[0, 2] * d2
            e1 = g[1] + H[1, 0] * d0 + H[1, 1] * d1 + H[1, 2] * d2
            e2 = g[2] + H[2, 0] * d0 + H[2, 1] * d1 + H[2, 2] * d2
            g[0] = e0
            g[1] = e1
            g[2] = e2
            break
    _project_velocity(x, g)
    return it


@numba.njit(cache=True)
def _project(kind, x, p, sc, tr):
    """Project x in place (library trigonometry); returns the number of constraint evaluations."""
    if kind == HINGE:
        _trig(x, tr[0], tr[1])
        return _project_hinge(x, tr[0], tr[1], sc)
    return _project_exact(x, p, sc)


@numba.njit(cache=True)
def _project_tangent(x, g, H, V):
    """Linearised projection applied to the columns of V (n, k) at the projected state x.

    d theta' = (I - n n^T) d theta;  d w' = d w - g (g . d w + (H w) . d theta') / |g|^2, so that
    g . d theta' = 0 and d(C_dot) = (H w) . d theta' + g . d w' = 0.
    """
    gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2]
    hw0 = H[0, 0] * x[3] + H[0, 1] * x[4] + H[0, 2] * x[5]
    hw1 = H[1, 0] * x[3] + H[1, 1] * x[4] + H[1, 2] * x[5]
    hw2 = H[2, 0] * x[3] + H[2, 1] * x[4] + H[2, 2] * x[5]
    for j in range(V.shape[1]):
        a = (g[0] * V[0, j] + g[1] * V[1, j] + g[2] * V[2, j]) / gg
        V[0, j] -= a * g[0]
        V[1, j] -= a * g[1]
        V[2, j] -= a * g[2]
        b = (hw0 * V[0, j] + hw1 * V[1, j] + hw2 * V[2, j]
             + g[0] * V[3, j] + g[1] * V[4, j] + g[2] * V[5, j]) / gg
        V[3, j] -= b * g[0]
        V[4, j] -= b * g[1]
        V[5, j] -= b * g[2]


@numba.njit(cache=True)
def _carrier(kind, t, dt, p):
    """sin, cos of Omega t, Omega (t + dt/2), Omega (t + dt) for the circuit (27), else zeros."""
    if kind != CIRCUIT:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    om = p[P_OMEGA]
    s0 = math.sin(om * t)
    c0 = math.cos(om * t)
    sh, ch = _sincos_small(0.5 * om * dt)
    s1 = s0 * ch + c0 * sh
    c1 = c0 * ch - s0 * sh
    return s0, c0, s1, c1, s1 * ch + c1 * sh, c1 * ch - s1 * sh


@numba.njit(cache=True)
def _rk4_step(kind, t, x, dt, p, ks, xs, sc, tr):
    """One RK4 step of x in place. On return tr[2], tr[3] hold sin, cos of the new angles (not EXACT)."""
    n = x.shape[0]
    k1, k2, k3, k4 = ks[0], ks[1], ks[2], ks[3]
    sb, cb, sn, cs, d = tr[0], tr[1], tr[2], tr[3], tr[4]
    trig = kind != EXACT
    if trig:
        _trig(x, sb, cb)
    sO0, cO0, sO1, cO1, sO2, cO2 = _carrier(kind, t, dt, p)
    h2 = 0.5 * dt
    _field(kind, x, sb, cb, sO0, cO0, p, k1, sc)
    for i in range(n):
        xs[i] = x[i] + h2 * k1[i]
    if trig:
        for i in range(3):
            d[i] = h2 * k1[i]
        _shift(sb, cb, d, sn, cs)
    _field(kind, xs, sn, cs, sO1, cO1, p, k2, sc)
    for i in range(n):
        xs[i] = x[i] + h2 * k2[i]
    if trig:
        for i in range(3):
            d[i] = h2 * k2[i]
        _shift(sb, cb, d, sn, cs)
    _field(kind, xs, sn, cs, sO1, cO1, p, k3, sc)
    for i in range(n):
        xs[i] = x[i] + dt * k3[i]
    if trig:
        for i in range(3):
            d[i] = dt * k3[i]
        _shift(sb, cb, d, sn, cs)
    _field(kind, xs, sn, cs, sO2, cO2, p, k4, sc)
    h6 = dt / 6.0
    for i in range(n):
        di = h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
        x[i] += di
        if i < 3:
            d[i] = di
    if trig:
        _shift(sb, cb, d, sn, cs)
    _wrap(x)


@numba.njit(cache=True)
def _jv(J, V, K):
    """K = J V for the fields of this package: rows 0..2 of J are [0 I 0] (theta_dot = w or u)."""
    n = V.shape[0]
    k = V.shape[1]
    for j in range(k):
        K[0, j] = V[3, j]
        K[1, j] = V[4, j]
        K[2, j] = V[5, j]
    for i in range(3, n):
        for j in range(k):
            acc = 0.0
            for m in range(n):
                acc += J[i, m] * V[m, j]
            K[i, j] = acc


@numba.njit(cache=True)
def _rk4_tangent_step(kind, t, x, V, dt, p, ks, Ks, xs, Vs, J, sc, tr):
    """One RK4 step of the state and of the variational equations (the exact Jacobian of the step)."""
    n = x.shape[0]
    k = V.shape[1]
    k1, k2, k3, k4 = ks[0], ks[1], ks[2], ks[3]
    K1, K2, K3, K4 = Ks[0], Ks[1], Ks[2], Ks[3]
    sb, cb, sn, cs, d = tr[0], tr[1], tr[2], tr[3], tr[4]
    trig = kind != EXACT
    if trig:
        _trig(x, sb, cb)
    sO0, cO0, sO1, cO1, sO2, cO2 = _carrier(kind, t, dt, p)
    h2 = 0.5 * dt
    _field_jac(kind, x, sb, cb, sO0, cO0, p, k1, J, sc)
    _jv(J, V, K1)
    for i in range(n):
        xs[i] = x[i] + h2 * k1[i]
        for j in range(k):
            Vs[i, j] = V[i, j] + h2 * K1[i, j]
    if trig:
        for i in range(3):
            d[i] = h2 * k1[i]
        _shift(sb, cb, d, sn, cs)
    _field_jac(kind, xs, sn, cs, sO1, cO1, p, k2, J, sc)
    _jv(J, Vs, K2)
    for i in range(n):
        xs[i] = x[i] + h2 * k2[i]
        for j in range(k):
            Vs[i, j] = V[i, j] + h2 * K2[i, j]
    if trig:
        for i in range(3):
            d[i] = h2 * k2[i]
        _shift(sb, cb, d, sn, cs)
    _field_jac(kind, xs, sn, cs, sO1, cO1, p, k3, J, sc)
    _jv(J, Vs, K3)
    for i in range(n):
        xs[i] = x[i] + dt * k3[i]
        for j in range(k):
            Vs[i, j] = V[i, j] + dt * K3[i, j]
    if trig:
        for i in range(3):
            d[i] = dt * k3[i]
        _shift(sb, cb, d, sn, cs)
    _field_jac(kind, xs, sn, cs, sO2, cO2, p, k4, J, sc)
    _jv(J, Vs, K4)
    h6 = dt / 6.0
    for i in range(n):
        di = h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
        x[i] += di
        if i < 3:
            d[i] = di
        for j in range(k):
            V[i, j] += h6 * (K1[i, j] + 2.0 * (K2[i, j] + K3[i, j]) + K4[i, j])
    if trig:
        _shift(sb, cb, d, sn, cs)
    _wrap(x)


@numba.njit(cache=True)
def _finite(x):
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    return True


@numba.njit(cache=True)
def _after_hinge(x, p, mode, tol, sc, tr):
    """Projection (MODE_PROJECT) or residual bookkeeping after a hinge step; tr[2], tr[3] hold
    sin, cos of the new angles. Returns (status, residual)."""
    if mode == MODE_PROJECT:
        if _project_hinge(x, tr[2], tr[3], sc) > MAXIT:
            return DRIFT, _residual(HINGE, x, p, sc)
        return OK, 0.0
    res = _residual_sc(x, tr[2], tr[3])
    if not res <= tol and mode == MODE_RAISE:
        return DRIFT, res
    return OK, res


@numba.njit(cache=True)
def _after_exact(x, p, mode, tol, sc, tr):
    """As _after_hinge for the exact model."""
    if mode == MODE_PROJECT:
        if _project_exact(x, p, sc) > MAXIT:
            return DRIFT, _residual(EXACT, x, p, sc)
        return OK, 0.0
    res = _residual(EXACT, x, p, sc)
    if not res <= tol and mode == MODE_RAISE:
        return DRIFT, res
    return OK, res


@numba.njit(cache=True)
def _after(kind, x, p, mode, tol, sc, tr):
    if kind == HINGE:
        return _after_hinge(x, p, mode, tol, sc, tr)
    if kind == EXACT:
        return _after_exact(x, p, mode, tol, sc, tr)
    return OK, 0.0


@numba.njit(cache=True)
def _advance(kind, x0, t0, dt, nsteps, p, mode, tol):
    """nsteps RK4 steps from x0 at t0. Returns (x, status, max residual, steps done)."""
    n = x0.shape[0]
    x = x0.copy()
    ks = np.empty((4, n))
    xs = np.empty(n)
    sc = _scratch()
    tr = _trig_scratch()
    maxres = 0.0
    for s in range(nsteps):
        _rk4_step(kind, t0 + s * dt, x, dt, p, ks, xs, sc, tr)
        st, res = _after(kind, x, p, mode, tol, sc, tr)
        maxres = max(maxres, res)
        if st != OK:
            return x, st, maxres, s + 1
    if not _finite(x):
        return x, NONFINITE, maxres, nsteps
    return x, OK, maxres, nsteps


@numba.njit(cache=True)
def _trajectory(kind, x0, t0, dt, nsamples, every, p, mode, tol):
    """States after every `every` steps, nsamples of them: (X (nsamples, n), status, maxres, rows)."""
    n = x0.shape[0]
    x = x0.copy()
    X = np.empty((nsamples, n))
    ks = np.empty((4, n))
    xs = np.empty(n)
    sc = _scratch()
    tr = _trig_scratch()
    maxres = 0.0
    for m in range(nsamples):
        base = m * every
        for s in range(every):
            _rk4_step(kind, t0 + (base + s) * dt, x, dt, p, ks, xs, sc, tr)
            st, res = _after(kind, x, p, mode, tol, sc, tr)
            maxres = max(maxres, res)
            if st != OK:
                X[m] = x
                return X, st, maxres, m + 1
        X[m] = x
        if not _finite(x):
            return X, NONFINITE, maxres, m + 1
    return X, OK, maxres, nsamples


@numba.njit(cache=True)
def _advance_tangent(kind, x0, t0, dt, nsteps, V0, p, mode, tol):
    """nsteps RK4 steps of state and tangent vectors V0 (n, k). Returns (x, V, status, maxres, done).

    The tangent update is the exact Jacobian of the RK4 step; in MODE_PROJECT it is followed by the
    linearised projection (and V0 is first mapped by the linearised projection at x0).
    """
    n = x0.shape[0]
    k = V0.shape[1]
    x = x0.copy()
    V = V0.copy()
    ks = np.empty((4, n))
    Ks = np.empty((4, n, k))
    xs = np.empty(n)
    Vs = np.empty((n, k))
    J = np.zeros((n, n))
    sc = _scratch()
    tr = _trig_scratch()
    maxres = 0.0
    if mode == MODE_PROJECT:
        _project(kind, x, p, sc, tr)
        _project_tangent(x, sc[1], sc[2], V)
    for s in range(nsteps):
        _rk4_tangent_step(kind, t0 + s * dt, x, V, dt, p, ks, Ks, xs, Vs, J, sc, tr)
        st, res = _after(kind, x, p, mode, tol, sc, tr)
        maxres = max(maxres, res)
        if st != OK:
            return x, V, st, maxres, s + 1
        if mode == MODE_PROJECT:
            _project_tangent(x, sc[1], sc[2], V)
    if not (_finite(x) and _finite(V.ravel())):
        return x, V, NONFINITE, maxres, nsteps
    return x, V, OK, maxres, nsteps


@numba.njit(cache=True)
def rk4_advance(kind, x0, t0, dt, nsteps, p, mode, tol):
    """nsteps RK4 steps from x0 (n,) at t0. Returns (x, status, max residual, steps done)."""
    numba.literally(kind)
    return _advance(kind, x0, t0, dt, nsteps, p, mode, tol)


@numba.njit(cache=True)
def rk4_trajectory(kind, x0, t0, dt, nsamples, every, p, mode, tol):
    """States after every `every` steps, nsamples of them: (X (nsamples, n), status, maxres, rows)."""
    numba.literally(kind)
    return _trajectory(kind, x0, t0, dt, nsamples, every, p, mode, tol)


@numba.njit(cache=True)
def rk4_advance_tangent(kind, x0, t0, dt, nsteps, V0, p, mode, tol):
    """nsteps RK4 steps of state and tangent vectors V0 (n, k). Returns (x, V, status, maxres, done).

    The tangent update is the exact Jacobian of the RK4 step; in MODE_PROJECT it is followed by the
    linearised projection (and V0 is first mapped by the linearised projection at x0).
    """
    numba.literally(kind)
    return _advance_tangent(kind, x0, t0, dt, nsteps, V0, p, mode, tol)


@numba.njit(cache=True)
def field_and_jacobian(kind, t, x, p):
    """(f (n,), J (n, n)) of the vector field at (x, t) (library trigonometry)."""
    n = x.shape[0]
    f = np.empty(n)
    J = np.zeros((n, n))
    sn = np.empty(3)
    cs = np.empty(3)
    _trig(x, sn, cs)
    om = p[P_OMEGA]
    _field_jac(kind, x, sn, cs, math.sin(om * t), math.cos(om * t), p, f, J, _scratch())
    return f, J


@numba.njit(cache=True)
def field_values(kind, t, X, p):
    """Vector field at each row of X (m, n) (times t (m,)): (m, n)."""
    m, n = X.shape
    out = np.empty((m, n))
    f = np.empty(n)
    sc = _scratch()
    tr = _trig_scratch()
    for i in range(m):
        _field_at(kind, t[i], X[i], p, f, sc, tr)
        out[i] = f
    return out


@numba.njit(cache=True)
def constraint_values(kind, X, p):
    """(C, C_dot, grad C (m, 3), Hess C (m, 3, 3), Lambda) at each row of X (m, 6)."""
    m = X.shape[0]
    C = np.empty(m)
    Cd = np.empty(m)
    G = np.empty((m, 3))
    HH = np.empty((m, 3, 3))
    lam = np.empty(m)
    sc = _scratch()
    for i in range(m):
        x = X[i].copy()
        C[i] = _constraint(kind, x, p, sc[1], sc[2], sc[3])
        Cd[i] = sc[1][0] * x[3] + sc[1][1] * x[4] + sc[1][2] * x[5]
        G[i] = sc[1]
        HH[i] = sc[2]
        if kind == HINGE:
            lam[i] = schwarz_multiplier(x, p)
        else:
            lam[i] = exact_multiplier(x, p, sc[1], sc[2], sc[3])
    return C, Cd, G, HH, lam


@numba.njit(cache=True)
def project_state(kind, x0, p):
    """(projected copy of x0, number of constraint evaluations; > MAXIT means no convergence)."""
    x = x0.copy()
    it = _project(kind, x, p, _scratch(), _trig_scratch())
    return x, it


# --------------------------------------------------------------------------- adaptive DOP853


@numba.njit(cache=True)
def dop853_solve(kind, x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5):
    numba.literally(kind)
    return _dop853(kind, x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5)


@numba.njit(cache=True)
def _dop853(kind, x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5):
    """Adaptive Dormand-Prince 8(5,3) (scipy's coefficients and error norm) with projection.

    Returns states at the times t_out (increasing, >= t0) as (X (m, n), status, maxres,
    accepted steps, rejected steps, rows filled). Each accepted step is followed by the same
    projection as the RK4 kernels (MODE_PROJECT), so FSAL is not used (13 evaluations per step).
    """
    n = x0.shape[0]
    ns = 12
    m = t_out.shape[0]
    X = np.empty((m, n))
    K = np.empty((ns + 1, n))
    y = x0.copy()
    yn = np.empty(n)
    ys = np.empty(n)
    sc = _scratch()
    tr = _trig_scratch()
    t = t0
    hp = h0
    acc = 0
    rej = 0
    maxres = 0.0
    _field_at(kind, t, y, p, K[0], sc, tr)
    row = 0
    while row < m and t_out[row] <= t:
        X[row] = y
        row += 1
    while row < m:
        if acc + rej >= max_steps:
            return X, MAXSTEPS, maxres, acc, rej, row
        target = t_out[row]
        h = hp
        hit = False
        if t + h >= target:
            h = target - t
            hit = True
        for s in range(1, ns):
            for i in range(n):
                a = 0.0
                for j in range(s):
                    a += A[s, j] * K[j, i]
                ys[i] = y[i] + h * a
            _field_at(kind, t + C[s] * h, ys, p, K[s], sc, tr)
        for i in range(n):
            a = 0.0
            for j in range(ns):
                a += B[j] * K[j, i]
            yn[i] = y[i] + h * a
        _field_at(kind, t + h, yn, p, K[ns], sc, tr)
        e5 = 0.0
        e3 = 0.0
        for i in range(n):
            scale = atol + rtol * max(abs(y[i]), abs(yn[i]))
            a5 = 0.0
            a3 = 0.0
            for j in range(ns + 1):
                a5 += E5[j] * K[j, i]
                a3 += E3[j] * K[j, i]
            e5 += (a5 / scale) ** 2
            e3 += (a3 / scale) ** 2
        err = 0.0
        if e5 > 0.0 or e3 > 0.0:
            err = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
        if not math.isfinite(err):
            return X, NONFINITE, maxres, acc, rej, row
        if err <= 1.0:
            acc += 1
            t = target if hit else t + h
            for i in range(n):
                y[i] = yn[i]
            _wrap(y)
            _trig(y, tr[2], tr[3])
            st, res = _after(kind, y, p, mode, tol, sc, tr)
            maxres = max(maxres, res)
            if st != OK:
                return X, st, maxres, acc, rej, row
            _field_at(kind, t, y, p, K[0], sc, tr)
            fac = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** (-1.0 / 8.0))
            hn = h * fac
            if hit and fac >= 1.0:
                hp = max(hp, hn)  # a step shortened to land on an output time says little
            else:
                hp = hn
            while row < m and t_out[row] <= t:
                X[row] = y
                row += 1
        else:
            rej += 1
            hp = h * max(0.2, 0.9 * err ** (-1.0 / 8.0))
            if not hp > 1e-14 * max(1.0, abs(t)):
                return X, NONFINITE, maxres, acc, rej, row
    return X, OK, maxres, acc, rej, row
