"""Reduced equations of the paper (geodesic, hinge, exact, potential, circuit models) as analysis.System."""

from __future__ import annotations

from typing import Any

from linkage.reduced.base import ConstraintDriftError, ConstraintDriftWarning, ReducedSystem
from linkage.reduced.circuit import NOMINAL_COMPONENTS, circuit_parameters
from linkage.reduced.systems import SYSTEM_NAMES

__all__ = [
    "NOMINAL_COMPONENTS",
    "SYSTEM_NAMES",
    "ConstraintDriftError",
    "ConstraintDriftWarning",
    "ReducedSystem",
    "circuit_parameters",
    "make_reduced",
]


def make_reduced(name: str, **params: Any) -> ReducedSystem:
    """Build the reduced system ``name``: geodesic, hinge, exact, potential, circuit, circuit-averaged.

    Keywords (each system takes those that apply and raises ``TypeError`` naming the others):

    - ``torque`` (geodesic, hinge, exact, potential): ``"none"``, ``"energy"`` (law (15)) or
      ``"self"`` (law (18)); default ``"self"`` (geodesic: ``"none"`` only).
    - ``mu``, ``nu``: torque-law gains; defaults mu = 0.12, nu = 1.5 (energy, Fig. 4) and
      mu = 0.06, nu = 1.5 (self, Fig. 6); circuits (30): mu = 0.07497, nu = 1.73156.
    - ``W``: kinetic energy of the initial state of the conservative flows (torque ``"none"``),
      default 0.3 (Fig. 2).
    - ``r``, ``R`` (exact): pin radius and rod length, default 0.1 and 1.
    - ``gamma`` (circuits): leak, default 0.05; ``Omega`` (circuit (27)): default 20.1062.
    - Options: ``project`` and ``project_tangent`` (default True; constrained systems),
      ``drift_tol`` (1e-10), ``on_drift`` (``"raise"`` or ``"warn"``), ``input_tol`` (1e-6); see
      :class:`ReducedSystem`.
    """
    from linkage.reduced.systems import make_system

    return make_system(name, **params)
