"""Convergence of the twin to the exact model (stiffer constraint, smaller step, lighter rods) and of exact to hinge (r -> 0)."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from linkage.compare.common import spec, state_distance
from linkage.compare.trajectory import sample_states

#: The studies: the swept parameter, its values (coarse to fine), what stays fixed, what the runs
#: are compared with, and the order expected from the mechanics and the integrator.
#:
#: - ``solref``: loop-closure time constant tau of the twin. MuJoCo's regulariser gives the closure
#:   mode that moves the disks an effective impedance d_eff ~ 0.5-0.77 (linkage.twin.closure), so the
#:   rods' unconstrained acceleration leaks into it and the residual settles at
#:   r* = K^-1 E^-1 (I - E) a_u with K = 1/tau^2: residual and error O(tau^2).
#: - ``rod_mass``: the rods' kinetic energy O(m r^2 omega^2) is what the massless-rod exact model
#:   leaves out: error O(m).
#: - ``timestep``: engine step at a fixed solref: RK4 converges to the twin's own soft-constraint
#:   flow at order 4 (measured against the finest step: self-convergence).
#: - ``timestep_tied``: the engine step with the default pairing solref = (2 dt, 1), against exact:
#:   the successive differences fall as O(dt^2) (the tau^2 term), the error to exact levels off at
#:   the rod-mass term.
#: - ``r``: pin radius of the exact model against the hinge model (Schwarz surface): the closure
#:   surface F = -(r/3) sum cos theta + O(r^2) moves the motion by O(r).
STUDIES: dict[str, dict[str, Any]] = {
    "solref": {"parameter": "solref time constant tau", "values": (0.08, 0.04, 0.02, 0.01, 0.005),
               "fixed": {"dt": 5e-4, "rod_mass": 1e-3}, "reference": "exact", "expected": 2.0},
    "rod_mass": {"parameter": "rod mass m", "values": (0.08, 0.04, 0.02, 0.01, 0.005),
                 "fixed": {"dt": 5e-4, "solref": (1e-3, 1.0)}, "reference": "exact", "expected": 1.0},
    "timestep": {"parameter": "engine timestep (solref fixed at (0.02, 1))",
                 "values": (0.01, 0.005, 0.0025, 0.00125), "fixed": {"solref": (0.02, 1.0)},
                 "reference": "finest", "expected": 4.0},
    "timestep_tied": {"parameter": "engine timestep (default solref = (2 dt, 1))",
                      "values": (0.01, 0.005, 0.0025, 0.00125), "fixed": {}, "reference": "exact",
                      "expected": 2.0},
    "r": {"parameter": "pin radius r (exact against hinge)", "values": (0.2, 0.1, 0.05, 0.025, 0.0125),
          "fixed": {}, "reference": "hinge", "expected": 1.0},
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


def _twin_spec(name: str, value: float, fixed: dict[str, Any]) -> dict[str, Any]:
    opts = dict(fixed)
    if name == "solref":
        opts["solref"] = (value, 1.0)
    elif name == "rod_mass":
        opts["rod_mass"] = value
    elif name in ("timestep", "timestep_tied"):
        opts["dt"] = value
    opts["gap_tol"] = 0.5  # soft settings may exceed the twin's default guard; the distance says it all
    return spec("twin", r=R_TWIN, **opts)


def convergence_study(name: str, torque: str, mu: float, nu: float, x_hinge: np.ndarray, *,
                      values=None, T: float = 10.0, h: float = 0.1) -> dict[str, Any]:
    """One study of :data:`STUDIES` from the common point ``x_hinge`` over the horizon ``T``.

    The error of a run is the largest distance in (theta, theta_dot) to its reference over the
    samples in the second half of the horizon, T/2 <= t <= T (``error_sup``: over all of it). The
    late window leaves out the twin's start-up transient: a lifted state carries no closure
    stretch, while the slow closure mode's steady stretch is r* = O(tau^2) (linkage.twin.closure);
    the mode rings down from it at the rate d_eff / tau, a velocity kick of O(tau) that decays with
    the closure, against the lasting O(tau^2) deviation.
    Returns ``values``, ``error`` (k,), ``error_sup`` (k,), ``successive`` (k-1,) (largest late
    distance between neighbouring runs), the fits :func:`observed_order` of ``error`` (``fit``; for
    ``timestep_tied`` of ``successive``, the error levelling off at the rod-mass term) and the
    ``expected`` order.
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
            runs.append(sample_states(_twin_spec(name, v, st["fixed"]), torque, mu, nu, x_hinge, T=T, h=h))
        if st["reference"] == "finest":
            ref = sample_states(_twin_spec(name, vals[-1] / 2.0, st["fixed"]), torque, mu, nu, x_hinge,
                                T=T, h=h)
        else:
            ref = sample_states(spec("exact", r=R_TWIN), torque, mu, nu, x_hinge, T=T, h=h)
    late = np.arange(runs[0].shape[0]) * h >= T / 2.0 - 1e-9
    err = np.array([state_distance(X, ref)[late].max() for X in runs])
    err_sup = np.array([state_distance(X, ref).max() for X in runs])
    succ = np.array([state_distance(a, b)[late].max() for a, b in itertools.pairwise(runs)])
    if name == "timestep_tied":
        fit = observed_order(vals[:-1], succ)
    else:
        fit = observed_order(vals, err)
    reference = {"exact": f"exact r={R_TWIN:g}", "hinge": "hinge",
                 "finest": f"twin at timestep {vals[-1] / 2:g}"}[st["reference"]]
    return {"study": name, "parameter": st["parameter"], "values": np.array(vals), "error": err,
            "error_sup": err_sup, "successive": succ, "fit": fit, "expected": st["expected"], "reference": reference,
            "fixed": {k: (list(v) if isinstance(v, tuple) else v) for k, v in st["fixed"].items()},
            "T": float(T), "h": float(h)}
