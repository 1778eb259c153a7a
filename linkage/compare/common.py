"""Shared pieces of the comparison: model specifications, common initial points, state distances."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from linkage import catalog, geometry

#: The models compared: the MuJoCo twin, the massive-rod model (the twin's exact counterpart: the same
#: rods, r and R), the exact reduced model at the same (r, R) (massless rods), the hinge model (the
#: r -> 0 limit on the Schwarz surface) and the potential model (21) (a soft coupling).
MODELS = ("twin", "massive", "exact", "hinge", "potential")
#: The models with a pin radius r (the others are the r -> 0 limit).
R_MODELS = ("twin", "massive", "exact")
#: Options of a twin specification passed on to ``make_twin`` (besides r).
TWIN_OPTIONS = ("rod_mass", "dt", "solref", "solimp", "gap_tol", "full_state", "regularizer")
#: Option of a twin specification that is not the engine's: ``"stretched_lift": True`` starts the
#: 12-D twin (``full_state``) with its closure at the steady stretch (linkage.twin.stretched_lift).
START_OPTIONS = ("stretched_lift",)
#: The paper's parameter sets of the statistics (Figs. 4-10): (torque, mu) at nu = 1.5.
PAPER_CASES = catalog.PAPER_CASES
PAPER_NU = catalog.PAPER_NU
#: Step of the reduced models (RK4, time units) and of every statistic's sampling.
DT_REDUCED = 0.02


def check_case(torque: str, mu: float, nu: float) -> tuple[str, float, float]:
    """Validate the torque law and its gains; return them (mu, nu as floats)."""
    if torque not in catalog.DRIVING_LAWS:
        raise ValueError(f"torque must be 'energy' (law (15)) or 'self' (law (18)) for the comparison, "
                         f"got {torque!r}")
    out = []
    for name, v in (("mu", mu), ("nu", nu)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
                or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be a positive finite number (the paper uses mu in 0.06..0.75, "
                             f"nu = 1.5), got {v!r}")
        out.append(float(v))
    return torque, out[0], out[1]


def spec(model: str, **opts: Any) -> dict[str, Any]:
    """A model specification ``{"model": name, ...}``: ``r`` for exact and twin, twin options."""
    if model not in MODELS:
        raise ValueError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    s: dict[str, Any] = {"model": model}
    if model in R_MODELS:
        s["r"] = float(opts.pop("r", 0.1))
    if model == "massive" and opts.get("rod_mass") is not None:
        s["rod_mass"] = float(opts.pop("rod_mass"))
    if model == "twin":
        if opts.pop("stretched_lift", None):
            s["stretched_lift"] = True
            s["full_state"] = True
        for k in TWIN_OPTIONS:
            if k in opts and opts[k] is not None:
                v = opts.pop(k)
                s[k] = [float(x) for x in v] if k in ("solref", "solimp") else v
    opts = {k: v for k, v in opts.items() if v is not None}
    if opts:
        raise TypeError(f"{model}: unknown option(s) {', '.join(sorted(opts))}")
    return s


def label(s: dict[str, Any]) -> str:
    """Short name of a model specification, e.g. ``"twin r=0.1"``, ``"massive r=0.1"``, ``"hinge"``."""
    name = s["model"]
    if name in R_MODELS:
        name += f" r={s['r']:g}"
    extra = [f"{k}={s[k]}" for k in TWIN_OPTIONS if k in s and k != "full_state"]
    return name + (" (" + ", ".join(extra) + ")" if extra else "")


def make_model(s: dict[str, Any], torque: str, mu: float, nu: float):
    """Build the system of specification ``s`` at the torque law and gains (an analysis.System)."""
    from linkage.registry import make_system

    name = s["model"]
    kw: dict[str, Any] = {"torque": torque, "mu": mu, "nu": nu}
    if name in R_MODELS:
        kw.update(r=s["r"], R=1.0)
    if name == "massive" and "rod_mass" in s:
        kw["rod_mass"] = s["rod_mass"]
    if name == "twin":
        kw.update({k: s[k] for k in TWIN_OPTIONS if k in s})
    return make_system(name, **kw)


def wrap(a: np.ndarray) -> np.ndarray:
    """Angles (radians) wrapped to [-pi, pi)."""
    return np.remainder(np.asarray(a, dtype=float) + math.pi, 2.0 * math.pi) - math.pi


def state_distance(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Euclidean distance (m,) in (theta, theta_dot) between disk states A, B (m, 6) (angle differences mod 2 pi)."""
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.atleast_2d(np.asarray(B, dtype=float))
    if A.shape != B.shape or A.shape[-1] != 6:
        raise ValueError(f"A and B must be disk states of the same shape (m, 6), got {A.shape}, {B.shape}")
    d = A - B
    d[:, :3] = wrap(d[:, :3])
    return np.linalg.norm(d, axis=1)


def attractor_point(torque: str, mu: float, nu: float, *, seed: int = 0, transient: float = 300.0
                    ) -> np.ndarray:
    """A state (6,) of the hinge model on its attractor: ``initial_state(seed)`` after ``transient`` time units."""
    from linkage.registry import make_system

    h = make_system("hinge", torque=torque, mu=mu, nu=nu)
    n = round(transient / DT_REDUCED)
    x = h.initial_state(seed)
    return h.advance(x, 0.0, DT_REDUCED, n) if n else x


def place_state(x: np.ndarray, r: float, R: float = 1.0) -> np.ndarray:
    """The disk state (6,) on the closure surface F(theta; r, R) = 0 nearest the state x (6,).

    Angles by :func:`linkage.geometry.place` (Newton along grad F), angular velocity by
    :func:`linkage.geometry.project_velocity`. Used to start exact and twin at the hinge's point
    (they then start at the same point; the hinge is O(r) away).
    """
    x = np.asarray(x, dtype=float)
    th = geometry.place(x[:3], r, R).theta
    return np.concatenate([th, geometry.project_velocity(th, x[3:], r, R)])


def start_state(s: dict[str, Any], system, x_hinge: np.ndarray) -> np.ndarray:
    """The initial state of model ``s`` (its ``system``) at the common point ``x_hinge`` (6,)."""
    if s["model"] in ("hinge", "potential"):
        return np.array(x_hinge, dtype=float)
    x = place_state(x_hinge, s["r"])
    if s["model"] == "massive":
        return system.project(x)   # the same closure F as exact: a no-op to round-off
    if s["model"] == "twin" and s.get("stretched_lift"):
        from linkage.twin import stretched_lift

        return stretched_lift(system, x)
    if s["model"] == "twin" and s.get("full_state"):
        return system.lift(x)
    return x


def disk_part(X: np.ndarray) -> np.ndarray:
    """The disk state (m, 6) of states X (m, 6) or twin full states X (m, 12)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    if X.shape[1] == 6:
        return X
    if X.shape[1] == 12:
        return np.concatenate([X[:, :3], X[:, 6:9]], axis=1)
    raise ValueError(f"states must have 6 or 12 columns, got {X.shape[1]}")
