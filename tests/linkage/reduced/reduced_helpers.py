"""Helpers shared by the tests of linkage.reduced (imported by name: the test folder is on sys.path)."""

from __future__ import annotations

import numpy as np

#: (name, keywords) of every reduced system and torque law the tests run.
ALL = [
    ("geodesic", {}),
    ("hinge", {"torque": "self"}),
    ("hinge", {"torque": "energy"}),
    ("exact", {"torque": "self", "r": 0.1}),
    ("potential", {}),
    ("circuit", {}),
    ("circuit-averaged", {}),
]
IDS = [f"{n}-{kw.get('torque', '')}".rstrip("-") for n, kw in ALL]


def wrap(d):
    """Differences of states with the angle components taken modulo 2 pi into [-pi, pi)."""
    d = np.array(d, dtype=float)
    d[..., :3] = (d[..., :3] + np.pi) % (2 * np.pi) - np.pi
    return d


def lively_state(s, seed=3):
    """A state off the special sets: after a short transient, with speeds ~0.3 (on the constraint)."""
    x = s.advance(s.initial_state(seed), 0.0, s.default_dt, 200)
    if s.name != "geodesic":
        x[3:6] *= 0.3 / max(np.linalg.norm(x[3:6]), 1e-12)
    return s.project(x) if s.constrained else x
