"""The largest Lyapunov exponent from the divergence of nearby runs (no tangent map needed).

Benettin's method with a finite perturbation: a reference run and a copy displaced by ``d0`` (in
the coordinates ``theta, u, w`` of (27), Euclidean) are advanced together over an interval; the
log of the growth of their distance is recorded and the copy is put back at distance ``d0`` along
the grown separation. Both runs restart at every interval, so they are treated identically.
``chains`` independent pairs run side by side (parallel processes for ngspice). The error bar is
the batch-means standard error of the per-interval growth rates.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math
import os
import time

import numpy as np

from analysis.stats import batch_means
from analysis.system import check_state


@dataclasses.dataclass
class DivergenceResult:
    """The largest exponent ``lam`` (1/tau) with its standard error ``stderr``.

    ``log_growth`` (chains, n) the log distance ratios per interval, ``interval`` (tau), ``d0``,
    ``T`` (tau per chain, after the transient), ``wall_s``.
    """

    lam: float
    stderr: float
    log_growth: np.ndarray
    interval: float
    d0: float
    T: float
    wall_s: float

    def as_dict(self) -> dict[str, float]:
        """The JSON summary."""
        return {"lambda1": self.lam, "lambda1_err": self.stderr, "interval": self.interval, "d0": self.d0,
                "T": self.T, "chains": int(self.log_growth.shape[0]), "wall_s": self.wall_s}


def largest_exponent(system, x0=None, *, T: float = 1000.0, interval: float = 5.0, d0: float = 1e-4,
                     transient: float = 20.0, chains: int = 1, seed: int | None = 0, dt: float | None = None,
                     coords: slice = slice(0, 7), nbatch: int = 10, workers: int | None = None,
                     progress=None) -> DivergenceResult:
    """lambda_1 of ``system`` from nearby runs (any system with ``advance``: the electronic twin or (27)).

    ``T``: recorded time per chain (tau); ``interval``: renormalisation interval; ``d0``: the
    separation (normalised units); ``transient``: intervals within this time after the start are
    run (aligning the separation with the unstable direction) but not counted; ``chains``: independent
    pairs from ``system.initial_state(seed + i)`` (``x0``: the first chain's start); ``dt``: the step
    handed to ``advance`` (default ``system.default_dt``); ``coords``: the state entries of the distance;
    ``progress(done, total)``: called after each interval (``total`` counts the transient's too).
    Ctrl-C ends it (KeyboardInterrupt) after the runs of the current interval.
    """
    if not (T > 0 and interval > 0 and d0 > 0 and transient >= 0 and chains >= 1):
        raise ValueError(f"need T, interval, d0 > 0, transient >= 0, chains >= 1; got T={T!r}, "
                         f"interval={interval!r}, d0={d0!r}, transient={transient!r}, chains={chains!r}")
    dt = float(dt or getattr(system, "default_dt", 0.01))
    nsteps = max(1, round(interval / dt))
    h = nsteps * dt
    n_skip = math.ceil(transient / h - 1e-9)
    n_rec = max(1, round(T / h))
    if n_rec < nbatch:
        raise ValueError(f"T={T!r} gives {n_rec} intervals of {h:g}: need at least nbatch={nbatch}")
    base = 0 if seed is None else int(seed)
    rng = np.random.default_rng(base)
    refs, pert = [], []
    for c in range(chains):
        x = check_state(system, x0 if (c == 0 and x0 is not None) else None, base + c)
        v = np.zeros_like(x)
        v[coords] = rng.normal(size=len(x[coords]))
        v *= d0 / np.linalg.norm(v[coords])
        refs.append(x)
        pert.append(x + v)
    logs = np.zeros((chains, n_rec))
    t = 0.0
    workers = workers or max(1, min(2 * chains, os.cpu_count() or 1))
    t_start = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        for i in range(n_skip + n_rec):
            jobs = [pool.submit(system.advance, s, t, dt, nsteps) for s in (*refs, *pert)]
            out = [j.result() for j in jobs]
            refs, new = out[:chains], out[chains:]
            for c in range(chains):
                diff = np.zeros_like(refs[c])
                diff[coords] = new[c][coords] - refs[c][coords]
                d = float(np.linalg.norm(diff[coords]))
                if not (math.isfinite(d) and d > 0):
                    raise ValueError(f"the runs of chain {c} coincide or diverge (distance {d!r}) at t={t + h:g}: "
                                     f"raise d0 (now {d0:g}) above the simulator's noise")
                if i >= n_skip:
                    logs[c, i - n_skip] = math.log(d / d0)
                pert[c] = refs[c] + diff * (d0 / d)
            t += h
            if progress is not None:
                progress(i + 1, n_skip + n_rec)
    rates = logs / h
    blocks = np.concatenate([np.array_split(r, nbatch) for r in rates])
    means = np.array([b.mean() for b in blocks])
    est = batch_means(means, nbatch=len(means))
    return DivergenceResult(float(rates.mean()), float(est.stderr), logs, h, float(d0), n_rec * h,
                            time.perf_counter() - t_start)
