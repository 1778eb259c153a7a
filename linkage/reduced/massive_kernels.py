"""Compiled integration of the massive-rod linkage: RK4 loops with tangents (6, k), projection onto F = 0, values."""

from __future__ import annotations

import numba
import numpy as np

from linkage.reduced.layout import (
    BADINPUT,
    DRIFT,
    MODE_PROJECT,
    MODE_PROJECT_STATE,
    MODE_RAISE,
    NONFINITE,
    OFFSURFACE,
    OK,
)
from linkage.reduced.massive_dynamics import (
    _MM,
    NK,
    Q_LAW,
    Q_MU,
    Q_NU,
    _accel,
    _bias,
    _field,
    _field_jac,
)
from linkage.reduced.projection import MAXIT, _project_tangent
from linkage.reduced.projection import _project_exact as _project
from linkage.reduced.projection import _residual_exact as _residual
from linkage.reduced.rk4 import _finite, _jv, _wrap
from linkage.reduced.torque import torque

# The projection is exact's (linkage.reduced.projection: Newton along grad F, then the velocity),
# as are the angle wrap, the finiteness checks and K = J V (linkage.reduced.rk4); the equations are
# in linkage.reduced.massive_dynamics. Status codes as every kernel's (linkage.reduced.layout).

__all__ = ["MAXIT", "NK", "massive_constraint_values", "massive_dynamics", "massive_field_jacobian",
           "massive_project", "massive_tangent", "massive_trajectory"]

_NJ = dict(cache=True, error_model="numpy")
_NJI = dict(cache=True, error_model="numpy", inline="always")


@numba.njit(**_NJI)
def _after(x, p, mode, tol, g, H, th):
    if mode == MODE_PROJECT or mode == MODE_PROJECT_STATE:
        if _project(x, p, g, H, th) > MAXIT:
            return DRIFT, _residual(x, p, g, H, th)
        return OK, 0.0
    res = _residual(x, p, g, H, th)
    if not res <= tol and mode == MODE_RAISE:
        return DRIFT, res
    return OK, res


@numba.njit(**_NJI)
def _entry(x, p, mode, tol, itol, g, H, th):
    res = _residual(x, p, g, H, th)
    if mode == MODE_PROJECT or mode == MODE_PROJECT_STATE:
        if not res <= itol:
            return OFFSURFACE, res
        if _project(x, p, g, H, th) > MAXIT:
            return DRIFT, res
        return OK, 0.0
    if not res <= tol and mode == MODE_RAISE:
        return DRIFT, res
    return OK, res



# ---------------------------------------------------------------- RK4


@numba.njit(**_NJI)
def _step(x, dt, p, f, acc, xs, K, g, H, th):
    """One RK4 step of x (6,) in place (the same arithmetic as the exact model's step)."""
    _field(x, p, f, K, g, H, th)
    for i in range(6):
        acc[i] = f[i]
    for st in range(1, 4):
        a = dt if st == 3 else 0.5 * dt
        for i in range(6):
            xs[i] = x[i] + a * f[i]
        w = 1.0 if st == 3 else 2.0
        _field(xs, p, f, K, g, H, th)
        for i in range(6):
            acc[i] += w * f[i]
    h6 = dt / 6.0
    for i in range(6):
        x[i] += h6 * acc[i]
    _wrap(x)


@numba.njit(**_NJ)
def massive_trajectory(x0, t0, dt, nsamples, every, p, mode, tol, itol):
    """(X (nsamples, 6), status, max residual, rows): the states after every ``every`` RK4 steps."""
    x = x0.copy()
    X = np.empty((nsamples, 6))
    f, acc, xs = np.empty(6), np.empty(6), np.empty(6)
    K = np.empty(NK)
    g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
    if not _finite(x):
        return X, BADINPUT, 0.0, 0
    st, maxres = _entry(x, p, mode, tol, itol, g, H, th)
    if st != OK:
        return X, st, maxres, 0
    for m in range(nsamples):
        for _s in range(every):
            _step(x, dt, p, f, acc, xs, K, g, H, th)
            st, res = _after(x, p, mode, tol, g, H, th)
            maxres = max(maxres, res)
            if st != OK:
                X[m] = x
                return X, st, maxres, m + 1
        if not _finite(x):
            X[m] = x
            return X, NONFINITE, maxres, m + 1
        X[m] = x
    return X, OK, maxres, nsamples


@numba.njit(**_NJ)
def massive_tangent(x0, t0, dt, nsteps, V0, p, mode, tol, itol):
    """(x, V, status, max residual, steps done) after ``nsteps`` RK4 steps of state and tangents V (6, k).

    The tangent update is RK4 applied to the variational equations with the field's Jacobian at each
    stage (the Jacobian of the RK4 step); in MODE_PROJECT followed by the linearised projection
    (and V0 first mapped by the linearised projection at x0).
    """
    k = V0.shape[1]
    x = x0.copy()
    V = V0.copy()
    f, acc, xs, xs2 = np.empty(6), np.empty(6), np.empty(6), np.empty(6)
    KV, accV, Vs = np.empty((6, k)), np.empty((6, k)), np.empty((6, k))
    J = np.zeros((6, 6))
    K, K2 = np.empty(NK), np.empty(NK)
    g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
    g2, H2, th2, D = np.empty(3), np.empty((3, 3)), np.empty(3), np.empty((3, 3))
    if not (_finite(x) and _finite(V.ravel())):
        return x, V, BADINPUT, 0.0, 0
    st, maxres = _entry(x, p, mode, tol, itol, g, H, th)
    if st != OK:
        return x, V, st, maxres, 0
    project = mode == MODE_PROJECT
    if project:
        _project(x, p, g, H, th)
        _project_tangent(x, g, H, V)
    for done in range(nsteps):
        _field_jac(x, p, f, J, K, g, H, th, K2, g2, H2, th2, xs2, D)
        _jv(J, V, KV)
        for i in range(6):
            acc[i] = f[i]
            for j in range(k):
                accV[i, j] = KV[i, j]
        for stg in range(1, 4):
            a = dt if stg == 3 else 0.5 * dt
            for i in range(6):
                xs[i] = x[i] + a * f[i]
                for j in range(k):
                    Vs[i, j] = V[i, j] + a * KV[i, j]
            w = 1.0 if stg == 3 else 2.0
            _field_jac(xs, p, f, J, K, g, H, th, K2, g2, H2, th2, xs2, D)
            _jv(J, Vs, KV)
            for i in range(6):
                acc[i] += w * f[i]
                for j in range(k):
                    accV[i, j] += w * KV[i, j]
        h6 = dt / 6.0
        for i in range(6):
            x[i] += h6 * acc[i]
            for j in range(k):
                V[i, j] += h6 * accV[i, j]
        _wrap(x)
        st, res = _after(x, p, mode, tol, g, H, th)
        maxres = max(maxres, res)
        if st != OK:
            return x, V, st, maxres, done + 1
        if project:
            _project_tangent(x, g, H, V)
    if not (_finite(x) and _finite(V.ravel())):
        return x, V, NONFINITE, maxres, nsteps
    return x, V, OK, maxres, nsteps


@numba.njit(**_NJ)
def massive_field_jacobian(x, p):
    """(f (6,), J (6, 6), Lambda) at the state x (6,)."""
    f = np.empty(6)
    J = np.zeros((6, 6))
    K, K2 = np.empty(NK), np.empty(NK)
    g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
    g2, H2, th2, D = np.empty(3), np.empty((3, 3)), np.empty(3), np.empty((3, 3))
    lam = _field_jac(x, p, f, J, K, g, H, th, K2, g2, H2, th2, np.empty(6), D)
    return f, J, lam


@numba.njit(**_NJ)
def massive_dynamics(x, p):
    """The terms of the equations at x (6,).

    (M (3, 3), c (3,), Q (3,), grad F (3,), Hess F (3, 3), Lambda, theta_ddot (3,), rho''(w, w), kinematic scratch K (NK,)).
    """
    K = np.empty(NK)
    g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
    _F, lam, a0, a1, a2 = _accel(x, p, K, g, H, th)
    c0, c1, c2, h2 = _bias(K, p, x[3], x[4], x[5], x[3], x[4], x[5])
    m0, m1, m2 = torque(int(p[Q_LAW]), p[Q_MU], p[Q_NU], x[3], x[4], x[5])
    M = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            M[i, j] = K[_MM + 3 * i + j]
    return (M, np.array([c0, c1, c2]), np.array([m0, m1, m2]), g, H, lam, np.array([a0, a1, a2]), h2, K)


@numba.njit(**_NJ)
def massive_constraint_values(X, p):
    """(F, F_dot, grad F (m, 3), Hess F (m, 3, 3), Lambda, E) at the rows of X (m, 6).

    E is the total kinetic energy w^T M w / 2 (rods included).
    """
    m = X.shape[0]
    C, Cd, lam, E = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    G = np.empty((m, 3))
    HH = np.empty((m, 3, 3))
    K = np.empty(NK)
    g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
    for i in range(m):
        x = X[i].copy()
        F, lm, _a0, _a1, _a2 = _accel(x, p, K, g, H, th)
        C[i] = F
        Cd[i] = g[0] * x[3] + g[1] * x[4] + g[2] * x[5]
        G[i] = g
        HH[i] = H
        lam[i] = lm
        e = 0.0
        for a in range(3):
            for b in range(3):
                e += x[3 + a] * K[_MM + 3 * a + b] * x[3 + b]
        E[i] = 0.5 * e
    return C, Cd, G, HH, lam, E


@numba.njit(**_NJ)
def massive_project(x0, p):
    """(projected copy of x0 (6,), constraint evaluations used; > MAXIT: no convergence)."""
    x = x0.copy()
    g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
    return x, _project(x, p, g, H, th)
