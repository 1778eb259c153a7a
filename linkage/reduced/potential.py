"""Potential-interaction model (20)-(21): rotators coupled by U = (sum cos theta)^2 / 2 (erratum 5 sign); system potential."""

from __future__ import annotations

import numba

from linkage.catalog import SYSTEM_INFO, TORQUES
from linkage.reduced import kernels, systems
from linkage.reduced.layout import P_LAW, P_MU, P_NU
from linkage.reduced.sysdef import SystemDef, register
from linkage.reduced.torque import torque, torque_jac

# theta_ddot_i = M_i - dU/dtheta_i = M_i + G sin(theta_i),  G = sum_j cos(theta_j),  U = G^2 / 2.
# (The printed (21) has -G sin(theta_i), which pushes the motion away from G = 0; erratum 5.)


@numba.njit(cache=True, error_model="numpy")
def potential_field(x, sn, cs, p, out):
    """Vector field of (21), corrected, into out (6,); sn, cs (3,) = sin, cos of x[:3]."""
    s0, s1, s2 = sn[0], sn[1], sn[2]
    G = cs[0] + cs[1] + cs[2]
    m0, m1, m2 = torque(int(p[P_LAW]), p[P_MU], p[P_NU], x[3], x[4], x[5])
    out[0] = x[3]
    out[1] = x[4]
    out[2] = x[5]
    out[3] = m0 + G * s0
    out[4] = m1 + G * s1
    out[5] = m2 + G * s2


@numba.njit(cache=True, error_model="numpy")
def potential_field_jac(x, sn, cs, p, out, J, D):
    """Field into out (6,) and analytic Jacobian into J (6, 6); sn, cs = sin, cos of x[:3]; D scratch."""
    law = int(p[P_LAW])
    s = (sn[0], sn[1], sn[2])
    c = (cs[0], cs[1], cs[2])
    G = c[0] + c[1] + c[2]
    w = x[3:6]
    m = torque(law, p[P_MU], p[P_NU], w[0], w[1], w[2])
    torque_jac(law, p[P_MU], p[P_NU], w, D)
    # rows 3..5 are written whole below; rows 0..2 ([0 I 0]) only at their ones: J comes zeroed
    for i in range(3):
        out[i] = w[i]
        out[3 + i] = m[i] + G * s[i]
        J[i, 3 + i] = 1.0
        for k in range(3):
            J[3 + i, k] = -s[k] * s[i]
            J[3 + i, 3 + k] = D[i, k]
        J[3 + i, i] += G * c[i]


# ---------------------------------------------------------------- the system potential


@numba.njit(cache=True, inline="always", error_model="numpy")
def _field(x, sn, cs, sO, cO, p, out, g, H, th):
    potential_field(x, sn, cs, p, out)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _field_jac(x, sn, cs, sO, cO, p, out, J, D, g, H, th, g2, H2):
    potential_field_jac(x, sn, cs, p, out, J, D)


KERNELS = kernels.build("potential", _field, _field_jac)

POTENTIAL = register(SystemDef(
    "potential", SYSTEM_INFO["potential"].state, params=("mu", "nu", "W"), laws=TORQUES, torque="self",
    kernels=KERNELS, default_dt=systems.linkage_dt, initial_state=systems.on_schwarz))
