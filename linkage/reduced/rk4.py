"""The fixed-step RK4 loops of the reduced systems, specialised per system: states, samples, tangent vectors, QR."""

from __future__ import annotations

import math

import numba
import numpy as np

from linkage.reduced.layout import BADINPUT, MODE_PROJECT, NONFINITE, OK, P_OMEGA

# Design (measured on the 2-core CI machine; see docs/systems.md):
# - Every system gets its own compiled loops (a factory specialises them on the field, the Jacobian
#   and the constraint's after-step treatment), exposed by linkage.reduced.kernels as cached
#   entry points compiled lazily, per system, on first use. A shared kernel dispatching on the
#   system inside the loop costs ~1.7x per step, and paths that reference the exact model's
#   geometry kernel multiply the compile time, so no path of one system references another's code.
# - Small hot helpers are inlined at the numba-IR level (inline="always"): a non-inlined call with
#   array arguments costs ~30 ns here, about a field evaluation. Larger ones are plain calls.
# - error_model="numpy": divisions are not checked (a zero divisor gives inf/nan, which the
#   finiteness check turns into a ValueError); the checked model costs ~30% per step.
# - Trigonometry: each RK4 step calls sin/cos of the three angles once (and of Omega t for (27));
#   the stage points and the end point get theirs by the addition theorem from the displacement d,
#   with sin d, cos d from their Taylor series (|d| < 0.3: truncation < 3e-17). The step remains a
#   pure function of the state (bitwise reproducible).
#
# The field of a system has one signature (sn, cs = sin, cos of x[:3]; sO, cO = sin, cos of
# Omega t; g, H, th: scratch (3,), (3, 3), (3,); D, g2, H2: scratch of the Jacobians):
#     field(x, sn, cs, sO, cO, p, out, g, H, th)
#     field_jac(x, sn, cs, sO, cO, p, out, J, D, g, H, th, g2, H2)
# and rows 0..2 of its Jacobian are [0 I 0] (theta_dot = x[3:6]).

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


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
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
def _mgs(V, R):
    """V (n, k) -> Q in place by modified Gram-Schmidt (twice, for orthogonality to round-off).

    R (k, k) receives the triangle with V_old = Q R (R_jj >= 0; R_jj = 0 and a zero column for a
    direction the map annihilated).
    """
    n, k = V.shape
    for j in range(k):
        for i in range(k):
            R[i, j] = 0.0
        scale = 1.0
        for _rep in range(2):
            for i in range(j):
                r = 0.0
                for a in range(n):
                    r += V[a, i] * V[a, j]
                for a in range(n):
                    V[a, j] -= r * V[a, i]
                R[i, j] += scale * r
            nrm = 0.0
            for a in range(n):
                nrm += V[a, j] * V[a, j]
            nrm = math.sqrt(nrm)
            scale *= nrm
            if nrm > 0.0:
                for a in range(n):
                    V[a, j] /= nrm
        R[j, j] = scale
        if scale == 0.0:
            _complete(V, j)


@numba.njit(cache=True, error_model=NUMPY)
def _complete(V, j):
    """Column j of V (n, k), annihilated by the map, <- a unit vector orthogonal to columns 0..j-1.

    Keeps Q orthonormal (a full frame, as a Householder QR gives) where R_jj = 0.
    """
    n = V.shape[0]
    for e in range(n):
        for a in range(n):
            V[a, j] = 1.0 if a == e else 0.0
        for _rep in range(2):
            for i in range(j):
                r = V[e, i] if _rep == 0 else 0.0
                if _rep == 1:
                    for a in range(n):
                        r += V[a, i] * V[a, j]
                for a in range(n):
                    V[a, j] -= r * V[a, i]
        nrm = 0.0
        for a in range(n):
            nrm += V[a, j] * V[a, j]
        if nrm > 0.25:
            nrm = math.sqrt(nrm)
            for a in range(n):
                V[a, j] /= nrm
            return


# ---------------------------------------------------------------- the specialised loops


def named_jit(label: str):
    """``named_jit(label)(inline)``: numba.njit under a qualname unique to the system ``label``.

    numba names compiled code by qualname and a per-process counter, so the cached code of two
    systems' same-named closures could collide in another process and run the wrong system's code
    (seen: the averaged circuit's Jacobian computed by the potential model's).
    """
    def jit(inline):
        def deco(fn):
            fn.__name__ = f"_make_{label}_{fn.__name__}"  # distinct from the public kernels too
            fn.__qualname__ = fn.__name__
            return numba.njit(inline=INLINE if inline else "never", error_model=NUMPY)(fn)
        return deco
    return jit


def make_loops(label, field, field_jac, constraint, *, trig, carrier_on, dim=6):
    """Compiled RK4 loops of one system: (trajectory, advance_tangent, field_jacobian).

    ``field``, ``field_jac``: the system's field in the signature above; ``constraint``: its
    :class:`linkage.reduced.projection.Constraint` (``FREE`` without one); ``trig``: the field reads
    sin, cos of the angles (sn, cs), carried through the stages; ``carrier_on``: it reads sin, cos
    of Omega t (the circuit (27)); ``dim``: the state dimension, a compile-time constant of the
    tangent loops (the arrays handed in are checked to have it). ``advance`` is a trajectory of one sample.
    """
    after, proj0, entry, project_tangent = (constraint.after, constraint.proj0, constraint.entry,
                                            constraint.tangent)
    orth_project = constraint.orth
    projecting = constraint.constrained
    circuit = carrier_on
    jit = named_jit(label)

    @jit(inline=True)
    def jv(J, V, K):
        """K = J V with rows 0..2 of J [0 I 0], for the system's state dimension ``dim`` (a constant)."""
        k = V.shape[1]
        for j in range(k):
            K[0, j] = V[3, j]
            K[1, j] = V[4, j]
            K[2, j] = V[5, j]
            for i in range(3, dim):
                a = 0.0
                for m in range(dim):
                    a += J[i, m] * V[m, j]
                K[i, j] = a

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
        """Nsteps steps of x in place, the first at time t0 + s0 dt: (status, max residual, done)."""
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
        n = dim
        k = V.shape[1]
        if trig:
            _trig(x, sb, cb)
        sO0, cO0, sO1, cO1, sO2, cO2 = carrier(t, dt, p)
        field_jac(x, sb, cb, sO0, cO0, p, f, J, D, g, H, th, g2, H2)
        jv(J, V, KV)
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
            jv(J, Vs, KV)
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
    def advance_tangent(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol, phys):
        """The RK4 loop with tangent vectors, and QR after every interval.

        Nint = 0: nsteps steps of state and tangent vectors. nint >= 1: nint intervals of nsteps
        steps, each followed (phys = 1, constrained systems: after the orthogonal projection of V onto
        the physical tangent space at the interval's end) by the QR factorisation of V (modified
        Gram-Schmidt, positive diagonal): V is replaced by Q, R is stored in R[interval] and the
        divergence (trace of the field's Jacobian) at the interval's end in div[interval].
        """
        n = dim
        k = V0.shape[1]
        x = x0.copy()
        V = V0.copy()
        Rs = np.zeros((nint, k, k))
        div = np.zeros(nint)
        f, acc, xs = np.empty(n), np.empty(n), np.empty(n)
        KV, accV, Vs = np.empty((n, k)), np.empty((n, k)), np.empty((n, k))
        J = np.zeros((n, n))
        sb, cb, sn, cs, d = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
        D, g, H, th, g2, H2 = (np.empty((3, 3)), np.empty(3), np.empty((3, 3)), np.empty(3),
                               np.empty(3), np.empty((3, 3)))
        if not (_finite(x) and _finite(V.ravel())):
            return x, V, Rs, div, BADINPUT, 0.0, 0
        st, maxres = entry(x, p, mode, tol, itol, sn, cs, g, H, th)
        if st != OK:
            return x, V, Rs, div, st, maxres, 0
        project = mode == MODE_PROJECT and projecting
        if project:
            proj0(x, p, sn, cs, g, H, th)  # on the surface now: only fills grad C, Hess C
            project_tangent(x, g, H, V)
        orth = phys != 0 and projecting
        done = 0
        for m in range(max(nint, 1)):
            if project and m > 0:
                # as a new call would: the linearised projection of the frame Q at the interval's
                # start (it keeps the full-space adjoint normal to the annihilated directions)
                proj0(x, p, sn, cs, g, H, th)
                project_tangent(x, g, H, V)
            for _s in range(nsteps):
                tangent_step(t0 + done * dt, x, V, dt, p, f, acc, xs, KV, accV, Vs, J, sb, cb, sn, cs,
                             d, D, g, H, th, g2, H2)
                done += 1
                st, res = after(x, p, mode, tol, sn, cs, g, H, th)
                maxres = max(maxres, res)
                if st != OK:
                    return x, V, Rs, div, st, maxres, done
                if project:
                    project_tangent(x, g, H, V)
            if nint > 0:
                if orth:
                    orth_project(x, p, sn, cs, g, H, th, V)
                _mgs(V, Rs[m])
                _trig(x, sb, cb)
                t1 = t0 + done * dt
                sO, cO = 0.0, 0.0
                if circuit:
                    sO = math.sin(p[P_OMEGA] * t1)
                    cO = math.cos(p[P_OMEGA] * t1)
                field_jac(x, sb, cb, sO, cO, p, f, J, D, g, H, th, g2, H2)
                tr = 0.0
                for i in range(n):
                    tr += J[i, i]
                div[m] = tr
        if not (_finite(x) and _finite(V.ravel())):
            return x, V, Rs, div, NONFINITE, maxres, done
        return x, V, Rs, div, OK, maxres, done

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

    return trajectory, advance_tangent, field_jacobian
