"""Torque laws M(theta_dot) of the paper: none, energy (15) and self (18, with erratum 3)."""

from __future__ import annotations

import numba

#: Integer codes of the torque laws, as stored in the kernels' parameter vector.
LAWS = {"none": 0, "energy": 1, "self": 2}
NONE, ENERGY, SELF = 0, 1, 2


@numba.njit(cache=True, inline="always", error_model="numpy")
def torque(law, mu, nu, w0, w1, w2):
    """Torques (M1, M2, M3) (unit disk inertia: rad / time^2) at angular velocities w (rad / time).

    energy (15): M_i = (mu - nu sum_j w_j^2) w_i;  self (18): M_i = (mu - nu w_i^2) w_i;  none: 0.
    """
    if law == ENERGY:
        f = mu - nu * (w0 * w0 + w1 * w1 + w2 * w2)
        return f * w0, f * w1, f * w2
    if law == SELF:
        return (mu - nu * w0 * w0) * w0, (mu - nu * w1 * w1) * w1, (mu - nu * w2 * w2) * w2
    return 0.0, 0.0, 0.0


@numba.njit(cache=True, inline="always", error_model="numpy")
def torque_jac(law, mu, nu, w, D):
    """Write dM_i/dw_k into D (3, 3) at velocities w (3,)."""
    for i in range(3):
        for k in range(3):
            D[i, k] = 0.0
    if law == ENERGY:
        f = mu - nu * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
        for i in range(3):
            for k in range(3):
                D[i, k] = -2.0 * nu * w[i] * w[k]
            D[i, i] += f
    elif law == SELF:
        for i in range(3):
            D[i, i] = mu - 3.0 * nu * w[i] * w[i]


def law_code(name: str) -> int:
    """The integer code of torque law ``name`` (one of ``none``, ``energy``, ``self``)."""
    try:
        return LAWS[name]
    except KeyError:
        raise ValueError(f"torque must be one of {', '.join(LAWS)} (energy = law (15), "
                         f"self = law (18)), got {name!r}") from None
