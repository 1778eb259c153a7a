"""Is a device's motion an attractor or a slow decay? Its kinetic energy over two long windows after the settle.

A device with bearing friction or damping near the law's limits can look chaotic and hyperbolic
over a short measured run while its energy drains away: with Coulomb friction f >= the law's peak
torque on every axle, the power sum_k |w_k| (mu |w_k| - nu |w_k|^3 - f) is negative at every
speed, so the disks must stop, but from the attractor's energy that takes a hundred time units or
more, longer than the run. This check runs the device on (the engine alone, no tangent map:
about a tenth of a measurement's cost) over two consecutive windows of :data:`WINDOW` time units
after the same settle as :func:`linkage.robustness.measure.measure`, and calls it *decaying* when
the second window's mean energy is below two thirds of the first's with the straight line through
the ten batch means falling by more than :data:`DECAY_SIGMAS` standard errors, or when the second
window is at rest. (W of a stationary device varies by tens of per cent between windows of 100
time units: its slow excursions.) Such a device gets the fate ``"decays"`` (its
measured fate is kept as ``measured_fate``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from linkage.robustness.measure import W_REST_FRACTION, Settings, start
from linkage.robustness.tolerances import Case
from linkage.twin.imperfections import Imperfections

#: Length of each of the two windows (time units): several correlation times of W (about 10).
WINDOW = 100.0
#: Batches per window (each batch mean one point of the trend fit).
BLOCKS = 5
#: A decay: the second window's mean W below this fraction of the first's (a third lost; a
#: stationary device's window means differ by tens of per cent, docs/robustness.md) ...
DECAY_RATIO = 2.0 / 3.0
#: ... with the straight line through the batch means falling by this many standard errors; or
#: the second window at rest (below linkage.robustness.measure.W_REST_FRACTION of mu / nu).
DECAY_SIGMAS = 3.0
#: The measured fates this check can overturn (a regular or resting device is lost anyway).
CHECKED = ("hyperbolic", "chaotic, not hyperbolic")
#: The identity of the checks' store: what was run (the verdict, :func:`decaying`, is applied
#: when a record is read, so its thresholds can change without rerunning the checks).
IDENTITY = {"window": WINDOW, "blocks": BLOCKS, "version": 3}


def trend(means: np.ndarray, spacing: float) -> tuple[float, float]:
    """(slope, its standard error) of a straight line through ``means`` (m,) at times ``spacing * k``."""
    y = np.asarray(means, dtype=float)
    t = spacing * np.arange(y.size)
    tc = t - t.mean()
    slope = float(tc @ (y - y.mean()) / (tc @ tc))
    resid = y - y.mean() - slope * tc
    se = float(np.sqrt(resid @ resid / (y.size - 2) / (tc @ tc)))
    return slope, se


def decaying(st: dict[str, Any], rest_level: float = 0.0) -> bool:
    """Whether the check ``st`` (W1, W2, slope, slope_err) shows a decay: see :data:`DECAY_RATIO`, :data:`DECAY_SIGMAS`.

    ``rest_level``: the energy below which a device is at rest (W_REST_FRACTION mu / nu).
    """
    if st["W2"] < rest_level < st["W1"]:
        return True
    return bool(st["W2"] < DECAY_RATIO * st["W1"] and st["slope"] < 0
                and -st["slope"] > DECAY_SIGMAS * st["slope_err"])


def stationarity(case: Case, imperfections: Imperfections | None, settings: Settings, seed: int) -> dict[str, Any]:
    """W's mean and standard error over two windows after the settle, and whether it decays.

    The same start as :func:`linkage.robustness.measure.measure` (the ideal twin's attractor after
    ``settings.transient``, then ``settings.settle`` of the device). Returns ``{"W1", "W1_err",
    "W2", "W2_err", "window", "W_mean", "slope", "slope_err", "span", "decaying"}`` (energies in the
    model's units, the slope per time unit), or ``{"error": ...}``
    when the engine fails.
    """
    from analysis.stats import batch_means
    from linkage.twin import TwinInstabilityError

    s = settings
    imp = imperfections if imperfections is not None else Imperfections()
    try:
        sys_, x = start(case, imp, s, seed)
        every = max(1, round(0.1 / s.dt))  # a sample every 0.1 time units
        n = round(WINDOW / (every * s.dt))
        W = np.empty(2 * n)
        for k in range(2 * n):
            x = sys_.advance(x, 0.0, s.dt, every)
            W[k] = float(sys_.observe(x[None])["W"][0])
    except (TwinInstabilityError, ValueError, FloatingPointError) as exc:
        return {"error": f"{type(exc).__name__}: {str(exc).splitlines()[0][:300]}"}
    a, b = batch_means(W[:n], BLOCKS, np.mean), batch_means(W[n:], BLOCKS, np.mean)
    means = W.reshape(2 * BLOCKS, -1).mean(axis=1)
    slope, se = trend(means, 2 * WINDOW / means.size)
    st = {"W1": float(a.value), "W1_err": float(a.stderr), "W2": float(b.value), "W2_err": float(b.stderr),
          "window": WINDOW, "W_mean": float(W.mean()), "slope": slope, "slope_err": se,
          "span": 2 * WINDOW * (1 - 1 / means.size)}
    st["decaying"] = decaying(st, W_REST_FRACTION * case.mu / case.nu)
    return st


def check(recs: dict[str, dict[str, Any]], tasks: dict[str, tuple[Any, tuple]], identity: dict[str, Any], *,
          store: Any = None, desc: str = "stationarity", **run: Any) -> dict[str, dict[str, Any]]:
    """``recs`` with the check run on each device whose measured fate is in :data:`CHECKED`.

    ``tasks``: key -> (task function, args) of the check, keyed as ``recs``; ``identity``: the
    measurement's store identity (the checks are kept beside it, in their own store, resumable
    like the devices); ``run``: ``inline``, ``scheduler``, ``workers``, ``progress`` of
    :func:`linkage.robustness.runner.run_devices`.
    """
    from linkage.robustness.runner import DeviceStore, run_devices

    todo = [(k, *tasks[k]) for k, r in recs.items() if k in tasks and r.get("fate") in CHECKED]
    if not todo:
        return recs
    st = run_devices(todo, DeviceStore(store, {"kind": "stationarity", "of": identity, **IDENTITY}), desc=desc,
                     **run)
    return {k: apply(r, st.get(k)) for k, r in recs.items()}


def apply(rec: dict[str, Any], st: dict[str, Any] | None) -> dict[str, Any]:
    """``rec`` with its stationarity check ``st`` attached and, if it decays, the fate ``"decays"``."""
    if st is None:
        return rec
    st = {k: v for k, v in st.items() if k != "fate"}
    if "W1" in st:  # the verdict of today's thresholds (a check that failed to run decides nothing)
        c = rec.get("case") or {}
        level = W_REST_FRACTION * c["mu"] / c["nu"] if c.get("mu") and c.get("nu") else 0.0
        st["decaying"] = decaying(st, level)
    out = {**rec, "stationarity": st}
    if st.get("decaying"):
        out["measured_fate"] = rec["fate"]
        out["fate"] = "decays"
    return out


# ------------------------------------------------------------------ the tasks (dicts in, dicts out)


def sample_task(case: dict[str, Any], tol: dict[str, float], settings: dict[str, Any], seed: int,
                index: int) -> dict[str, Any]:
    """The check of Monte Carlo device ``index`` (the same draw and start as its measurement)."""
    from linkage.robustness.montecarlo import device_seeds
    from linkage.robustness.tolerances import Tolerances
    from linkage.sweep.tasks import quiet_engine

    c = Case(**case)
    rng, run_seed = device_seeds(seed, index)
    imp = Tolerances(**tol).draw(c, rng)
    quiet_engine()
    return {**stationarity(c, imp, Settings(**settings), run_seed), "fate": "checked"}


def family_task(case: dict[str, Any], family: str, level: float, settings: dict[str, Any],
                seed: int) -> dict[str, Any]:
    """The check of the one-at-a-time device of ``family`` at ``level``."""
    from linkage.robustness.tolerances import family_imperfections
    from linkage.sweep.tasks import quiet_engine

    c = Case(**case)
    imp = family_imperfections(family, level, c) if level > 0 else None
    quiet_engine()
    return {**stationarity(c, imp, Settings(**settings), seed), "fate": "checked"}
