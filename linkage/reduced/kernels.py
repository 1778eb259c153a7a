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
from linkage.reduced.hinge import hinge_field, hinge_field_jac, schwarz_multiplier
from linkage.reduced.layout import (
    AVERAGED,
    CIRCUIT,
    EXACT,
    HINGE,
    MODE_PROJECT,
    MODE_PROJECT_STATE,
    MODE_RAISE,
    P_OMEGA,
    POTENTIAL,
)
from linkage.reduced.potential import potential_field, potential_field_jac

# Design (measured on the 2-core CI machine; see docs/systems.md):
# - Every system gets its own compiled loops (a factory specialises them on the field, the Jacobian
#   and the after-step treatment), exposed as small module-level cached kernels (`KERNELS[kind]`)
#   that are compiled lazily, per system, on first use. A shared kernel dispatching on the system
#   inside the loop costs ~1.7x per step, and paths that reference the exact model's geometry
#   kernel multiply the compile time, so no path of one system references another's code.
# - Small hot helpers are inlined at the numba-IR level (inline="always"): a non-inlined call with
#   array arguments costs ~30 ns here, about a field evaluation. Larger ones are plain calls.
# - error_model="numpy": divisions are not checked (a zero divisor gives inf/nan, which the
#   finiteness check turns into a ValueError); the checked model costs ~30% per step.
# - Trigonometry: each RK4 step calls sin/cos of the three angles once (and of Omega t for (27));
#   the stage points and the end point get theirs by the addition theorem from the displacement d,
#   with sin d, cos d from their Taylor series (|d| < 0.3: truncation < 3e-17). The step remains a
#   pure function of the state (bitwise reproducible).
# Status codes returned by the kernels:
OK, NONFINITE, DRIFT, MAXSTEPS, OFFSURFACE, BADINPUT = 0, 1, 2, 3, 4, 5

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

INLINE = "always"
NUMPY = "numpy"


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _sincos_small(d):
    if abs(d) < 0.3:
        z = d * d
        sd = d * (1.0 + z * (-1.0 / 6.0 + z * (1.0 / 120.0 + z * (-1.0 / 5040.0 + z * (
            1.0 / 362880.0 + z * (-1.0 / 39916800.0))))))
        cd = 1.0 + z * (-0.5 + z * (1.0 / 24.0 + z * (-1.0 / 720.0 + z * (1.0 / 40320.0 + z * (
            -1.0 / 3628800.0 + z * (1.0 / 479001600.0))))))
        return sd, cd
    return math.sin(d), math.cos(d)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _trig(x, sn, cs):
    for i in range(3):
        sn[i] = math.sin(x[i])
        cs[i] = math.cos(x[i])


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _shift(sb, cb, d, sn, cs):
    """sin, cos of (base angles + d) from those of the base angles (sb, cb)."""
    for i in range(3):
        sd, cd = _sincos_small(d[i])
        sn[i] = sb[i] * cd + cb[i] * sd
        cs[i] = cb[i] * cd - sb[i] * sd


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _wrap(x):
    for i in range(3):
        if abs(x[i]) > WRAP:
            x[i] -= TWO_PI * math.floor(x[i] / TWO_PI + 0.5)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _finite(x):
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    return True


# ---------------------------------------------------------------- fields with one signature
# (sn, cs = sin, cos of x[:3]; sO, cO = sin, cos of Omega t; g, H, th: scratch of the exact model;
#  D, g2, H2: scratch of the Jacobians)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _f_hinge(x, sn, cs, sO, cO, p, out, g, H, th):
    hinge_field(x, sn, cs, p, out)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _f_exact(x, sn, cs, sO, cO, p, out, g, H, th):
    exact_field(x, p, out, g, H, th)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _f_potential(x, sn, cs, sO, cO, p, out, g, H, th):
    potential_field(x, sn, cs, p, out)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _f_circuit(x, sn, cs, sO, cO, p, out, g, H, th):
    circuit_field(x, sn, cs, sO, cO, p, out)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _f_averaged(x, sn, cs, sO, cO, p, out, g, H, th):
    averaged_field(x, sn, p, out)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _j_hinge(x, sn, cs, sO, cO, p, out, J, D, g, H, th, g2, H2):
    hinge_field_jac(x, sn, cs, p, out, J, D)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _j_exact(x, sn, cs, sO, cO, p, out, J, D, g, H, th, g2, H2):
    exact_field_jac(x, p, out, J, D, g, H, th, g2, H2)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _j_potential(x, sn, cs, sO, cO, p, out, J, D, g, H, th, g2, H2):
    potential_field_jac(x, sn, cs, p, out, J, D)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _j_circuit(x, sn, cs, sO, cO, p, out, J, D, g, H, th, g2, H2):
    circuit_field_jac(x, sn, cs, sO, cO, p, out, J)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _j_averaged(x, sn, cs, sO, cO, p, out, J, D, g, H, th, g2, H2):
    averaged_field_jac(x, sn, cs, p, out, J)


# ---------------------------------------------------------------- constraints and projections


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _project_velocity(x, g):
    gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2]
    v = g[0] * x[3] + g[1] * x[4] + g[2] * x[5]
    wn = abs(x[3]) + abs(x[4]) + abs(x[5])
    if abs(v) > TOL_VEL * (1.0 + wn):
        f = v / gg
        x[3] -= f * g[0]
        x[4] -= f * g[1]
        x[5] -= f * g[2]


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _residual_sc(x, sn, cs):
    """max(|G|, |G_dot|) of the hinge constraint from the sines and cosines of the angles."""
    G = cs[0] + cs[1] + cs[2]
    v = -(sn[0] * x[3] + sn[1] * x[4] + sn[2] * x[5])
    return max(abs(G), abs(v))


@numba.njit(cache=True, error_model=NUMPY)
def _project_hinge(x, sn, cs, g, H):
    """Projection onto G = 0, G_dot = 0 given sn, cs = sin, cos of x[:3] (updated in place).

    Newton along grad G = -sin(theta); a correction below SMALL_STEP is second-order exact and the
    sines and cosines are updated by the addition theorem to second order (error < 1e-24). On return
    g, H hold grad G and Hess G at the projected angles. Returns the evaluations used.
    """
    it = 0
    while True:
        G = cs[0] + cs[1] + cs[2]
        it += 1
        if not abs(G) > TOL_POS:  # also stops on NaN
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


@numba.njit(cache=True, error_model=NUMPY)
def _project_exact(x, p, g, H, th):
    """Projection onto F = 0, F_dot = 0 (Newton along grad F); g, H end as grad F, Hess F."""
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
            # second-order exact: update grad F to first order (error O(d^2))
            e0 = g[0] + H[0, 0] * d0 + H[0, 1] * d1 + H[0, 2] * d2
            e1 = g[1] + H[1, 0] * d0 + H[1, 1] * d1 + H[1, 2] * d2
            e2 = g[2] + H[2, 0] * d0 + H[2, 1] * d1 + H[2, 2] * d2
            g[0] = e0
            g[1] = e1
            g[2] = e2
            break
    _project_velocity(x, g)
    return it


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _residual_exact(x, p, g, H, th):
    C = exact_constraint(x, p, g, H, th)
    v = g[0] * x[3] + g[1] * x[4] + g[2] * x[5]
    return max(abs(C), abs(v))


@numba.njit(cache=True, error_model=NUMPY)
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


# after-step treatments: (status, residual); sn, cs hold sin, cos of the new angles


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _after_hinge(x, p, mode, tol, sn, cs, g, H, th):
    if mode == MODE_PROJECT or mode == MODE_PROJECT_STATE:
        if _project_hinge(x, sn, cs, g, H) > MAXIT:
            _trig(x, sn, cs)
            return DRIFT, _residual_sc(x, sn, cs)
        return OK, 0.0
    res = _residual_sc(x, sn, cs)
    if not res <= tol and mode == MODE_RAISE:
        return DRIFT, res
    return OK, res


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _after_exact(x, p, mode, tol, sn, cs, g, H, th):
    if mode == MODE_PROJECT or mode == MODE_PROJECT_STATE:
        if _project_exact(x, p, g, H, th) > MAXIT:
            return DRIFT, _residual_exact(x, p, g, H, th)
        return OK, 0.0
    res = _residual_exact(x, p, g, H, th)
    if not res <= tol and mode == MODE_RAISE:
        return DRIFT, res
    return OK, res


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _after_free(x, p, mode, tol, sn, cs, g, H, th):
    return OK, 0.0


# initial projections (library trigonometry): number of constraint evaluations


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _proj0_hinge(x, p, sn, cs, g, H, th):
    _trig(x, sn, cs)
    return _project_hinge(x, sn, cs, g, H)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _proj0_exact(x, p, sn, cs, g, H, th):
    return _project_exact(x, p, g, H, th)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _proj0_free(x, p, sn, cs, g, H, th):
    return 0


# entry checks of the kernels: (status, residual); the state is projected in place (projecting modes)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _entry_hinge(x, p, mode, tol, itol, sn, cs, g, H, th):
    _trig(x, sn, cs)
    res = _residual_sc(x, sn, cs)
    if mode == MODE_PROJECT or mode == MODE_PROJECT_STATE:
        if not res <= itol:
            return OFFSURFACE, res
        if _project_hinge(x, sn, cs, g, H) > MAXIT:  # idempotent on projected states
            return DRIFT, res
        return OK, 0.0
    if not res <= tol and mode == MODE_RAISE:
        return DRIFT, res
    return OK, res


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _entry_exact(x, p, mode, tol, itol, sn, cs, g, H, th):
    res = _residual_exact(x, p, g, H, th)
    if mode == MODE_PROJECT or mode == MODE_PROJECT_STATE:
        if not res <= itol:
            return OFFSURFACE, res
        if _project_exact(x, p, g, H, th) > MAXIT:
            return DRIFT, res
        return OK, 0.0
    if not res <= tol and mode == MODE_RAISE:
        return DRIFT, res
    return OK, res


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _entry_free(x, p, mode, tol, itol, sn, cs, g, H, th):
    return OK, 0.0


@numba.njit(cache=True, error_model=NUMPY)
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
            a = 0.0
            for m in range(n):
                a += J[i, m] * V[m, j]
            K[i, j] = a


@numba.njit(cache=True, error_model=NUMPY)
def _mgs(V, logr):
    """V (n, k) -> Q in place by modified Gram-Schmidt (twice, for orthogonality to round-off);
    logr[j] = log R_jj (R_jj > 0; -inf for a column the map annihilated)."""
    n, k = V.shape
    for j in range(k):
        rjj = 0.0
        for _rep in range(2):
            for i in range(j):
                r = 0.0
                for a in range(n):
                    r += V[a, i] * V[a, j]
                for a in range(n):
                    V[a, j] -= r * V[a, i]
            nrm = 0.0
            for a in range(n):
                nrm += V[a, j] * V[a, j]
            nrm = math.sqrt(nrm)
            if _rep == 0:
                rjj = nrm
            if nrm > 0.0:
                for a in range(n):
                    V[a, j] /= nrm
        logr[j] = math.log(rjj) if rjj > 0.0 else -math.inf


# ---------------------------------------------------------------- the specialised loops


def _make(kind, field, field_jac, after, proj0, entry):
    """Compiled loops of one system (closures over its field, Jacobian, after-step, projection).

    Returns (trajectory, advance_tangent, field_jacobian, dop853), exposed through the cached
    module-level kernels below. Each closure gets a qualname unique to the system: numba names
    compiled code by qualname and a per-process counter, so the cached code of two systems'
    same-named closures could collide in another process and run the wrong system's code (seen:
    the averaged circuit's Jacobian computed by the potential model's). ``advance`` is a
    trajectory of one sample.
    """
    trig = kind != EXACT
    circuit = kind == CIRCUIT
    label = {HINGE: "hinge", EXACT: "exact", POTENTIAL: "potential", CIRCUIT: "circuit",
             AVERAGED: "averaged"}[kind]

    def jit(inline):
        """numba.njit under a qualname unique to this system (see the docstring)."""
        def deco(fn):
            fn.__name__ = f"_make_{label}_{fn.__name__}"  # distinct from the public kernels too
            fn.__qualname__ = fn.__name__
            return numba.njit(inline=INLINE if inline else "never", error_model=NUMPY)(fn)
        return deco

    @jit(inline=True)
    def carrier(t, dt, p):
        if not circuit:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        om = p[P_OMEGA]
        s0 = math.sin(om * t)
        c0 = math.cos(om * t)
        sh, ch = _sincos_small(0.5 * om * dt)
        s1 = s0 * ch + c0 * sh
        c1 = c0 * ch - s0 * sh
        return s0, c0, s1, c1, s1 * ch + c1 * sh, c1 * ch - s1 * sh

    @jit(inline=True)
    def step(t, x, dt, p, f, acc, xs, sb, cb, sn, cs, d, g, H, th):
        """One RK4 step of x in place; on return sn, cs hold sin, cos of the new angles."""
        n = x.shape[0]
        if trig:
            _trig(x, sb, cb)
        sO0, cO0, sO1, cO1, sO2, cO2 = carrier(t, dt, p)
        field(x, sb, cb, sO0, cO0, p, f, g, H, th)
        for i in range(n):
            acc[i] = f[i]
        for st in range(1, 4):
            a = dt if st == 3 else 0.5 * dt
            for i in range(n):
                xs[i] = x[i] + a * f[i]
            if trig:
                for i in range(3):
                    d[i] = a * f[i]
                _shift(sb, cb, d, sn, cs)
            w = 1.0 if st == 3 else 2.0
            sO = sO2 if st == 3 else sO1
            cO = cO2 if st == 3 else cO1
            field(xs, sn, cs, sO, cO, p, f, g, H, th)
            for i in range(n):
                acc[i] += w * f[i]
        h6 = dt / 6.0
        for i in range(n):
            di = h6 * acc[i]
            x[i] += di
            if i < 3:
                d[i] = di
        if trig:
            _shift(sb, cb, d, sn, cs)
        _wrap(x)

    @jit(inline=True)
    def run(x, t0, s0, dt, nsteps, p, mode, tol, f, acc, xs, sb, cb, sn, cs, d, g, H, th):
        """nsteps steps of x in place, the first at time t0 + s0 dt: (status, max residual, done)."""
        maxres = 0.0
        for s in range(nsteps):
            step(t0 + (s0 + s) * dt, x, dt, p, f, acc, xs, sb, cb, sn, cs, d, g, H, th)
            st, res = after(x, p, mode, tol, sn, cs, g, H, th)
            maxres = max(maxres, res)
            if st != OK:
                return st, maxres, s + 1
        if not _finite(x):
            return NONFINITE, maxres, nsteps
        return OK, maxres, nsteps

    @jit(inline=False)
    def trajectory(x0, t0, dt, nsamples, every, p, mode, tol, itol):
        n = x0.shape[0]
        x = x0.copy()
        X = np.empty((nsamples, n))
        f, acc, xs = np.empty(n), np.empty(n), np.empty(n)
        sb, cb, sn, cs, d = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
        g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
        if not _finite(x):
            return X, BADINPUT, 0.0, 0
        st, maxres = entry(x, p, mode, tol, itol, sn, cs, g, H, th)
        if st != OK:
            return X, st, maxres, 0
        for m in range(nsamples):
            st, res, _done = run(x, t0, m * every, dt, every, p, mode, tol, f, acc, xs, sb, cb, sn, cs,
                                 d, g, H, th)
            maxres = max(maxres, res)
            X[m] = x
            if st != OK:
                return X, st, maxres, m + 1
        return X, OK, maxres, nsamples

    @jit(inline=True)
    def tangent_step(t, x, V, dt, p, f, acc, xs, KV, accV, Vs, J, sb, cb, sn, cs, d, D, g, H, th, g2,
                     H2):
        """One RK4 step of the state and of the variational equations (the step's exact Jacobian)."""
        n = x.shape[0]
        k = V.shape[1]
        if trig:
            _trig(x, sb, cb)
        sO0, cO0, sO1, cO1, sO2, cO2 = carrier(t, dt, p)
        field_jac(x, sb, cb, sO0, cO0, p, f, J, D, g, H, th, g2, H2)
        _jv(J, V, KV)
        for i in range(n):
            acc[i] = f[i]
            for j in range(k):
                accV[i, j] = KV[i, j]
        for st in range(1, 4):
            a = dt if st == 3 else 0.5 * dt
            for i in range(n):
                xs[i] = x[i] + a * f[i]
                for j in range(k):
                    Vs[i, j] = V[i, j] + a * KV[i, j]
            if trig:
                for i in range(3):
                    d[i] = a * f[i]
                _shift(sb, cb, d, sn, cs)
            w = 1.0 if st == 3 else 2.0
            sO = sO2 if st == 3 else sO1
            cO = cO2 if st == 3 else cO1
            field_jac(xs, sn, cs, sO, cO, p, f, J, D, g, H, th, g2, H2)
            _jv(J, Vs, KV)
            for i in range(n):
                acc[i] += w * f[i]
                for j in range(k):
                    accV[i, j] += w * KV[i, j]
        h6 = dt / 6.0
        for i in range(n):
            di = h6 * acc[i]
            x[i] += di
            if i < 3:
                d[i] = di
            for j in range(k):
                V[i, j] += h6 * accV[i, j]
        if trig:
            _shift(sb, cb, d, sn, cs)  # as in the state step: the same orbit, bit for bit
        _wrap(x)

    @jit(inline=False)
    def advance_tangent(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol):
        """nint = 0: nsteps steps of state and tangent vectors. nint >= 1: nint intervals of nsteps
        steps, each followed by the QR factorisation of V (modified Gram-Schmidt, positive diagonal):
        V is replaced by Q and log R_jj is stored in logs[interval, j] (Benettin's method)."""
        n = x0.shape[0]
        k = V0.shape[1]
        x = x0.copy()
        V = V0.copy()
        logs = np.zeros((nint, k))
        f, acc, xs = np.empty(n), np.empty(n), np.empty(n)
        KV, accV, Vs = np.empty((n, k)), np.empty((n, k)), np.empty((n, k))
        J = np.zeros((n, n))
        sb, cb, sn, cs, d = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
        D, g, H, th, g2, H2 = (np.empty((3, 3)), np.empty(3), np.empty((3, 3)), np.empty(3),
                               np.empty(3), np.empty((3, 3)))
        if not (_finite(x) and _finite(V.ravel())):
            return x, V, logs, BADINPUT, 0.0, 0
        st, maxres = entry(x, p, mode, tol, itol, sn, cs, g, H, th)
        if st != OK:
            return x, V, logs, st, maxres, 0
        project = mode == MODE_PROJECT and kind in (HINGE, EXACT)
        if project:
            proj0(x, p, sn, cs, g, H, th)  # on the surface now: only fills grad C, Hess C
            _project_tangent(x, g, H, V)
        done = 0
        for m in range(max(nint, 1)):
            for _s in range(nsteps):
                tangent_step(t0 + done * dt, x, V, dt, p, f, acc, xs, KV, accV, Vs, J, sb, cb, sn, cs,
                             d, D, g, H, th, g2, H2)
                done += 1
                st, res = after(x, p, mode, tol, sn, cs, g, H, th)
                maxres = max(maxres, res)
                if st != OK:
                    return x, V, logs, st, maxres, done
                if project:
                    _project_tangent(x, g, H, V)
            if nint > 0:
                _mgs(V, logs[m])
        if not (_finite(x) and _finite(V.ravel())):
            return x, V, logs, NONFINITE, maxres, done
        return x, V, logs, OK, maxres, done

    @jit(inline=False)
    def field_jacobian(t, x, p):
        n = x.shape[0]
        f = np.empty(n)
        J = np.zeros((n, n))
        sn, cs = np.empty(3), np.empty(3)
        D, g, H, th, g2, H2 = (np.empty((3, 3)), np.empty(3), np.empty((3, 3)), np.empty(3),
                               np.empty(3), np.empty((3, 3)))
        _trig(x, sn, cs)
        om = p[P_OMEGA]
        field_jac(x, sn, cs, math.sin(om * t), math.cos(om * t), p, f, J, D, g, H, th, g2, H2)
        return f, J

    @jit(inline=True)
    def field_lib(t, x, p, out, sn, cs, g, H, th):
        _trig(x, sn, cs)
        om = p[P_OMEGA]
        field(x, sn, cs, math.sin(om * t), math.cos(om * t), p, out, g, H, th)

    @jit(inline=False)
    def dop853(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5):
        n = x0.shape[0]
        ns = 12
        m = t_out.shape[0]
        X = np.empty((m, n))
        K = np.empty((ns + 1, n))
        y = x0.copy()
        yn = np.empty(n)
        ys = np.empty(n)
        sn, cs = np.empty(3), np.empty(3)
        g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
        t = t0
        hp = h0
        acc = 0
        rej = 0
        maxres = 0.0
        field_lib(t, y, p, K[0], sn, cs, g, H, th)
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
                field_lib(t + C[s] * h, ys, p, K[s], sn, cs, g, H, th)
            for i in range(n):
                a = 0.0
                for j in range(ns):
                    a += B[j] * K[j, i]
                yn[i] = y[i] + h * a
            field_lib(t + h, yn, p, K[ns], sn, cs, g, H, th)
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
                _trig(y, sn, cs)
                st, res = after(y, p, mode, tol, sn, cs, g, H, th)
                maxres = max(maxres, res)
                if st != OK:
                    return X, st, maxres, acc, rej, row
                field_lib(t, y, p, K[0], sn, cs, g, H, th)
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

    return trajectory, advance_tangent, field_jacobian, dop853


_H = _make(HINGE, _f_hinge, _j_hinge, _after_hinge, _proj0_hinge, _entry_hinge)
_E = _make(EXACT, _f_exact, _j_exact, _after_exact, _proj0_exact, _entry_exact)
_P = _make(POTENTIAL, _f_potential, _j_potential, _after_free, _proj0_free, _entry_free)
_C = _make(CIRCUIT, _f_circuit, _j_circuit, _after_free, _proj0_free, _entry_free)
_A = _make(AVERAGED, _f_averaged, _j_averaged, _after_free, _proj0_free, _entry_free)
_H_TRAJ, _H_TAN, _H_FJ, _H_DOP = _H
_E_TRAJ, _E_TAN, _E_FJ, _E_DOP = _E
_P_TRAJ, _P_TAN, _P_FJ, _P_DOP = _P
_C_TRAJ, _C_TAN, _C_FJ, _C_DOP = _C
_A_TRAJ, _A_TAN, _A_FJ, _A_DOP = _A

# ---------------------------------------------------------------- cached public kernels, per system
# Entry (every kernel): a non-finite x0 (or V0) -> BADINPUT; in the projecting modes a residual above
# itol -> OFFSURFACE, else x0 is projected; unprojected modes check it against tol (MODE_RAISE).
# trajectory(x0, t0, dt, nsamples, every, p, mode, tol, itol)
#     -> (X (nsamples, n), status, maxres, rows)
# tangent(x0, t0, dt, nsteps, nint, V0 (n, k), p, mode, tol, itol) -> (x, V, logs (nint, k), status,
#     maxres, done): the exact Jacobian of the RK4 step; in MODE_PROJECT followed by the linearised
#     projection (and V0 first mapped by the linearised projection at x0); MODE_PROJECT_STATE
#     projects the state only. nint >= 1: nint intervals of nsteps, each followed by QR (logs).
# field_jacobian(t, x, p) -> (f (n,), J (n, n))
# dop853(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5)
#     -> (X (m, n), status, maxres, accepted, rejected, rows)
_NJ = dict(cache=True, error_model=NUMPY)


@numba.njit(**_NJ)
def hinge_trajectory(x0, t0, dt, nsamples, every, p, mode, tol, itol):
    return _H_TRAJ(x0, t0, dt, nsamples, every, p, mode, tol, itol)


@numba.njit(**_NJ)
def hinge_tangent(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol):
    return _H_TAN(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol)


@numba.njit(**_NJ)
def hinge_field_jacobian(t, x, p):
    return _H_FJ(t, x, p)


@numba.njit(**_NJ)
def hinge_dop853(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5):
    return _H_DOP(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5)


@numba.njit(**_NJ)
def exact_trajectory(x0, t0, dt, nsamples, every, p, mode, tol, itol):
    return _E_TRAJ(x0, t0, dt, nsamples, every, p, mode, tol, itol)


@numba.njit(**_NJ)
def exact_tangent(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol):
    return _E_TAN(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol)


@numba.njit(**_NJ)
def exact_field_jacobian(t, x, p):
    return _E_FJ(t, x, p)


@numba.njit(**_NJ)
def exact_dop853(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5):
    return _E_DOP(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5)


@numba.njit(**_NJ)
def potential_trajectory(x0, t0, dt, nsamples, every, p, mode, tol, itol):
    return _P_TRAJ(x0, t0, dt, nsamples, every, p, mode, tol, itol)


@numba.njit(**_NJ)
def potential_tangent(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol):
    return _P_TAN(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol)


@numba.njit(**_NJ)
def potential_field_jacobian(t, x, p):
    return _P_FJ(t, x, p)


@numba.njit(**_NJ)
def potential_dop853(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5):
    return _P_DOP(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5)


@numba.njit(**_NJ)
def circuit_trajectory(x0, t0, dt, nsamples, every, p, mode, tol, itol):
    return _C_TRAJ(x0, t0, dt, nsamples, every, p, mode, tol, itol)


@numba.njit(**_NJ)
def circuit_tangent(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol):
    return _C_TAN(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol)


@numba.njit(**_NJ)
def circuit_field_jacobian(t, x, p):
    return _C_FJ(t, x, p)


@numba.njit(**_NJ)
def circuit_dop853(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5):
    return _C_DOP(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5)


@numba.njit(**_NJ)
def averaged_trajectory(x0, t0, dt, nsamples, every, p, mode, tol, itol):
    return _A_TRAJ(x0, t0, dt, nsamples, every, p, mode, tol, itol)


@numba.njit(**_NJ)
def averaged_tangent(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol):
    return _A_TAN(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol)


@numba.njit(**_NJ)
def averaged_field_jacobian(t, x, p):
    return _A_FJ(t, x, p)


@numba.njit(**_NJ)
def averaged_dop853(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5):
    return _A_DOP(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5)


#: kind -> (trajectory, tangent, field_jacobian, dop853)
KERNELS = {
    HINGE: (hinge_trajectory, hinge_tangent, hinge_field_jacobian, hinge_dop853),
    EXACT: (exact_trajectory, exact_tangent, exact_field_jacobian, exact_dop853),
    POTENTIAL: (potential_trajectory, potential_tangent, potential_field_jacobian,
                potential_dop853),
    CIRCUIT: (circuit_trajectory, circuit_tangent, circuit_field_jacobian,
              circuit_dop853),
    AVERAGED: (averaged_trajectory, averaged_tangent, averaged_field_jacobian,
               averaged_dop853),
}


# ---------------------------------------------------------------- constraint values, projection


@numba.njit(cache=True, error_model=NUMPY)
def hinge_constraint_values(X, p):
    """(G, G_dot, grad G (m, 3), Hess G (m, 3, 3), Lambda (m,)) at the rows of X (m, 6)."""
    m = X.shape[0]
    C, Cd, lam = np.empty(m), np.empty(m), np.empty(m)
    G = np.empty((m, 3))
    HH = np.zeros((m, 3, 3))
    for i in range(m):
        x = X[i]
        acc = 0.0
        v = 0.0
        for k in range(3):
            c = math.cos(x[k])
            s = math.sin(x[k])
            acc += c
            G[i, k] = -s
            HH[i, k, k] = -c
            v -= s * x[3 + k]
        C[i] = acc
        Cd[i] = v
        lam[i] = schwarz_multiplier(x, p)
    return C, Cd, G, HH, lam


@numba.njit(cache=True, error_model=NUMPY)
def exact_constraint_values(X, p):
    """(F, F_dot, grad F (m, 3), Hess F (m, 3, 3), Lambda (m,)) at the rows of X (m, 6)."""
    m = X.shape[0]
    C, Cd, lam = np.empty(m), np.empty(m), np.empty(m)
    G = np.empty((m, 3))
    HH = np.empty((m, 3, 3))
    g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
    for i in range(m):
        x = X[i].copy()
        C[i] = exact_constraint(x, p, g, H, th)
        Cd[i] = g[0] * x[3] + g[1] * x[4] + g[2] * x[5]
        G[i] = g
        HH[i] = H
        lam[i] = exact_multiplier(x, p, g, H, th)
    return C, Cd, G, HH, lam


@numba.njit(cache=True, error_model=NUMPY)
def hinge_project(x0, p):
    """(projected copy of x0 (6,), constraint evaluations used; > MAXIT: no convergence)."""
    x = x0.copy()
    sn, cs, g, H = np.empty(3), np.empty(3), np.empty(3), np.empty((3, 3))
    _trig(x, sn, cs)
    return x, _project_hinge(x, sn, cs, g, H)


@numba.njit(cache=True, error_model=NUMPY)
def exact_project(x0, p):
    """(projected copy of x0 (6,), constraint evaluations used; > MAXIT: no convergence)."""
    x = x0.copy()
    g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
    return x, _project_exact(x, p, g, H, th)


#: kind -> (constraint_values, project) of the constrained systems
CONSTRAINT_KERNELS = {HINGE: (hinge_constraint_values, hinge_project),
                      EXACT: (exact_constraint_values, exact_project)}


def _check_cache() -> None:
    from linkage.reduced.cache import invalidate_stale

    try:
        path = hinge_trajectory._cache._cache_path  # numba's cache folder for this package
    except AttributeError:  # pragma: no cover - a numba without this attribute: nothing to do
        return
    invalidate_stale(path)


_check_cache()
