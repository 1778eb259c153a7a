"""Sampling a reference orbit of any System: transient, sampling interval, progress, interruption."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from analysis.system import System, check_step, check_system, settle


@dataclasses.dataclass
class Orbit:
    """A sampled orbit.

    Attributes
    ----------
    t : (m,) array of times.
    X : (m, n) array of states.
    complete : False if the run was interrupted (KeyboardInterrupt) before the requested end;
        the samples up to the interruption are kept.
    """

    t: np.ndarray
    X: np.ndarray
    complete: bool = True

    def __len__(self) -> int:
        return len(self.t)


def sample_orbit(
    system: System,
    x0: np.ndarray | None = None,
    *,
    dt: float,
    T: float,
    every: int = 1,
    transient: float = 0.0,
    t0: float = 0.0,
    seed: int | None = 0,
    progress: Callable[[int, int], None] | None = None,
) -> Orbit:
    """Integrate ``system`` for ``transient + T`` time units with step ``dt``; sample every ``every`` steps.

    Parameters
    ----------
    x0 : (n,) initial state; ``None`` uses ``system.initial_state(seed)``.
    dt : step (time units). T : recorded duration after the transient (time units).
    every : steps between samples. transient : time discarded before recording.
    progress : optional callback ``progress(done_samples, total_samples)``.

    Returns an :class:`Orbit` with ``floor(T / (dt * every)) + 1`` samples (the first at the end of
    the transient). Ctrl-C stops early and returns what was finished, with ``complete=False``.
    """
    system = check_system(system)
    check_step(dt, every)
    if not (math.isfinite(T) and T >= 0) or not (math.isfinite(transient) and transient >= 0):
        raise ValueError(f"T and transient must be finite and >= 0, got T={T!r}, transient={transient!r}")
    x, t, n_tr = settle(system, x0, seed, t0, transient, dt)
    m = int(T / (dt * every) + 1e-9) + 1
    ts = np.empty(m)
    X = np.empty((m, system.dim))
    ts[0], X[0] = t, x
    k = 1
    complete = True
    fast = getattr(system, "trajectory", None)
    try:
        while k < m:
            if fast is not None:
                c = min(m - k, 20000)
                X[k : k + c] = fast(x, t, dt, c, every)
                x = X[k + c - 1].copy()
            else:
                c = 1
                x = system.advance(x, t, dt, every)
                X[k] = x
            ts[k : k + c] = t0 + (n_tr + np.arange(k, k + c) * every) * dt
            k += c
            t = ts[k - 1]
            if progress is not None and (fast is not None or k % 1000 == 0 or k == m):
                progress(k, m)
    except KeyboardInterrupt:
        complete = False
    return Orbit(ts[:k], X[:k], complete)
