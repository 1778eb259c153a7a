"""The constraints of the reduced systems: the Schwarz surface G = 0 and the closure F = 0; projection, checks, values."""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numba
import numpy as np

from linkage.geometry import closure_derivs_into_nb
from linkage.reduced.layout import (
    DRIFT,
    MODE_PROJECT,
    MODE_PROJECT_STATE,
    MODE_RAISE,
    OFFSURFACE,
    OK,
    P_R,
    P_RROD,
)
from linkage.reduced.rk4 import INLINE, NUMPY, _trig, named_jit

#: Position projection stops when |C| <= TOL_POS (C = G or F, both O(1) quantities).
TOL_POS = 1e-14
#: The velocity is projected when |C_dot| > TOL_VEL (1 + |theta_dot|).
TOL_VEL = 1e-15
#: Newton corrections smaller than this (radians) are second-order exact: no re-evaluation needed.
SMALL_STEP = 1e-8
MAXIT = 50


@numba.njit(cache=True, error_model=NUMPY)
def closure_constraint(x, p, g, H, th):
    """F(theta; r, R) at state x; writes grad F into g (3,), Hess F into H (3, 3); th (3,) scratch."""
    th[0] = x[0]
    th[1] = x[1]
    th[2] = x[2]
    return closure_derivs_into_nb(th, p[P_R], p[P_RROD], g, H)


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
        C = closure_constraint(x, p, g, H, th)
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
    C = closure_constraint(x, p, g, H, th)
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


@numba.njit(cache=True, error_model=NUMPY)
def _project_tangent_orth(x, g, H, V):
    """Orthogonal projection of the columns of V (6, k) onto the physical tangent space at x.

    The space is the complement of a1 = (g, 0) and a2 = (H w, g) (grad C, Hess C at x; w = x[3:6]):
    V <- V - A (A^T A)^-1 A^T V, what ``tangent_basis`` B gives as B B^T V.
    """
    hw0 = H[0, 0] * x[3] + H[0, 1] * x[4] + H[0, 2] * x[5]
    hw1 = H[1, 0] * x[3] + H[1, 1] * x[4] + H[1, 2] * x[5]
    hw2 = H[2, 0] * x[3] + H[2, 1] * x[4] + H[2, 2] * x[5]
    gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2]
    gh = g[0] * hw0 + g[1] * hw1 + g[2] * hw2
    a22 = hw0 * hw0 + hw1 * hw1 + hw2 * hw2 + gg
    det = gg * a22 - gh * gh
    for j in range(V.shape[1]):
        b1 = g[0] * V[0, j] + g[1] * V[1, j] + g[2] * V[2, j]
        b2 = hw0 * V[0, j] + hw1 * V[1, j] + hw2 * V[2, j] + g[0] * V[3, j] + g[1] * V[4, j] \
            + g[2] * V[5, j]
        c1 = (a22 * b1 - gh * b2) / det
        c2 = (gg * b2 - gh * b1) / det
        V[0, j] -= c1 * g[0] + c2 * hw0
        V[1, j] -= c1 * g[1] + c2 * hw1
        V[2, j] -= c1 * g[2] + c2 * hw2
        V[3, j] -= c2 * g[0]
        V[4, j] -= c2 * g[1]
        V[5, j] -= c2 * g[2]


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _orth_hinge(x, p, sn, cs, g, H, th, V):
    """Orthogonal projection of V onto the physical tangent space of G = 0 at x (sn, cs: scratch)."""
    _trig(x, sn, cs)
    for i in range(3):
        g[i] = -sn[i]
        for k in range(3):
            H[i, k] = 0.0
        H[i, i] = -cs[i]
    _project_tangent_orth(x, g, H, V)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _orth_exact(x, p, sn, cs, g, H, th, V):
    """Orthogonal projection of V onto the physical tangent space of F = 0 at x."""
    closure_constraint(x, p, g, H, th)
    _project_tangent_orth(x, g, H, V)


@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _orth_free(x, p, sn, cs, g, H, th, V):
    pass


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

@numba.njit(cache=True, inline=INLINE, error_model=NUMPY)
def _tangent_free(x, g, H, V):
    pass


# ---------------------------------------------------------------- constraint values, projection


@numba.njit(cache=True, error_model=NUMPY)
def schwarz_project(x0, p):
    """(projected copy of x0 (6,) onto G = 0, G_dot = 0, evaluations used; > MAXIT: no convergence)."""
    x = x0.copy()
    sn, cs, g, H = np.empty(3), np.empty(3), np.empty(3), np.empty((3, 3))
    _trig(x, sn, cs)
    return x, _project_hinge(x, sn, cs, g, H)


@numba.njit(cache=True, error_model=NUMPY)
def closure_project(x0, p):
    """(projected copy of x0 (6,) onto F = 0, F_dot = 0, evaluations used; > MAXIT: no convergence)."""
    x = x0.copy()
    g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
    return x, _project_exact(x, p, g, H, th)


def schwarz_values(label: str, multiplier):
    """The compiled Schwarz-surface values of rows of states.

    The compiled values of G at rows X (m, 6), with the system's ``multiplier(x, p)``:
    (G, G_dot, grad G (m, 3), Hess G (m, 3, 3), Lambda (m,)).
    """
    @named_jit(label)(inline=False)
    def constraint_values(X, p):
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
            lam[i] = multiplier(x, p)
        return C, Cd, G, HH, lam

    return constraint_values


def closure_values(label: str, multiplier):
    """The compiled closure values of rows of states.

    The compiled values of F at rows X (m, 6), with the system's ``multiplier(x, p, g, H, th)``:
    (F, F_dot, grad F (m, 3), Hess F (m, 3, 3), Lambda (m,)).
    """
    @named_jit(label)(inline=False)
    def constraint_values(X, p):
        m = X.shape[0]
        C, Cd, lam = np.empty(m), np.empty(m), np.empty(m)
        G = np.empty((m, 3))
        HH = np.empty((m, 3, 3))
        g, H, th = np.empty(3), np.empty((3, 3)), np.empty(3)
        for i in range(m):
            x = X[i].copy()
            C[i] = closure_constraint(x, p, g, H, th)
            Cd[i] = g[0] * x[3] + g[1] * x[4] + g[2] * x[5]
            G[i] = g
            HH[i] = H
            lam[i] = multiplier(x, p, g, H, th)
        return C, Cd, G, HH, lam

    return constraint_values


class Constraint(NamedTuple):
    """A holonomic constraint C(theta) = 0 of a 6-D linkage state, as the loops use it.

    ``after(x, p, mode, tol, sn, cs, g, H, th) -> (status, residual)``: the treatment after a step
    (projection or the drift check); ``proj0(x, p, sn, cs, g, H, th)``: projection of a state on
    the surface (fills g = grad C, H = Hess C); ``entry(x, p, mode, tol, itol, sn, cs, g, H, th)``:
    the check of the state handed in; ``tangent(x, g, H, V)``: the linearised projection of the
    tangent vectors; ``orth(x, p, sn, cs, g, H, th, V)``: the orthogonal projection of V onto the
    physical tangent space at x (what ``tangent_basis`` B gives as B B^T V); ``project(x0, p) -> (x, evaluations)``; ``values(label, multiplier)``: the
    factory of the compiled constraint values (C, C_dot, grad, Hess, Lambda) of rows of states.
    """

    name: str
    constrained: bool
    after: Any
    proj0: Any
    entry: Any
    tangent: Any
    project: Any = None
    values: Any = None
    orth: Any = _orth_free


#: The Schwarz surface G = sum cos theta = 0 (the hinge model; sines and cosines carried by the loops).
SCHWARZ = Constraint("G = sum cos theta", True, _after_hinge, _proj0_hinge, _entry_hinge, _project_tangent,
                     schwarz_project, schwarz_values, _orth_hinge)
#: The closure F(theta; r, R) = circumradius - R = 0 (linkage.geometry).
CLOSURE = Constraint("F(theta; r, R)", True, _after_exact, _proj0_exact, _entry_exact, _project_tangent,
                     closure_project, closure_values, _orth_exact)
#: No constraint.
FREE = Constraint("none", False, _after_free, _proj0_free, _entry_free, _tangent_free)
