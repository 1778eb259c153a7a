"""Tolerances of built devices and their draws: the cases, the uniform Monte Carlo draw, the one-at-a-time families.

A device is the twin with :class:`linkage.twin.imperfections.Imperfections` drawn from
:class:`Tolerances` (half-widths from ``linkage.catalog.TOLERANCES``, defaults
``TOLERANCE_DEFAULTS``): lengths, inertias, masses and motor coefficients uniformly within
+-tolerance, each axle's x and y within +-``axle``, each bearing's friction torque uniformly in
[0, ``friction`` x the law's peak torque] and its damping in [0, ``damping`` x mu].
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from linkage.catalog import PAPER, PAPER_NU, TOLERANCE_DEFAULTS, TOLERANCES, check_torque
from linkage.twin.imperfections import Imperfections, law_peak_torque


@dataclasses.dataclass(frozen=True)
class Case:
    """One operating point of the study: torque law, gain mu and saturation nu (the paper's units)."""

    torque: str
    mu: float
    nu: float = PAPER_NU

    def __post_init__(self) -> None:
        check_torque(self.torque)
        if self.torque == "none":
            raise ValueError("a robustness case needs a driving torque law (energy or self), got 'none'")
        from linkage.catalog import PARAMETERS

        object.__setattr__(self, "mu", PARAMETERS["mu"].check(self.mu))
        object.__setattr__(self, "nu", PARAMETERS["nu"].check(self.nu, "nu"))
        if not (self.mu > 0 and self.nu > 0):
            raise ValueError(f"a robustness case needs mu > 0 and nu > 0 (a self-oscillating law), got "
                             f"mu = {self.mu!r}, nu = {self.nu!r}")

    @property
    def key(self) -> str:
        """A file-name-safe key, e.g. ``self-mu0.06``."""
        return f"{self.torque}-mu{self.mu:g}" + ("" if self.nu == PAPER_NU else f"-nu{self.nu:g}")

    @property
    def label(self) -> str:
        """E.g. ``law (18), μ = 0.06``."""
        from linkage.catalog import law_label

        return f"{law_label(self.torque)}, μ = {self.mu:g}"

    @property
    def peak_torque(self) -> float:
        """The law's peak torque per axle (model units), the scale of the friction tolerance."""
        return law_peak_torque(self.torque, self.mu, self.nu)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"torque": self.torque, "mu": self.mu, "nu": self.nu}


#: The Monte Carlo's cases (issue 18): law (18) at mu = 0.06 and 0.39, law (15) at mu = 0.12.
CASES: tuple[Case, ...] = (Case("self", PAPER["mu_self"].value), Case("self", PAPER["mu_self_strong"].value),
                           Case("energy", PAPER["mu_energy"].value))


@dataclasses.dataclass(frozen=True)
class Tolerances:
    """Half-widths of the draws of a built device (names, units and defaults: ``linkage.catalog.TOLERANCES``)."""

    axle: float = TOLERANCE_DEFAULTS["axle"]
    pin_radius: float = TOLERANCE_DEFAULTS["pin_radius"]
    rod_length: float = TOLERANCE_DEFAULTS["rod_length"]
    disk_inertia: float = TOLERANCE_DEFAULTS["disk_inertia"]
    rod_mass: float = TOLERANCE_DEFAULTS["rod_mass"]
    friction: float = TOLERANCE_DEFAULTS["friction"]
    damping: float = TOLERANCE_DEFAULTS["damping"]
    mu: float = TOLERANCE_DEFAULTS["mu"]
    nu: float = TOLERANCE_DEFAULTS["nu"]

    def __post_init__(self) -> None:
        for name, par in TOLERANCES.items():
            object.__setattr__(self, name, par.check(getattr(self, name), f"tolerance {name} ({par.flag})"))
        for name in ("pin_radius", "rod_length", "disk_inertia", "rod_mass"):
            if getattr(self, name) >= 1.0:
                raise ValueError(f"tolerance {name} ({TOLERANCES[name].flag}) must be < 1 (a relative "
                                 f"half-width; 1 allows a zero {name.replace('_', ' ')}), got "
                                 f"{getattr(self, name)!r}")

    def scaled(self, factor: float) -> Tolerances:
        """Every tolerance times ``factor`` (>= 0)."""
        if not (math.isfinite(factor) and factor >= 0):
            raise ValueError(f"factor must be a finite number >= 0, got {factor!r}")
        return Tolerances(**{k: v * factor for k, v in self.as_dict().items()})

    def as_dict(self) -> dict[str, float]:
        """JSON-ready (name -> half-width)."""
        return dataclasses.asdict(self)

    def draw(self, case: Case, rng: np.random.Generator) -> Imperfections:
        """One built device's imperfections (the uniform draws of the module docstring)."""
        def sym(tol: float) -> tuple[float, ...]:
            return tuple(float(x) for x in tol * rng.uniform(-1.0, 1.0, 3))

        def pos(top: float) -> tuple[float, ...]:
            return tuple(float(x) for x in top * rng.uniform(0.0, 1.0, 3))

        peak = case.peak_torque
        return Imperfections(
            axle_dx=sym(self.axle), axle_dy=sym(self.axle), pin_radius_dev=sym(self.pin_radius),
            rod_length_dev=sym(self.rod_length), disk_inertia_dev=sym(self.disk_inertia),
            rod_mass_dev=sym(self.rod_mass), axle_friction=pos(self.friction * peak),
            axle_damping=pos(self.damping * case.mu), pin_friction=pos(self.friction * peak),
            pin_damping=pos(self.damping * case.mu), mu_dev=sym(self.mu), nu_dev=sym(self.nu))


#: The one-at-a-time families: name -> (what it sets, unit of its level, per-disk pattern). The
#: level multiplies the pattern; friction levels are fractions of the law's peak torque, damping
#: levels fractions of mu, the others as the imperfection's own unit.
FAMILIES: dict[str, tuple[tuple[str, ...], str, tuple[float, float, float]]] = {
    "axle": (("axle_dx",), "length", (1.0, -1.0, 0.0)),
    "pin_radius": (("pin_radius_dev",), "relative", (1.0, -1.0, 0.0)),
    "rod_length": (("rod_length_dev",), "relative", (1.0, -1.0, 0.0)),
    "disk_inertia": (("disk_inertia_dev",), "relative", (1.0, -1.0, 0.0)),
    "rod_mass": (("rod_mass_dev",), "relative", (1.0, 0.5, 0.0)),  # heavier rods (e > -1)
    "axle_friction": (("axle_friction",), "of the peak torque", (1.0, 1.0, 1.0)),
    "pin_friction": (("pin_friction",), "of the peak torque", (1.0, 1.0, 1.0)),
    "axle_damping": (("axle_damping",), "of mu", (1.0, 1.0, 1.0)),
    "mu_spread": (("mu_dev",), "relative", (1.0, -1.0, 0.0)),
    "nu_spread": (("nu_dev",), "relative", (1.0, -1.0, 0.0)),
}


#: The Monte Carlo tolerance (a field of :class:`Tolerances`, the same unit as the family's
#: level) that bounds each family's imperfection: a level over it says how many times the
#: default bound the family was pushed.
FAMILY_TOLERANCE: dict[str, str] = {
    "axle": "axle", "pin_radius": "pin_radius", "rod_length": "rod_length", "disk_inertia": "disk_inertia",
    "rod_mass": "rod_mass", "axle_friction": "friction", "pin_friction": "friction",
    "axle_damping": "damping", "mu_spread": "mu", "nu_spread": "nu",
}

def family_imperfections(family: str, level: float, case: Case) -> Imperfections:
    """The device of one-at-a-time family ``family`` at ``level`` (see :data:`FAMILIES`)."""
    if family not in FAMILIES:
        raise ValueError(f"unknown imperfection family {family!r}; choose one of {', '.join(FAMILIES)}")
    if not (isinstance(level, (int, float)) and math.isfinite(level) and level >= 0):
        raise ValueError(f"level of {family} must be a finite number >= 0, got {level!r}")
    fields, unit, pattern = FAMILIES[family]
    scale = case.peak_torque if unit == "of the peak torque" else case.mu if unit == "of mu" else 1.0
    vals = tuple(level * scale * w for w in pattern)
    return Imperfections(**{f: vals for f in fields})
