"""Electronic chaos generator: circuit model (27), its average (29), component values -> (30); systems circuit, circuit-averaged."""

from __future__ import annotations

import math

import numba

from linkage.catalog import CIRCUIT_DEFAULTS, SYSTEM_INFO
from linkage.reduced import kernels, systems
from linkage.reduced.layout import P_GAMMA, P_MU, P_NU
from linkage.reduced.sysdef import SystemDef, register

# (27): theta_i' = u_i,  u_i' = mu u_i - nu u_i^3 + 2 w sin(Omega tau + theta_i) cos(Omega tau),
#       w' = -gamma w - 2 sum_i u_i sin(Omega tau + theta_i) cos(Omega tau).
# (29): the average over the period 2 pi / Omega of sin(Omega tau + theta) cos(Omega tau) is
#       sin(theta) / 2:  u_i' = mu u_i - nu u_i^3 + w sin theta_i,  w' = -gamma w - sum u_i sin theta_i.
# With gamma = 0, w - sum cos(theta) is a first integral of (29), and w = G turns (29) into (21).


@numba.njit(cache=True, error_model="numpy")
def circuit_field(x, sn, cs, sO, cO, p, out):
    """Vector field of (27), state (theta1..3, u1..3, w), into out (7,).

    sn, cs (3,) = sin, cos of the angles; sO, cO = sin, cos of Omega tau (dimensionless time tau).
    """
    mu = p[P_MU]
    nu = p[P_NU]
    w = x[6]
    acc = 0.0
    for i in range(3):
        u = x[3 + i]
        a = (sO * cs[i] + cO * sn[i]) * cO  # sin(Omega t + theta_i) cos(Omega t)
        out[i] = u
        out[3 + i] = mu * u - nu * u * u * u + 2.0 * w * a
        acc += u * a
    out[6] = -p[P_GAMMA] * w - 2.0 * acc


@numba.njit(cache=True, error_model="numpy")
def circuit_field_jac(x, sn, cs, sO, cO, p, out, J):
    """Field of (27) into out (7,) and its analytic Jacobian into J (7, 7) (arguments as circuit_field)."""
    mu = p[P_MU]
    nu = p[P_NU]
    w = x[6]
    for i in range(7):
        for k in range(7):
            J[i, k] = 0.0
    acc = 0.0
    for i in range(3):
        u = x[3 + i]
        ci = cs[i]
        si = sn[i]
        a = (sO * ci + cO * si) * cO  # sin(Omega t + theta_i) cos(Omega t)
        b = (cO * ci - sO * si) * cO  # cos(Omega t + theta_i) cos(Omega t) = da / dtheta_i
        out[i] = u
        out[3 + i] = mu * u - nu * u * u * u + 2.0 * w * a
        acc += u * a
        J[i, 3 + i] = 1.0
        J[3 + i, i] = 2.0 * w * b
        J[3 + i, 3 + i] = mu - 3.0 * nu * u * u
        J[3 + i, 6] = 2.0 * a
        J[6, i] = -2.0 * u * b
        J[6, 3 + i] = -2.0 * a
    out[6] = -p[P_GAMMA] * w - 2.0 * acc
    J[6, 6] = -p[P_GAMMA]


@numba.njit(cache=True, error_model="numpy")
def averaged_field(x, sn, p, out):
    """Vector field of the averaged circuit (29) into out (7,); sn (3,) = sin of the angles."""
    mu = p[P_MU]
    nu = p[P_NU]
    w = x[6]
    acc = 0.0
    for i in range(3):
        u = x[3 + i]
        si = sn[i]
        out[i] = u
        out[3 + i] = mu * u - nu * u * u * u + w * si
        acc += u * si
    out[6] = -p[P_GAMMA] * w - acc


@numba.njit(cache=True, error_model="numpy")
def averaged_field_jac(x, sn, cs, p, out, J):
    """Field of (29) into out (7,) and its analytic Jacobian into J (7, 7); sn, cs = sin, cos of x[:3]."""
    mu = p[P_MU]
    nu = p[P_NU]
    w = x[6]
    for i in range(7):
        for k in range(7):
            J[i, k] = 0.0
    acc = 0.0
    for i in range(3):
        u = x[3 + i]
        si = sn[i]
        ci = cs[i]
        out[i] = u
        out[3 + i] = mu * u - nu * u * u * u + w * si
        acc += u * si
        J[i, 3 + i] = 1.0
        J[3 + i, i] = w * ci
        J[3 + i, 3 + i] = mu - 3.0 * nu * u * u
        J[3 + i, 6] = si
        J[6, i] = -u * ci
        J[6, 3 + i] = -si
    out[6] = -p[P_GAMMA] * w - acc
    J[6, 6] = -p[P_GAMMA]


# ---------------------------------------------------------------- the systems circuit and circuit-averaged


@numba.njit(cache=True, inline="always", error_model="numpy")
def _circuit(x, sn, cs, sO, cO, p, out, g, H, th):
    circuit_field(x, sn, cs, sO, cO, p, out)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _circuit_jac(x, sn, cs, sO, cO, p, out, J, D, g, H, th, g2, H2):
    circuit_field_jac(x, sn, cs, sO, cO, p, out, J)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _averaged(x, sn, cs, sO, cO, p, out, g, H, th):
    averaged_field(x, sn, p, out)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _averaged_jac(x, sn, cs, sO, cO, p, out, J, D, g, H, th, g2, H2):
    averaged_field_jac(x, sn, cs, p, out, J)


CIRCUIT = register(SystemDef(
    "circuit", SYSTEM_INFO["circuit"].state, params=("mu", "nu", "gamma", "Omega"),
    defaults=dict(CIRCUIT_DEFAULTS),
    kernels=kernels.build("circuit", _circuit, _circuit_jac, carrier=True, dim=7),
    default_dt=systems.circuit_dt, initial_state=systems.circuit_state, cls=systems.CircuitSystem))
AVERAGED = register(SystemDef(
    "circuit-averaged", SYSTEM_INFO["circuit-averaged"].state, params=("mu", "nu", "gamma"),
    defaults={k: CIRCUIT_DEFAULTS[k] for k in ("mu", "nu", "gamma")},
    kernels=kernels.build("averaged", _averaged, _averaged_jac, dim=7),
    default_dt=systems.averaged_dt, initial_state=systems.circuit_state, cls=systems.CircuitSystem))


#: Nominal component values of the paper's circuit (Fig. 15, eqs. (23)-(24), erratum 7), SI units.
NOMINAL_COMPONENTS = {
    "R1": 2530.0,          # ohm: sets the negative conductance g = 1 / R1 (R2 = R3, erratum 7)
    "R": 100e3,            # ohm: R10 = R11 = R12
    "C": 2e-9,             # farad: C1 = C2 = C3
    "R0": 20e3,            # ohm: R13 = R14 = R15
    "C0": 1.6e-9,          # farad: C4
    "r": 2e6,              # ohm: R16 (leak of the integrator)
    "alpha": 1.0 / 2602.0,  # siemens: diode pair, differential conductance at low voltage
    "beta": 0.035,         # ampere / volt^3: cubic term of the diode characteristic
    "k": 2.0 * math.pi * 40e3,  # rad / (s V): frequency-tuning steepness of V1..V3
    "f": 20e3,             # hertz: reference frequency omega / (2 pi)
}


def circuit_parameters(**components: float) -> dict[str, float]:
    """Dimensionless (mu, nu, gamma, Omega) of (27) from component values, by (25)-(26).

    Keywords (SI units) override :data:`NOMINAL_COMPONENTS`: ``R1, R, C, R0, C0, r, alpha, beta,
    k, f`` and optionally ``g`` (siemens; default 1 / R1, i.e. R2 = R3 in g = R2 / (R1 R3)).
    With the nominal values this gives (30): mu = 0.07497, nu = 1.73156, gamma = 0.05,
    Omega = 20.1062; with R1 = 2.5 kOhm, mu = 0.4544. Also returns the time unit ``t0_s`` =
    2 sqrt(R C R0 C0) (seconds per unit of tau).
    """
    unknown = set(components) - set(NOMINAL_COMPONENTS) - {"g"}
    if unknown:
        raise TypeError(f"circuit_parameters() got unknown component(s) {sorted(unknown)}; "
                        f"valid: {', '.join([*NOMINAL_COMPONENTS, 'g'])}")
    c = {**NOMINAL_COMPONENTS, **components}
    for name, v in c.items():
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"component {name} must be a positive finite number (SI units), got {v!r}")
    g = c.get("g", 1.0 / c["R1"])
    t0 = 2.0 * math.sqrt(c["R"] * c["C"] * c["R0"] * c["C0"])
    return {
        "mu": 2.0 * (g * c["R"] - c["alpha"] * c["R"] - 1.0) * math.sqrt(c["R0"] * c["C0"] / (c["R"] * c["C"])),
        "nu": c["beta"] / (2.0 * c["k"] ** 2 * c["C"] * math.sqrt(c["R"] * c["C"] * c["R0"] * c["C0"])),
        "gamma": t0 / (c["r"] * c["C0"]),
        "Omega": t0 * 2.0 * math.pi * c["f"],
        "t0_s": t0,
    }


def to_physical(X, t, **components: float):
    """Map dimensionless states (..., 7) and times tau to SI: (t_s, theta, U_volts, W_volts) by (25)."""
    import numpy as np

    c = {**NOMINAL_COMPONENTS, **components}
    t0 = 2.0 * math.sqrt(c["R"] * c["C"] * c["R0"] * c["C0"])
    X = np.asarray(X, dtype=float)
    return (np.asarray(t, dtype=float) * t0, X[..., :3], X[..., 3:6] / (c["k"] * t0),
            X[..., 6] / (2.0 * c["k"] * c["R0"] * c["C0"]))
