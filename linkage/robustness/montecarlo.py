"""Monte Carlo of built devices: N twins with imperfections drawn within the tolerances, the fraction that stays hyperbolic, the tolerance budget.

Device i of a run with ``seed`` draws its imperfections from ``SeedSequence([seed, i])`` and
starts its orbit from ``initial_state`` of a seed derived from the same sequence, so a device's
record depends only on (case, tolerances, settings, seed, i): the run is deterministic per seed
and resumable (:mod:`linkage.robustness.runner`). Fractions carry Wilson 95 % intervals.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from linkage.robustness import stationarity
from linkage.robustness.measure import FATES, UNMEASURED, Settings, fate_of, measure
from linkage.robustness.runner import DeviceStore, run_devices
from linkage.robustness.tolerances import Case, Tolerances

#: The fraction of devices that must stay hyperbolic for a tolerance to be within budget.
BUDGET_FRACTION = 0.95
#: z of the two-sided 95 % Wilson interval.
Z95 = 1.959963984540054
#: Ideal-twin orbits measured beside a Monte Carlo (the reference of the q0.1 % histogram).
IDEAL_SEEDS = 2


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval (low, high) of a binomial proportion k / n (n >= 1)."""
    if n < 1:
        raise ValueError("the Wilson interval needs n >= 1 trials")
    p = k / n
    den = 1.0 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


def device_seeds(seed: int, index: int) -> tuple[np.random.Generator, int]:
    """(rng of device ``index``'s draw, the seed of its orbit's initial state)."""
    ss = np.random.SeedSequence([int(seed), int(index)])
    draw, run = ss.spawn(2)
    return np.random.default_rng(draw), int(run.generate_state(1, np.uint32)[0] >> 1)


def sample_device(case: dict[str, Any], tol: dict[str, float], settings: dict[str, Any], seed: int,
                  index: int) -> dict[str, Any]:
    """Draw and measure device ``index`` (the Dask task; plain dicts in, a JSON-ready record out)."""
    from linkage.sweep.tasks import quiet_engine

    c, t = Case(**case), Tolerances(**tol)
    rng, run_seed = device_seeds(seed, index)
    imp = t.draw(c, rng)
    quiet_engine()
    rec = measure(c, imp, Settings(**settings), run_seed)
    rec["index"] = int(index)
    return rec


def ideal_device(case: dict[str, Any], settings: dict[str, Any], seed: int) -> dict[str, Any]:
    """The ideal twin measured from ``initial_state(seed)`` (the reference of a study)."""
    from linkage.sweep.tasks import quiet_engine

    quiet_engine()
    return measure(Case(**case), None, Settings(**settings), seed)


def summarize(case: Case, tol: Tolerances, settings: Settings, seed: int, devices: list[dict[str, Any]],
              ideal: list[dict[str, Any]]) -> dict[str, Any]:
    """The Monte Carlo's summary: fractions with Wilson intervals, lambda1 and phi_q001 statistics."""
    n = len(devices)
    fates = [fate_of(d) for d in devices]
    ok = [d for d in devices if fate_of(d) not in UNMEASURED]
    nh = fates.count("hyperbolic")
    nc = nh + fates.count("chaotic, not hyperbolic")
    lo, hi = wilson(nh, n) if n else (math.nan, math.nan)
    clo, chi = wilson(nc, n) if n else (math.nan, math.nan)
    lam = np.array([d["lyapunov"][0] for d in ok]) if ok else np.array([])
    q = np.array([d["phi_q001"] for d in ok]) if ok else np.array([])
    iq = np.array([d["phi_q001"] for d in ideal if fate_of(d) not in UNMEASURED])
    il = np.array([d["lyapunov"][0] for d in ideal if fate_of(d) not in UNMEASURED])
    return {
        "system": "twin", "case": case.as_dict(), "samples": n, "seed": int(seed),
        "fraction_hyperbolic": nh / n if n else math.nan, "ci_low": lo, "ci_high": hi,
        "fraction_chaotic": nc / n if n else math.nan, "chaotic_ci_low": clo, "chaotic_ci_high": chi,
        "fates": {f: fates.count(f) for f in FATES if f in fates},
        "lambda1_mean": float(lam.mean()) if lam.size else math.nan,
        "lambda1_std": float(lam.std(ddof=1)) if lam.size > 1 else math.nan,
        "phi_q001_median": float(np.median(q)) if q.size else math.nan,
        "phi_q001": q.tolist(),
        "ideal": {"seeds": len(ideal), "lambda1_mean": float(il.mean()) if il.size else math.nan,
                  "lambda1_std": float(il.std(ddof=1)) if il.size > 1 else math.nan,
                  "phi_q001": iq.tolist(), "phi_q001_median": float(np.median(iq)) if iq.size else math.nan},
        "tolerances": tol.as_dict(), "settings": settings.as_dict(),
        "peak_torque": case.peak_torque,
    }


def monte_carlo(case: Case, tol: Tolerances | None = None, samples: int = 16, settings: Settings | None = None,
                seed: int = 0, *, store: str | os.PathLike | None = None, inline: bool = False,
                scheduler: str | None = None, workers: int | None = None, progress: bool = True,
                ideal_seeds: int = IDEAL_SEEDS) -> dict[str, Any]:
    """Run ``samples`` built devices of ``case`` within ``tol`` (and the ideal twin at ``ideal_seeds``).

    ``store``: the folder that keeps each finished device (resumable); ``inline``: run here, not on
    Dask. Returns :func:`summarize`'s dict plus ``devices`` (the records).
    """
    tol = Tolerances() if tol is None else tol
    settings = Settings() if settings is None else settings
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise ValueError(f"samples must be an integer >= 1, got {samples!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    cd, td, sd = case.as_dict(), tol.as_dict(), settings.as_dict()
    ident = {"kind": "monte_carlo", "case": cd, "tolerances": td, "settings": sd, "seed": int(seed)}
    tasks = [(f"device-{i:05d}", sample_device, (cd, td, sd, int(seed), i)) for i in range(samples)]
    ideal_tasks = [(f"ideal-{j}", ideal_device, (cd, sd, device_seeds(seed, j)[1])) for j in range(ideal_seeds)]
    ideal_store = DeviceStore(store, {"kind": "ideal", "case": cd, "settings": sd, "seed": int(seed)})
    ideal = list(run_devices(ideal_tasks, ideal_store, inline=inline, scheduler=scheduler, workers=workers,
                             progress=progress, desc=f"ideal twin {case.key}").values()) if ideal_tasks else []
    recs = run_devices(tasks, DeviceStore(store, ident), inline=inline, scheduler=scheduler, workers=workers,
                       progress=progress, desc=f"devices {case.key}")
    recs = stationarity.check(recs, {f"device-{i:05d}": (stationarity.sample_task, (cd, td, sd, int(seed), i))
                                     for i in range(samples)}, ident, store=store, inline=inline,
                              scheduler=scheduler, workers=workers, progress=progress,
                              desc=f"stationarity {case.key}")
    devices = list(recs.values())
    out = summarize(case, tol, settings, seed, devices, ideal)
    out["devices"] = devices
    return out


def samples_for_confidence(fraction: float = BUDGET_FRACTION, z: float = Z95) -> int:
    """The fewest devices whose Wilson lower bound reaches ``fraction`` when every one passes (73 for 0.95)."""
    if not 0.0 < fraction < 1.0:
        raise ValueError(f"fraction must lie in (0, 1), got {fraction!r}")
    n = math.ceil(fraction * z * z / (1.0 - fraction))
    while wilson(n, n, z)[0] < fraction:  # guard the rounding of the closed form
        n += 1
    return n


def budget(case: Case, factors: tuple[float, ...], tol: Tolerances | None = None,
           samples: int | dict[float, int] = 16, settings: Settings | None = None, seed: int = 0,
           **run: Any) -> dict[str, Any]:
    """The tolerance budget: a Monte Carlo at each multiple ``factors`` of ``tol``.

    ``samples``: devices per factor, one number or ``{factor: devices}`` (e.g. 73 where the
    answer must hold at 95 % confidence, :func:`samples_for_confidence`, fewer where the fraction
    is far from it). The budget is the largest factor whose fraction of hyperbolic devices is at
    least :data:`BUDGET_FRACTION` (``budget_factor``, the point estimate) and the largest whose
    Wilson lower bound is (``budget_factor_ci``; None where no factor qualifies).
    """
    tol = Tolerances() if tol is None else tol
    if not factors or any(not (math.isfinite(f) and f >= 0) for f in factors):
        raise ValueError(f"factors must be finite numbers >= 0, got {factors!r}")
    per = samples if isinstance(samples, dict) else {f: samples for f in factors}
    missing = [f for f in factors if f not in per]
    if missing:
        raise ValueError(f"samples names no device count for factor {missing[0]!r}; give one per factor")
    scaled = {f: tol.scaled(f) for f in factors}  # every multiple valid before any device runs
    rows = []
    for f in sorted(factors):
        s = monte_carlo(case, scaled[f], per[f], settings, seed, ideal_seeds=0, **run)
        rows.append({"factor": f, "fraction_hyperbolic": s["fraction_hyperbolic"], "ci_low": s["ci_low"],
                     "ci_high": s["ci_high"], "fraction_chaotic": s["fraction_chaotic"], "samples": s["samples"],
                     "fates": s["fates"], "tolerances": s["tolerances"]})
    within = [r["factor"] for r in rows if r["fraction_hyperbolic"] >= BUDGET_FRACTION]
    sure = [r["factor"] for r in rows if r["ci_low"] >= BUDGET_FRACTION]
    return {"case": case.as_dict(), "rows": rows, "budget_factor": max(within) if within else None,
            "budget_factor_ci": max(sure) if sure else None, "base_tolerances": tol.as_dict()}
