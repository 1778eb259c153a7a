"""Exact linkage model: massless rods, unit disk inertia, motion on the closure surface F(theta; r, R) = 0; system exact."""

from __future__ import annotations

import numba

from linkage.catalog import R_PIN_DEFAULT, R_ROD_DEFAULT, SYSTEM_INFO, TORQUES
from linkage.geometry import closure_derivs_into_nb
from linkage.reduced import kernels, systems
from linkage.reduced.layout import P_H3, P_LAW, P_MU, P_NU, P_R, P_RROD
from linkage.reduced.projection import CLOSURE
from linkage.reduced.projection import closure_constraint as exact_constraint
from linkage.reduced.sysdef import SystemDef, register
from linkage.reduced.torque import torque, torque_jac

# Equations of motion (docs/systems.md): with g = grad F, H = Hess F (linkage.geometry),
#   theta_ddot = M - Lambda g,   F_ddot = g . theta_ddot + theta_dot^T H theta_dot = 0
#   => Lambda = (g . M + theta_dot^T H theta_dot) / |g|^2.
# At R = 1, r -> 0: F = -(r/3) sum cos theta + O(r^2), and the model tends to the hinge model.


@numba.njit(cache=True, error_model="numpy")
def exact_multiplier(x, p, g, H, th):
    """Lambda at state x (6,): the multiplier that makes F_ddot = 0."""
    exact_constraint(x, p, g, H, th)
    w0, w1, w2 = x[3], x[4], x[5]
    m0, m1, m2 = torque(int(p[P_LAW]), p[P_MU], p[P_NU], w0, w1, w2)
    gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2]
    q = 0.0
    for i in range(3):
        for k in range(3):
            q += x[3 + i] * H[i, k] * x[3 + k]
    return (g[0] * m0 + g[1] * m1 + g[2] * m2 + q) / gg


@numba.njit(cache=True, error_model="numpy")
def exact_field(x, p, out, g, H, th):
    """Vector field of the exact model into out (6,); g, H, th are scratch (3,), (3, 3), (3,)."""
    lam = exact_multiplier(x, p, g, H, th)
    m0, m1, m2 = torque(int(p[P_LAW]), p[P_MU], p[P_NU], x[3], x[4], x[5])
    out[0] = x[3]
    out[1] = x[4]
    out[2] = x[5]
    out[3] = m0 - lam * g[0]
    out[4] = m1 - lam * g[1]
    out[5] = m2 - lam * g[2]


@numba.njit(cache=True, error_model="numpy")
def _quad_hess(th, w, p, g, H):
    closure_derivs_into_nb(th, p[P_R], p[P_RROD], g, H)
    q = 0.0
    for i in range(3):
        for k in range(3):
            q += w[i] * H[i, k] * w[k]
    return q


@numba.njit(cache=True, error_model="numpy")
def exact_field_jac(x, p, out, J, D, g, H, th, g2, H2):
    """Field into out (6,) and Jacobian into J (6, 6).

    Analytic in g, H; the one third-derivative term d(w^T H w)/d theta_k is a centred difference of
    the analytic Hessian with step p[P_H3] (truncation ~ h^2, round-off ~ 1e-16 / h: ~1e-10 relative).
    D (3, 3), g, th, g2 (3,), H, H2 (3, 3) are scratch.
    """
    law = int(p[P_LAW])
    mu = p[P_MU]
    nu = p[P_NU]
    exact_constraint(x, p, g, H, th)
    w = x[3:6]
    m = torque(law, mu, nu, w[0], w[1], w[2])
    torque_jac(law, mu, nu, w, D)
    gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2]
    Hw0 = H[0, 0] * w[0] + H[0, 1] * w[1] + H[0, 2] * w[2]
    Hw1 = H[1, 0] * w[0] + H[1, 1] * w[1] + H[1, 2] * w[2]
    Hw2 = H[2, 0] * w[0] + H[2, 1] * w[1] + H[2, 2] * w[2]
    Hw = (Hw0, Hw1, Hw2)
    q = w[0] * Hw0 + w[1] * Hw1 + w[2] * Hw2
    lam = (g[0] * m[0] + g[1] * m[1] + g[2] * m[2] + q) / gg
    # rows 3..5 are written whole below; rows 0..2 ([0 I 0]) only at their ones: J comes zeroed
    for i in range(3):
        out[i] = w[i]
        out[3 + i] = m[i] - lam * g[i]
        J[i, 3 + i] = 1.0
    h = p[P_H3]
    for k in range(3):
        th[0] = x[0]
        th[1] = x[1]
        th[2] = x[2]
        th[k] = x[k] + h
        qp = _quad_hess(th, w, p, g2, H2)
        th[k] = x[k] - h
        qm = _quad_hess(th, w, p, g2, H2)
        dq = (qp - qm) / (2.0 * h)
        hm = 0.0
        hg = 0.0
        gd = 0.0
        for j in range(3):
            hm += H[j, k] * m[j]
            hg += g[j] * H[j, k]
            gd += g[j] * D[j, k]
        dlt = (hm + dq - 2.0 * lam * hg) / gg
        dlw = (gd + 2.0 * Hw[k]) / gg
        for i in range(3):
            J[3 + i, k] = -lam * H[i, k] - g[i] * dlt
            J[3 + i, 3 + k] = D[i, k] - g[i] * dlw


# ---------------------------------------------------------------- the system exact


@numba.njit(cache=True, inline="always", error_model="numpy")
def _field(x, sn, cs, sO, cO, p, out, g, H, th):
    exact_field(x, p, out, g, H, th)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _field_jac(x, sn, cs, sO, cO, p, out, J, D, g, H, th, g2, H2):
    exact_field_jac(x, p, out, J, D, g, H, th, g2, H2)


KERNELS = kernels.build("exact", _field, _field_jac, CLOSURE, multiplier=exact_multiplier, trig=False)

EXACT = register(SystemDef(
    "exact", SYSTEM_INFO["exact"].state, params=("mu", "nu", "W", "r", "R"), laws=TORQUES, torque="self",
    defaults={"r": R_PIN_DEFAULT, "R": R_ROD_DEFAULT},
    kernels=KERNELS, default_dt=systems.linkage_dt, initial_state=systems.on_closure))
