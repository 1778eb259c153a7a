"""Trajectory agreement: twin, exact and hinge from the same point; distance in (theta, theta_dot) against time."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from linkage.compare.common import disk_part, label, make_model, spec, start_state, state_distance

#: RK4 step of the reduced models in trajectory comparisons (time units): its error over 10 time
#: units is ~1e-12, far below every difference measured here.
DT_TRAJ = 0.01
#: Tolerances of "time to reach a tolerance" (distance in (theta, theta_dot), radians and rad/time).
TOLERANCES = (1e-3, 1e-2, 1e-1)


def sample_states(s: dict[str, Any], torque: str, mu: float, nu: float, x_hinge: np.ndarray, *,
                  T: float, h: float) -> np.ndarray:
    """Disk states (m + 1, 6) of model ``s`` at times 0, h, ..., m h (m = round(T / h)) from the common point.

    Exact and twin start at ``x_hinge`` placed on their closure surface (the same point for both);
    hinge and potential at ``x_hinge`` itself. The reduced models step with RK4 at ``DT_TRAJ``,
    the twin with its own engine timestep (``h`` must be a multiple of it).
    """
    if not (math.isfinite(T) and T > 0 and math.isfinite(h) and 0 < h <= T):
        raise ValueError(f"T and h must be finite with 0 < h <= T (time units), got T={T!r}, h={h!r}")
    system = make_model(s, torque, mu, nu)
    x0 = start_state(s, system, x_hinge)
    m = round(T / h)
    if s["model"] == "twin":
        X = system.trajectory(x0, 0.0, h, m, 1)
    else:
        every = round(h / DT_TRAJ)
        if every < 1 or abs(every * DT_TRAJ - h) > 1e-9 * h:
            raise ValueError(f"h = {h!r} must be a multiple of the reduced models' step {DT_TRAJ}")
        X = system.trajectory(x0, 0.0, DT_TRAJ, m, every)
    return disk_part(np.concatenate([np.asarray(x0, dtype=float)[None, :], X], axis=0))


def time_to_tolerance(t: np.ndarray, d: np.ndarray, tol: float) -> float | None:
    """The first time (time units) at which the distance ``d`` (m,) at times ``t`` (m,) reaches ``tol``.

    Linear interpolation in log d between the samples around the crossing; ``0.0`` if it starts at or
    above ``tol``; ``None`` if it never reaches it within the record.
    """
    t = np.asarray(t, dtype=float)
    d = np.asarray(d, dtype=float)
    if t.shape != d.shape or t.ndim != 1 or t.size == 0:
        raise ValueError(f"t and d must be 1-D arrays of the same length, got {t.shape}, {d.shape}")
    if not (math.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a positive finite distance, got {tol!r}")
    above = np.flatnonzero(d >= tol)
    if above.size == 0:
        return None
    i = int(above[0])
    if i == 0:
        return float(t[0])
    d0, d1 = max(d[i - 1], 1e-300), d[i]
    f = (math.log(tol) - math.log(d0)) / (math.log(d1) - math.log(d0)) if d1 > d0 else 1.0
    return float(t[i - 1] + min(max(f, 0.0), 1.0) * (t[i] - t[i - 1]))


def divergence(torque: str, mu: float, nu: float, x_hinge: np.ndarray, *, r_values=(0.1,),
               T: float = 200.0, h: float = 0.1, tolerances=TOLERANCES,
               twin_options: dict[str, Any] | None = None) -> dict[str, Any]:
    """Twin, massive, exact and hinge from the same point: distances against time and times to tolerances.

    For each r in ``r_values``: the twin (default geometry but for r; options ``twin_options``),
    ``massive`` (the twin's rods) and ``exact`` (massless rods) at that r start at the same point of
    their closure surface, the hinge at the common point ``x_hinge`` (its distance to the others at
    t = 0 is O(r)). Returns ``t`` (m + 1,), ``distance`` {pair: (m + 1,)} for the pairs
    ``"twin r=.. vs massive r=.."`` (the engine's error), ``"massive r=.. vs exact r=.."`` (the rods'
    inertia), ``"twin r=.. vs exact r=.."``, ``"twin r=.. vs hinge"``, ``"exact r=.. vs hinge"`` (the
    pin radius), ``time_to_tol`` {pair: {str(tol): time or None}} and ``models``.
    """
    opts = dict(twin_options or {})
    t = np.arange(round(T / h) + 1) * h
    hinge = sample_states(spec("hinge"), torque, mu, nu, x_hinge, T=T, h=h)
    dist: dict[str, np.ndarray] = {}
    for r in r_values:
        tw_s = spec("twin", r=r, **opts)
        ms_s = spec("massive", r=r, rod_mass=opts.get("rod_mass"))
        ex_s = spec("exact", r=r)
        tw = sample_states(tw_s, torque, mu, nu, x_hinge, T=T, h=h)
        ms = sample_states(ms_s, torque, mu, nu, x_hinge, T=T, h=h)
        ex = sample_states(ex_s, torque, mu, nu, x_hinge, T=T, h=h)
        dist[f"{label(tw_s)} vs {label(ms_s)}"] = state_distance(tw, ms)
        dist[f"{label(ms_s)} vs {label(ex_s)}"] = state_distance(ms, ex)
        dist[f"{label(tw_s)} vs {label(ex_s)}"] = state_distance(tw, ex)
        dist[f"{label(tw_s)} vs hinge"] = state_distance(tw, hinge)
        dist[f"{label(ex_s)} vs hinge"] = state_distance(ex, hinge)
    ttol = {k: {f"{tol:g}": time_to_tolerance(t, d, tol) for tol in tolerances} for k, d in dist.items()}
    return {"t": t, "distance": dist, "time_to_tol": ttol, "tolerances": [float(x) for x in tolerances],
            "T": float(T), "h": float(h), "r_values": [float(r) for r in r_values]}
