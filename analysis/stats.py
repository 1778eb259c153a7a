"""Time-series statistics with error bars from batch means (independent consecutive segments)."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from analysis.orbit import Orbit, sample_orbit
from analysis.system import System, check_system


@dataclasses.dataclass
class Estimate:
    """A statistic with its standard error: ``value``, ``stderr``, and the per-batch values ``batches`` (nbatch,)."""

    value: float
    stderr: float
    batches: np.ndarray

    def __iter__(self):  # allows ``value, err = estimate``
        yield self.value
        yield self.stderr


def batch_means(x: np.ndarray, nbatch: int = 10, statistic=np.mean) -> Estimate:
    """``statistic`` of the series ``x`` (m,) with a standard error from ``nbatch`` consecutive batches.

    The series is cut into ``nbatch`` equal batches (the remainder at the end is dropped); the value
    is the statistic of the whole kept series and the error is ``std(batch values, ddof=1) / sqrt(nbatch)``.
    Valid when the batches are much longer than the correlation time (check: the error should not
    grow when ``nbatch`` is halved).
    """
    x = np.asarray(x, dtype=float).ravel()
    if not (isinstance(nbatch, (int, np.integer)) and nbatch >= 2):
        raise ValueError(f"nbatch must be an int >= 2, got {nbatch!r}")
    if x.size < nbatch:
        raise ValueError(f"the series has {x.size} samples, fewer than nbatch = {nbatch}; "
                         "record longer or use fewer batches")
    if not np.all(np.isfinite(x)):
        raise ValueError("the series contains non-finite values")
    L = x.size // nbatch
    xb = x[: L * nbatch].reshape(nbatch, L)
    vals = np.array([statistic(b) for b in xb])
    return Estimate(float(statistic(x[: L * nbatch])), float(vals.std(ddof=1) / math.sqrt(nbatch)), vals)


def integrated_autocorrelation_time(x: np.ndarray, dt: float = 1.0, c: float = 5.0) -> float:
    """Integrated autocorrelation time ``tau = dt (1/2 + sum_k rho_k)`` of ``x`` (Sokal's window ``M >= c tau``)."""
    x = np.asarray(x, dtype=float).ravel()
    x = x - x.mean()
    m = x.size
    f = np.fft.rfft(x, 2 * m)
    acf = np.fft.irfft(f * np.conj(f))[:m]
    if acf[0] == 0:
        return 0.5 * dt
    rho = acf / acf[0]
    tau = 0.5
    for k in range(1, m):
        tau += rho[k]
        if k >= c * tau:
            break
    return float(tau * dt)


def series_statistics(x: np.ndarray, nbatch: int = 10) -> dict[str, float]:
    """Mean and standard deviation of ``x`` with batch-means errors: ``mean, mean_err, std, std_err``."""
    m = batch_means(x, nbatch, np.mean)
    s = batch_means(x, nbatch, np.std)
    return {"mean": m.value, "mean_err": m.stderr, "std": s.value, "std_err": s.stderr}


def energy_statistics(
    system: System,
    x0: np.ndarray | None = None,
    *,
    dt: float,
    T: float,
    every: int = 10,
    transient: float = 0.0,
    nbatch: int = 10,
    key: str = "W",
    seed: int | None = 0,
    orbit: Orbit | None = None,
) -> dict[str, Any]:
    """Mean and standard deviation of the observable ``key`` (default kinetic energy ``W``) with errors.

    Samples an orbit (or uses ``orbit``) every ``every`` steps and applies :func:`series_statistics`.
    Returns ``{key}_mean, {key}_mean_err, {key}_std, {key}_std_err``, ``n`` and ``tau_int``
    (integrated autocorrelation time of the series, time units).
    """
    system = check_system(system)
    if orbit is None:
        orbit = sample_orbit(system, x0, dt=dt, T=T, every=every, transient=transient, seed=seed)
    obs = system.observe(orbit.X, orbit.t)
    if key not in obs:
        raise ValueError(f"observable {key!r} not provided by {system.name}; it has: {', '.join(obs)}")
    x = np.asarray(obs[key], dtype=float)
    st = series_statistics(x, nbatch)
    out: dict[str, Any] = {f"{key}_{k}": v for k, v in st.items()}
    out["n"] = int(x.size)
    h = float(orbit.t[1] - orbit.t[0]) if len(orbit.t) > 1 else dt * every
    out["tau_int"] = integrated_autocorrelation_time(x, h)
    return out
