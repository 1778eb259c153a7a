"""Convergence of the twin to the exact model (stiffer constraint, smaller step, lighter rods) and of exact to hinge (r -> 0)."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from linkage.compare.common import spec, state_distance
from linkage.compare.trajectory import sample_states

#: The studies: the swept parameter, its values (coarse to fine), what stays fixed, what the runs
#: are compared with, the error component it isolates, and the order expected from the mechanics
#: and the integrator. Against ``massive`` (the twin's exact counterpart, the same rods) the rods'
#: inertia is no longer part of the error, so what is left is the engine's own (docs/compare.md):
#:
#: - ``solref``: closure time constant tau with MuJoCo's regulariser, against massive. The
#:   regulariser gives the closure mode that moves the disks an impedance d_eff ~ 0.5-0.77 instead
#:   of solimp's 0.9999 (linkage.twin.closure), so the rods' unconstrained acceleration leaks into
#:   it: steady stretch r* = K^-1 E^-1 (I - E) a_u with K = 1/tau^2, error O(tau^2) (the leak).
#: - ``solref_calibrated``: the same with the calibrated regulariser (every mode at 0.9999): what is
#:   left is the closure's compliance, O(tau^2) with a prefactor ~(1 - 0.9999) / (1 - d_eff) smaller.
#: - ``timestep``: engine step at a fixed solref: RK4 converges to the twin's own soft-constraint
#:   flow at order 4 (against the finest step: self-convergence; the integration error).
#: - ``timestep_tied`` / ``timestep_tied_calibrated``: the engine step with the default pairing
#:   solref = (2 dt, 1), against massive: the leak (compliance) at tau = 2 dt, O(dt^2).
#: - ``rod_mass``: twin against the massless-rod ``exact``: the rods' kinetic energy O(m r^2 w^2)
#:   that exact leaves out, error O(m) (the rods' inertia, not the engine).
#: - ``r``: pin radius of the exact model against the hinge model (Schwarz surface): the closure
#:   surface F = -(r/3) sum cos theta + O(r^2) moves the motion by O(r).
#:
#: ``metric``: ``"theta"`` is max |d theta| over the whole horizon, the twin started with its
#: closure at the steady stretch (no start-up transient); ``"state_late"`` the largest distance in
#: (theta, theta_dot) over T/2 <= t <= T from the plain start (the late window leaves out the ring-down).
_TAUS = (0.08, 0.04, 0.02, 0.01, 0.005, 0.0025, 0.00125)
_TIED = (0.01, 0.005, 0.0025, 0.00125, 0.000625, 0.0003125)
STUDIES: dict[str, dict[str, Any]] = {
    "solref": {"parameter": "solref time constant tau (MuJoCo's regulariser)", "values": _TAUS,
               "fixed": {"dt": 1e-4}, "reference": "massive", "expected": 2.0, "metric": "theta",
               "component": "regulariser leak (plus compliance)"},
    "solref_calibrated": {"parameter": "solref time constant tau (calibrated regulariser)", "values": _TAUS,
                          "fixed": {"dt": 1e-4, "regularizer": "calibrated"}, "reference": "massive",
                          "expected": 2.0, "metric": "theta", "component": "closure compliance"},
    "timestep": {"parameter": "engine timestep (solref fixed at (0.02, 1))",
                 "values": (0.01, 0.005, 0.0025, 0.00125), "fixed": {"solref": (0.02, 1.0)},
                 "reference": "finest", "expected": 4.0, "metric": "state_late", "component": "integration"},
    "timestep_tied": {"parameter": "engine timestep (default solref = (2 dt, 1))", "values": _TIED,
                      "fixed": {}, "reference": "massive", "expected": 2.0, "metric": "theta",
                      "component": "regulariser leak at tau = 2 dt"},
    "timestep_tied_calibrated": {"parameter": "engine timestep (solref = (2 dt, 1), calibrated)",
                                 "values": _TIED, "fixed": {"regularizer": "calibrated"},
                                 "reference": "massive", "expected": 2.0, "metric": "theta",
                                 "component": "compliance and stepping at tau = 2 dt"},
    "rod_mass": {"parameter": "rod mass m (twin against massless-rod exact)",
                 "values": (0.08, 0.04, 0.02, 0.01, 0.005), "fixed": {"dt": 5e-4, "solref": (1e-3, 1.0)},
                 "reference": "exact", "expected": 1.0, "metric": "state_late", "component": "rods' inertia"},
    "r": {"parameter": "pin radius r (exact against hinge)", "values": (0.2, 0.1, 0.05, 0.025, 0.0125),
          "fixed": {}, "reference": "hinge", "expected": 1.0, "metric": "state_late",
          "component": "pin radius"},
}
#: The r of the twin and exact runs of the twin studies.
R_TWIN = 0.1


def observed_order(values, errors) -> dict[str, Any]:
    """Observed convergence order of ``errors`` against ``values`` (both (k,), positive).

    ``order``: slope of the least-squares line through (log value, log error); ``pairwise`` (k-1,):
    log(e_i / e_{i+1}) / log(v_i / v_{i+1}) of neighbours; ``prefactor`` C of e = C v^order.
    """
    v = np.asarray(values, dtype=float)
    e = np.asarray(errors, dtype=float)
    if v.shape != e.shape or v.ndim != 1 or v.size < 2:
        raise ValueError(f"values and errors must be 1-D of the same length >= 2, got {v.shape}, {e.shape}")
    if not (np.all(v > 0) and np.all(e > 0) and np.all(np.isfinite(v)) and np.all(np.isfinite(e))):
        raise ValueError("values and errors must be positive and finite for a log-log fit")
    p, c = np.polyfit(np.log(v), np.log(e), 1)
    pair = np.log(e[:-1] / e[1:]) / np.log(v[:-1] / v[1:])
    return {"order": float(p), "prefactor": float(math.exp(c)), "pairwise": pair}


def _twin_spec(name: str, value: float, st: dict[str, Any]) -> dict[str, Any]:
    opts = dict(st["fixed"])
    if name.startswith("solref"):
        opts["solref"] = (value, 1.0)
    elif name == "rod_mass":
        opts["rod_mass"] = value
    elif name.startswith("timestep"):
        opts["dt"] = value
    opts["gap_tol"] = 0.5  # soft settings may exceed the twin's default guard; the distance says it all
    if st["metric"] == "theta":
        opts["stretched_lift"] = True
    return spec("twin", r=R_TWIN, **opts)


def _theta_distance(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """max_k |d theta_k| (m,) between disk states A, B (m, 6) (radians, wrapped)."""
    d = np.asarray(A, dtype=float)[:, :3] - np.asarray(B, dtype=float)[:, :3]
    return np.abs(np.remainder(d + math.pi, 2.0 * math.pi) - math.pi).max(axis=1)


def convergence_study(name: str, torque: str, mu: float, nu: float, x_hinge: np.ndarray, *,
                      values=None, T: float = 10.0, h: float = 0.1) -> dict[str, Any]:
    """One study of :data:`STUDIES` from the common point ``x_hinge`` over the horizon ``T``.

    The error of a run is the study's ``metric``. ``"theta"`` (the studies against ``massive``):
    max |d theta| (radians) over 0 <= t <= T, the twin started with its closure at the steady
    stretch. ``"state_late"``: the largest distance in (theta, theta_dot) over the samples of the
    second half of the horizon, T/2 <= t <= T, from the plain lift: a lifted state carries no
    closure stretch, while the slow closure mode's steady stretch is r* = O(tau^2)
    (linkage.twin.closure); the mode rings down from it at the rate d_eff / tau, a velocity kick of
    O(tau) that decays with the closure, against the lasting O(tau^2) deviation.
    Returns ``values``, ``error`` (k,) (the metric's), ``error_theta``, ``error_late``,
    ``error_sup`` (k,) (every metric; sup: the state distance over all of the horizon),
    ``successive`` (k-1,) (largest late distance between neighbouring runs), the fit
    :func:`observed_order` of ``error`` (``fit``), the ``expected`` order and the ``component``.
    """
    if name not in STUDIES:
        raise ValueError(f"unknown convergence study {name!r}; choose one of {', '.join(STUDIES)}")
    st = STUDIES[name]
    vals = tuple(float(v) for v in (st["values"] if values is None else values))
    if len(vals) < 2 or any(not (math.isfinite(v) and v > 0) for v in vals):
        raise ValueError(f"values of study {name!r} must be >= 2 positive numbers, got {values!r}")
    runs = []
    if name == "r":
        ref = sample_states(spec("hinge"), torque, mu, nu, x_hinge, T=T, h=h)
        for r in vals:
            runs.append(sample_states(spec("exact", r=r), torque, mu, nu, x_hinge, T=T, h=h))
    else:
        for v in vals:
            runs.append(sample_states(_twin_spec(name, v, st), torque, mu, nu, x_hinge, T=T, h=h))
        if st["reference"] == "finest":
            ref = sample_states(_twin_spec(name, vals[-1] / 2.0, st), torque, mu, nu, x_hinge, T=T, h=h)
        else:
            ref = sample_states(spec(st["reference"], r=R_TWIN), torque, mu, nu, x_hinge, T=T, h=h)
    late = np.arange(runs[0].shape[0]) * h >= T / 2.0 - 1e-9
    err_late = np.array([state_distance(X, ref)[late].max() for X in runs])
    err_sup = np.array([state_distance(X, ref).max() for X in runs])
    err_theta = np.array([_theta_distance(X, ref).max() for X in runs])
    err = err_theta if st["metric"] == "theta" else err_late
    succ = np.array([state_distance(a, b)[late].max() for a, b in itertools.pairwise(runs)])
    fit = observed_order(vals, err)
    reference = {"exact": f"exact r={R_TWIN:g}", "massive": f"massive r={R_TWIN:g}", "hinge": "hinge",
                 "finest": f"twin at timestep {vals[-1] / 2:g}"}[st["reference"]]
    return {"study": name, "parameter": st["parameter"], "values": np.array(vals), "error": err,
            "error_sup": err_sup, "error_late": err_late, "error_theta": err_theta, "successive": succ,
            "fit": fit, "expected": st["expected"], "reference": reference, "metric": st["metric"],
            "component": st["component"],
            "fixed": {k: (list(v) if isinstance(v, tuple) else v) for k, v in st["fixed"].items()},
            "T": float(T), "h": float(h)}
