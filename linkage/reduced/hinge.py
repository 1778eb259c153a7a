"""Hinge model (13)-(14) on the Schwarz surface G = sum cos(theta) = 0, with the corrected multiplier; systems geodesic, hinge."""

from __future__ import annotations

import math

import numba

from linkage.catalog import SYSTEM_INFO, TORQUES
from linkage.reduced import kernels, systems
from linkage.reduced.layout import P_LAW, P_MU, P_NU
from linkage.reduced.projection import SCHWARZ
from linkage.reduced.sysdef import SystemDef, register
from linkage.reduced.torque import torque, torque_jac

# Equations of motion (derivation in docs/systems.md):
#   theta_ddot_i = M_i - Lambda sin(theta_i),
#   G_ddot = -sum_j (theta_dot_j^2 cos theta_j + sin theta_j theta_ddot_j) = 0
#   => Lambda = + sum_j (theta_dot_j^2 cos theta_j + M_j sin theta_j) / sum_j sin^2 theta_j
# (erratum 2: the printed (9), (14) have the opposite sign). Off the surface the same field keeps
# G_ddot = 0, so G and G_dot evolve as G0 + G_dot0 t: two neutral non-physical directions.


@numba.njit(cache=True, error_model="numpy")
def schwarz_multiplier(x, p):
    """Lambda of (14), corrected, at state x (6,): the multiplier that makes G_ddot = 0."""
    s0, s1, s2 = math.sin(x[0]), math.sin(x[1]), math.sin(x[2])
    c0, c1, c2 = math.cos(x[0]), math.cos(x[1]), math.cos(x[2])
    w0, w1, w2 = x[3], x[4], x[5]
    m0, m1, m2 = torque(int(p[P_LAW]), p[P_MU], p[P_NU], w0, w1, w2)
    S = s0 * s0 + s1 * s1 + s2 * s2
    N = w0 * w0 * c0 + w1 * w1 * c1 + w2 * w2 * c2 + m0 * s0 + m1 * s1 + m2 * s2
    return N / S


@numba.njit(cache=True, error_model="numpy")
def hinge_field(x, sn, cs, p, out):
    """Vector field of the hinge model into out (6,); sn, cs (3,) = sin, cos of the angles x[:3]."""
    s0, s1, s2 = sn[0], sn[1], sn[2]
    c0, c1, c2 = cs[0], cs[1], cs[2]
    w0, w1, w2 = x[3], x[4], x[5]
    m0, m1, m2 = torque(int(p[P_LAW]), p[P_MU], p[P_NU], w0, w1, w2)
    S = s0 * s0 + s1 * s1 + s2 * s2
    lam = (w0 * w0 * c0 + w1 * w1 * c1 + w2 * w2 * c2 + m0 * s0 + m1 * s1 + m2 * s2) / S
    out[0] = w0
    out[1] = w1
    out[2] = w2
    out[3] = m0 - lam * s0
    out[4] = m1 - lam * s1
    out[5] = m2 - lam * s2


@numba.njit(cache=True, error_model="numpy")
def hinge_field_jac(x, sn, cs, p, out, J, D):
    """Field into out (6,) and its analytic Jacobian into J (6, 6); sn, cs = sin, cos of x[:3]; D scratch."""
    law = int(p[P_LAW])
    mu = p[P_MU]
    nu = p[P_NU]
    s = (sn[0], sn[1], sn[2])
    c = (cs[0], cs[1], cs[2])
    w = x[3:6]
    m = torque(law, mu, nu, w[0], w[1], w[2])
    torque_jac(law, mu, nu, w, D)
    S = s[0] * s[0] + s[1] * s[1] + s[2] * s[2]
    N = 0.0
    for j in range(3):
        N += w[j] * w[j] * c[j] + m[j] * s[j]
    lam = N / S
    # rows 3..5 are written whole below; rows 0..2 ([0 I 0]) only at their ones: J comes zeroed
    for i in range(3):
        out[i] = w[i]
        out[3 + i] = m[i] - lam * s[i]
        J[i, 3 + i] = 1.0
    for k in range(3):
        # d Lambda / d theta_k and d Lambda / d w_k
        dlt = (-w[k] * w[k] * s[k] + m[k] * c[k] - 2.0 * lam * s[k] * c[k]) / S
        dn = 2.0 * w[k] * c[k]
        for j in range(3):
            dn += D[j, k] * s[j]
        dlw = dn / S
        for i in range(3):
            J[3 + i, k] = -s[i] * dlt
            J[3 + i, 3 + k] = D[i, k] - s[i] * dlw
        J[3 + k, k] -= lam * c[k]


# ---------------------------------------------------------------- the systems geodesic and hinge
# (the field in the loops' signature, linkage.reduced.rk4; one kernel set for both systems)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _field(x, sn, cs, sO, cO, p, out, g, H, th):
    hinge_field(x, sn, cs, p, out)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _field_jac(x, sn, cs, sO, cO, p, out, J, D, g, H, th, g2, H2):
    hinge_field_jac(x, sn, cs, p, out, J, D)


KERNELS = kernels.build("hinge", _field, _field_jac, SCHWARZ, multiplier=schwarz_multiplier)

GEODESIC = register(SystemDef(
    "geodesic", SYSTEM_INFO["geodesic"].state, params=("W",), laws=("none",), torque="none",
    law_hint="geodesic is the free flow (torque 'none'), got torque={torque!r}; use --system hinge "
             "--torque {torque}",
    kernels=KERNELS, default_dt=systems.linkage_dt, initial_state=systems.on_schwarz))
HINGE = register(SystemDef(
    "hinge", SYSTEM_INFO["hinge"].state, params=("mu", "nu", "W"), laws=TORQUES, torque="self",
    kernels=KERNELS, default_dt=systems.linkage_dt, initial_state=systems.on_schwarz))
