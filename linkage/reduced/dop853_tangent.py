"""The fixed-step 8th-order Dormand-Prince step with tangent vectors: Benettin's loop for the tight accuracy class.

Why DOP853's 8th-order solution: at a state error of 1e-11 per 10 time units RK4 needs dt = 0.0025
(400 steps, 1600 field evaluations per time unit); an 8th-order step reaches it at dt ~ 0.05 (12
evaluations each: ~240 per time unit), and the tables are published and already here
(:mod:`linkage.reduced.dop853_tables`, those of scipy and Hairer's code). Why a fixed step: the
tangent vectors are then carried by the exact Jacobian of one fixed map (the same Runge-Kutta
scheme applied to the variational equations), whose exponents are the ones computed; the cost per
time unit is known in advance; no step is rejected and no re-orthonormalisation restarts a step
size controller (what costs the adaptive peers most at short QR intervals). These flows are
smooth, not stiff, and their attractors bounded, so the local error is nearly uniform along the
orbit and adaptivity would buy little. The projection onto the constraint follows every step, as
in the RK4 loops, and the interval logic (QR, the physical projection, the divergence) is theirs.
"""

from __future__ import annotations

import math

import numpy as np

from linkage.reduced import dop853_tables
from linkage.reduced.layout import BADINPUT, MODE_PROJECT, NONFINITE, OK, P_OMEGA
from linkage.reduced.rk4 import _finite, _mgs, _trig, _wrap, named_jit

#: Stages of the 8th-order solution.
NS = dop853_tables.N_STAGES


def make_dop853_tangent(label, field_jac, constraint, *, carrier_on, dim=6):
    """The compiled fixed-step DOP853 loop with tangent vectors of one system (its field's Jacobian).

    ``advance_tangent8(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol, phys)`` has the signature
    and the results of the RK4 loop ``advance_tangent`` (:func:`linkage.reduced.rk4.make_loops`):
    (x, V, R (nint, k, k), div (nint,), status, maxres, done).
    """
    after, proj0, entry, project_tangent = (constraint.after, constraint.proj0, constraint.entry,
                                            constraint.tangent)
    orth_project = constraint.orth
    projecting = constraint.constrained
    circuit = carrier_on
    A = np.ascontiguousarray(dop853_tables.A)
    B = np.ascontiguousarray(dop853_tables.B)
    C = np.ascontiguousarray(dop853_tables.C)
    jit = named_jit(label)

    @jit(inline=True)
    def eval_jac(t, xs, p, f, J, sn, cs, D, g, H, th, g2, H2):
        _trig(xs, sn, cs)
        sO, cO = 0.0, 0.0
        if circuit:
            sO = math.sin(p[P_OMEGA] * t)
            cO = math.cos(p[P_OMEGA] * t)
        field_jac(xs, sn, cs, sO, cO, p, f, J, D, g, H, th, g2, H2)

    @jit(inline=True)
    def step8(t, x, V, dt, p, K, KV, xs, Vs, J, sn, cs, D, g, H, th, g2, H2):
        """One DOP853 step (8th-order solution) of x and of the variational equations, in place.

        The stage sums run over the nonzero coefficients only, stage by stage over contiguous
        rows (the tables' zeros: about a quarter of A, four of the twelve weights).
        """
        k = V.shape[1]
        for s in range(NS):
            for i in range(dim):
                xs[i] = x[i]
                for c in range(k):
                    Vs[i, c] = V[i, c]
            for j in range(s):
                a = dt * A[s, j]
                if a != 0.0:
                    for i in range(dim):
                        xs[i] += a * K[j, i]
                        for c in range(k):
                            Vs[i, c] += a * KV[j, i, c]
            eval_jac(t + C[s] * dt, xs, p, K[s], J, sn, cs, D, g, H, th, g2, H2)
            for c in range(k):  # KV[s] = J Vs, rows 0..2 of J are [0 I 0]
                KV[s, 0, c] = Vs[3, c]
                KV[s, 1, c] = Vs[4, c]
                KV[s, 2, c] = Vs[5, c]
            for i in range(3, dim):
                for c in range(k):
                    a = 0.0
                    for m in range(dim):
                        a += J[i, m] * Vs[m, c]
                    KV[s, i, c] = a
        for j in range(NS):
            b = dt * B[j]
            if b != 0.0:
                for i in range(dim):
                    x[i] += b * K[j, i]
                    for c in range(k):
                        V[i, c] += b * KV[j, i, c]
        _wrap(x)
        _trig(x, sn, cs)  # the after-step treatment reads sin, cos of the new angles

    @jit(inline=False)
    def advance_tangent8(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol, phys):
        k = V0.shape[1]
        x = x0.copy()
        V = V0.copy()
        Rs = np.zeros((nint, k, k))
        div = np.zeros(nint)
        K = np.empty((NS, dim))
        KV = np.empty((NS, dim, k))
        xs, f = np.empty(dim), np.empty(dim)
        Vs = np.empty((dim, k))
        J = np.zeros((dim, dim))
        sn, cs = np.empty(3), np.empty(3)
        D, g, H, th, g2, H2 = (np.empty((3, 3)), np.empty(3), np.empty((3, 3)), np.empty(3),
                               np.empty(3), np.empty((3, 3)))
        if not (_finite(x) and _finite(V.ravel())):
            return x, V, Rs, div, BADINPUT, 0.0, 0
        st, maxres = entry(x, p, mode, tol, itol, sn, cs, g, H, th)
        if st != OK:
            return x, V, Rs, div, st, maxres, 0
        project = mode == MODE_PROJECT and projecting
        if project:
            proj0(x, p, sn, cs, g, H, th)
            project_tangent(x, g, H, V)
        orth = phys != 0 and projecting
        done = 0
        for m in range(max(nint, 1)):
            if project and m > 0:
                proj0(x, p, sn, cs, g, H, th)
                project_tangent(x, g, H, V)
            for _s in range(nsteps):
                step8(t0 + done * dt, x, V, dt, p, K, KV, xs, Vs, J, sn, cs, D, g, H, th, g2, H2)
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
                eval_jac(t0 + done * dt, x, p, f, J, sn, cs, D, g, H, th, g2, H2)
                tr = 0.0
                for i in range(dim):
                    tr += J[i, i]
                div[m] = tr
        if not (_finite(x) and _finite(V.ravel())):
            return x, V, Rs, div, NONFINITE, maxres, done
        return x, V, Rs, div, OK, maxres, done

    return advance_tangent8
