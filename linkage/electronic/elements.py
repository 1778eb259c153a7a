"""Element values of the generator -> the parameters (26) of (27); the diode pair's fit; the units (25).

SI units throughout: ohm, farad, hertz, volt, ampere, second, Celsius. The mapping is the paper's
(26) (``linkage.reduced.circuit_parameters``) applied to each subsystem's own elements; with
the nominal values it is (30). Where the netlist departs from the assumptions of (26) (a finite
op-amp gain, multiplier scales, a detuned VCO) the departure is reported next to it.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from linkage.electronic.netlist import load_template
from linkage.reduced import circuit_parameters

#: ngspice's physical constants (CODATA 2014: src/include/ngspice/const.h of ngspice 39).
BOLTZMANN = 1.38064852e-23   # J/K
CHARGE = 1.6021766208e-19    # C
CELSIUS_TO_KELVIN = 273.15
#: Nominal temperature of the diode model (ngspice's default TNOM), Celsius.
TNOM_C = 27.0
#: ngspice's gmin: the conductance it puts across every junction, siemens.
GMIN = 1e-12
#: ngspice's diode defaults for the temperature law: band gap EG (eV) and exponent XTI.
DIODE_EG, DIODE_XTI = 1.11, 3.0
#: The variants (``.lib`` sections of elements.lib) and the default of each.
VARIANTS = {"opamp": ("ideal", "1pole"), "nle": ("pair", "poly")}
DEFAULT_VARIANTS = {"opamp": "ideal", "nle": "pair"}


def thermal_voltage(temp_c: float = TNOM_C) -> float:
    """kT/q in volts at ``temp_c`` Celsius, with ngspice's constants (0.0258649 V at 27 C)."""
    return BOLTZMANN * (temp_c + CELSIUS_TO_KELVIN) / CHARGE


def diode_pair_fit(alpha: float, beta: float, temp_c: float = TNOM_C, gmin: float = GMIN) -> tuple[float, float]:
    """(IS in A, N) of two antiparallel diodes with the Taylor series alpha U + beta U^3 + O(U^5).

    Their current 2 IS sinh(U/(N Vt)) + 2 gmin U at ``temp_c`` (alpha in S, beta in A/V^3).
    """
    if not (alpha > 2 * gmin and beta > 0):
        raise ValueError(f"the diode pair needs alpha > 2 gmin = {2 * gmin:g} S and beta > 0, got "
                         f"alpha={alpha!r}, beta={beta!r}")
    nvt = math.sqrt((alpha - 2 * gmin) / (6 * beta))
    return 3 * beta * nvt**3, nvt / thermal_voltage(temp_c)


def saturation_current(IS: float, N: float, temp_c: float, tnom_c: float = TNOM_C,
                       eg: float = DIODE_EG, xti: float = DIODE_XTI) -> float:
    """IS at ``temp_c`` by ngspice's law (diotemp.c): IS exp((T/Tnom - 1) EG/(N Vt(T)) + XTI/N ln(T/Tnom))."""
    T, Tn = temp_c + CELSIUS_TO_KELVIN, tnom_c + CELSIUS_TO_KELVIN
    return IS * math.exp((T / Tn - 1) * eg / (N * thermal_voltage(temp_c)) + xti / N * math.log(T / Tn))


def diode_pair_taylor(IS: float, N: float, temp_c: float = TNOM_C, gmin: float = GMIN) -> tuple[float, float]:
    """(alpha in S, beta in A/V^3) of the pair at ``temp_c``: the U and U^3 coefficients of its current."""
    nvt = N * thermal_voltage(temp_c)
    i_s = saturation_current(IS, N, temp_c)
    return 2 * i_s / nvt + 2 * gmin, i_s / (3 * nvt**3)


def diode_pair_current(U, IS: float, N: float, temp_c: float = TNOM_C, gmin: float = GMIN) -> np.ndarray:
    """Current (A) of the pair at voltage U (V): 2 IS(T) sinh(U / (N Vt)) + 2 gmin U."""
    U = np.asarray(U, dtype=float)
    return 2 * saturation_current(IS, N, temp_c) * np.sinh(U / (N * thermal_voltage(temp_c))) + 2 * gmin * U


def element_values(**overrides: float) -> dict[str, float]:
    """Every .param of the netlist template (SI floats) with ``overrides`` (by netlist name) applied."""
    return load_template().evaluate({k.upper(): v for k, v in overrides.items()})


@dataclasses.dataclass(frozen=True)
class Subsystem:
    """The elements of subsystem k as (23) sees them (SI).

    NIC R1, R2, R3; R; C; R0; k (rad/(s V)); the nonlinear element's alpha (S) and beta (A/V^3) at
    the run's temperature.
    """

    R1: float
    R2: float
    R3: float
    R: float
    C: float
    R0: float
    k: float
    alpha: float
    beta: float

    @property
    def g(self) -> float:
        """The NIC's negative conductance g = R2 / (R1 R3) (ideal op-amp), siemens."""
        return self.R2 / (self.R1 * self.R3)


_NIC = (("R1", "R2", "R3"), ("R4", "R5", "R6"), ("R7", "R8", "R9"))


def subsystems(values: dict[str, float], nle: str = "pair") -> tuple[Subsystem, Subsystem, Subsystem]:
    """The three subsystems of the element values ``values`` (all .params), for the variant ``nle``."""
    out = []
    for i in range(3):
        a, b, c = _NIC[i]
        if nle == "pair":
            alpha, beta = diode_pair_taylor(values[f"IS{i + 1}"], values[f"N{i + 1}"], values["TEMP"])
        elif nle == "poly":
            alpha, beta = values[f"ALPHA{i + 1}"], values[f"BETA{i + 1}"]
        else:
            raise ValueError(f"unknown nle variant {nle!r}; choose one of {', '.join(VARIANTS['nle'])}")
        out.append(Subsystem(values[a], values[b], values[c], values[f"R{10 + i}"], values[f"C{i + 1}"],
                             values[f"R{13 + i}"], 2 * math.pi * values[f"KV{i + 1}"], alpha, beta))
    return tuple(out)  # type: ignore[return-value]


@dataclasses.dataclass(frozen=True)
class Normalisation:
    """The units (25): tau = t / t0, u = k t0 U, w = 2 k R0 C0 W (means over the three subsystems).

    ``t0`` s per unit of tau; ``k`` rad/(s V); ``R0C0`` s; ``Omega`` = 2 pi f t0 (rad per tau).
    """

    t0: float
    k: float
    R0C0: float
    Omega: float

    def u_per_volt(self) -> float:
        """U per volt of U: k t0."""
        return self.k * self.t0

    def w_per_volt(self) -> float:
        """W per volt of W: 2 k R0 C0."""
        return 2 * self.k * self.R0C0


def normalisation(values: dict[str, float]) -> Normalisation:
    """The units (25) of the element values ``values``."""
    R = np.mean([values[f"R{10 + i}"] for i in range(3)])
    C = np.mean([values[f"C{i + 1}"] for i in range(3)])
    R0 = np.mean([values[f"R{13 + i}"] for i in range(3)])
    k = 2 * math.pi * np.mean([values[f"KV{i + 1}"] for i in range(3)])
    t0 = 2 * math.sqrt(R * C * R0 * values["C4"])
    return Normalisation(float(t0), float(k), float(R0 * values["C4"]), float(2 * math.pi * values["F5"] * t0))


def nic_gain(R2: float, R3: float, A0: float) -> float:
    """Vout / U of the NIC with an op-amp of gain A0: A0 / (1 + A0 R3 / (R2 + R3)) (2 for R2 = R3, A0 = inf)."""
    return 1.0 / (1.0 / A0 + R3 / (R2 + R3))


def equation_parameters(values: dict[str, float], nle: str = "pair") -> dict[str, Any]:
    """(26) of each subsystem and their means: what (27) the element values ``values`` make.

    Returns ``mu, nu, gamma, Omega, t0_s`` (means; (30) at the nominal values), ``mu_k, nu_k``
    (per subsystem), ``mu_eff`` (mean mu with the op-amps' finite gain A0 in the NIC:
    g_eff = (nic_gain - 1) / R1), ``alpha_k, beta_k`` (S, A/V^3), ``detuning`` (the VCOs' offset
    2 pi (KV V4 - F5) t0 per subsystem, rad per tau: 0 when centred on the reference) and
    ``coupling`` (KM^2 AVCO A5: the factor of both coupling terms, 1 in (27)).
    """
    subs = subsystems(values, nle)
    mus, nus, mus_eff = [], [], []
    common = {"C0": values["C4"], "r": values["R16"], "f": values["F5"]}
    gammas, omegas, t0s = [], [], []
    for s in subs:
        comp = {"R": s.R, "C": s.C, "R0": s.R0, "k": s.k, "alpha": s.alpha, "beta": s.beta, **common}
        p = circuit_parameters(g=s.g, R1=s.R1, **comp)
        g_eff = (nic_gain(s.R2, s.R3, values["A0"]) - 1) / s.R1
        mus.append(p["mu"])
        nus.append(p["nu"])
        mus_eff.append(circuit_parameters(g=g_eff, R1=s.R1, **comp)["mu"])
        gammas.append(p["gamma"])
        omegas.append(p["Omega"])
        t0s.append(p["t0_s"])
    norm = normalisation(values)
    detune = [2 * math.pi * (values[f"KV{i + 1}"] * values["V4"] - values["F5"]) * norm.t0 for i in range(3)]
    return {
        "mu": float(np.mean(mus)), "nu": float(np.mean(nus)), "gamma": float(np.mean(gammas)),
        "Omega": float(np.mean(omegas)), "t0_s": float(np.mean(t0s)),
        "mu_k": mus, "nu_k": nus, "mu_eff": float(np.mean(mus_eff)),
        "alpha_k": [s.alpha for s in subs], "beta_k": [s.beta for s in subs],
        "detuning": detune, "coupling": values["KM"] ** 2 * values["AVCO"] * values["A5"],
    }


def elements_for(values: dict[str, float], *, mu: float | None = None, nu: float | None = None,
                 gamma: float | None = None, Omega: float | None = None, nle: str = "pair") -> dict[str, float]:
    """Netlist overrides that give (27) the parameters asked for, by inverting (26) on ``values``.

    mu sets R1, R4, R7 (g = 1/R1 for R2 = R3); nu sets the nonlinear element's beta (the pair:
    IS and N refitted at TEMP, keeping alpha); gamma sets R16; Omega sets F5 and V4 (the VCOs stay
    centred, KV V4 = F5). Each subsystem is inverted with its own elements.
    """
    out: dict[str, float] = {}
    norm = normalisation(values)
    if Omega is not None:
        if not (math.isfinite(Omega) and Omega > 0):
            raise ValueError(f"Omega must be > 0 (rad per tau), got {Omega!r}")
        out["F5"] = Omega / (2 * math.pi * norm.t0)
        out["V4"] = out["F5"] / float(np.mean([values[f"KV{i + 1}"] for i in range(3)]))
    if gamma is not None:
        if not (math.isfinite(gamma) and gamma > 0):
            raise ValueError(f"gamma must be > 0 for the electronic circuit (R16 = t0 / (gamma C4) must be "
                             f"finite), got {gamma!r}")
        out["R16"] = norm.t0 / (gamma * values["C4"])
    subs = subsystems(values, nle)
    for i, s in enumerate(subs):
        beta = s.beta
        if nu is not None:
            if not (math.isfinite(nu) and nu > 0):
                raise ValueError(f"nu must be > 0 for the electronic circuit (a diode pair), got {nu!r}")
            beta = nu * 2 * s.k**2 * s.C * math.sqrt(s.R * s.C * s.R0 * values["C4"])
            if nle == "pair":
                IS, N = diode_pair_fit(s.alpha, beta, values["TEMP"])
                # IS is defined at TNOM: undo the temperature law
                out[f"IS{i + 1}"] = IS / saturation_current(1.0, N, values["TEMP"])
                out[f"N{i + 1}"] = N
            else:
                out[f"BETA{i + 1}"] = beta
        if mu is not None:
            if not math.isfinite(mu):
                raise ValueError(f"mu must be finite, got {mu!r}")
            g = (mu / (2 * math.sqrt(s.R0 * values["C4"] / (s.R * s.C))) + s.alpha * s.R + 1) / s.R
            if g <= 0:
                raise ValueError(f"mu={mu!r} needs a negative conductance g = {g:g} S <= 0: not a NIC")
            out[_NIC[i][0]] = s.R2 / (g * s.R3)
    return out
