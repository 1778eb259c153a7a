"""Rules the reduced systems share: initial states, default steps, the circuits' observables, the state names."""

from __future__ import annotations

import math

import numpy as np

from linkage.catalog import CIRCUIT_DEFAULTS, SYSTEM_INFO, W_DEFAULT
from linkage.geometry import schwarz_point, surface_point, tangent_velocity
from linkage.reduced.base import ReducedSystem

__all__ = ["DT_CIRCUIT", "DT_CONSERVATIVE", "DT_DISSIPATIVE", "LINKAGE_STATE", "SMALL_SPEED", "CircuitSystem",
           "averaged_dt", "circuit_dt", "circuit_state", "linkage_dt", "on_closure", "on_schwarz",
           "schwarz_point", "tangent_velocity"]

#: The state of the linkage models and of the circuits (linkage.catalog).
LINKAGE_STATE = SYSTEM_INFO["hinge"].state
CIRCUIT_STATE = SYSTEM_INFO["circuit"].state
#: Speed |theta_dot| of the initial state of the dissipative systems ("small initial velocity").
SMALL_SPEED = 0.01
#: Fixed RK4 steps used when the caller gives none (time units; see docs/systems.md).
DT_CONSERVATIVE = 0.01   # at W = 0.3; scaled by sqrt(0.3 / W) (the geodesic flow has no time scale)
DT_DISSIPATIVE = 0.02
DT_CIRCUIT = 0.005       # (27) resolves the carrier Omega = 20: 60 steps per period


# --------------------------------------------------------------------------- default steps


def linkage_dt(params: dict) -> float:
    """The linkage models' step: DT_CONSERVATIVE sqrt(0.3 / W) without torque, else DT_DISSIPATIVE."""
    if "W" in params:
        return DT_CONSERVATIVE * math.sqrt(W_DEFAULT / params["W"])
    return DT_DISSIPATIVE


def circuit_dt(params: dict) -> float:
    """The step of (27): DT_CIRCUIT, shortened for a carrier faster than the nominal Omega."""
    return DT_CIRCUIT * min(1.0, CIRCUIT_DEFAULTS["Omega"] / params["Omega"])


def averaged_dt(params: dict) -> float:
    """The step of (29): DT_DISSIPATIVE."""
    return DT_DISSIPATIVE


# --------------------------------------------------------------------------- initial states


def _speed(params: dict) -> float:
    """|theta_dot| of the initial state: sqrt(2 W) for the conservative flows, SMALL_SPEED else."""
    return math.sqrt(2.0 * params["W"]) if "W" in params else SMALL_SPEED


def on_schwarz(s: ReducedSystem, rng: np.random.Generator) -> np.ndarray:
    """A state on the Schwarz surface.

    Angles on the Schwarz surface (linkage.geometry.schwarz_point), a random velocity tangent to it
    with |theta_dot| = sqrt(2 W) (conservative) or 0.01 ("small initial velocity", W = 5e-5).
    """
    th = schwarz_point(rng)
    x = np.concatenate([th, np.zeros(3)])
    grad = -np.sin(th)
    x[3:6] = tangent_velocity(rng, grad, _speed(s.params))
    return s.project(x) if s.constrained else x


def on_closure(s: ReducedSystem, rng: np.random.Generator) -> np.ndarray:
    """As :func:`on_schwarz` on the closure surface F = 0 (linkage.geometry.surface_point)."""
    th = surface_point(rng, s.params["r"], s.params["R"])
    x = s.project(np.concatenate([th, np.zeros(3)]))
    grad = s._k_cv(x[None, :], s._p)[2][0]
    x[3:6] = tangent_velocity(rng, grad, _speed(s.params))
    return s.project(x)


def circuit_state(s: ReducedSystem, rng: np.random.Generator) -> np.ndarray:
    """Theta on the Schwarz surface, small u (|u| = 0.01) tangent to it, w = sum cos theta (= 0)."""
    th = schwarz_point(rng)
    u = tangent_velocity(rng, -np.sin(th), SMALL_SPEED)
    return np.concatenate([th, u, [np.cos(th).sum()]])


# --------------------------------------------------------------------------- the circuits' class


class CircuitSystem(ReducedSystem):
    """Circuit models (27) and (29): state (theta1..3, u1..3, w), dimensionless time tau."""

    def observe(self, X, t=None) -> dict[str, np.ndarray]:
        """As :meth:`ReducedSystem.observe` (W = sum u^2 / 2, theta_dot1 = u1) plus ``u1`` and ``w``."""
        out = super().observe(X, t)
        Xa = np.atleast_2d(np.asarray(X, dtype=float))
        out["u1"] = Xa[:, 3].copy()
        out["w"] = Xa[:, 6].copy()
        return out
