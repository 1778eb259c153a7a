"""The whole robustness study at one resolution: Monte Carlo per case, one-at-a-time sweeps, tolerance budget, SI table, one results file.

``python -m linkage.robustness --preset docs --out docs/results/robustness.json`` regenerates the
numbers of docs/robustness.md and the README (``--store DIR`` keeps every device, so a killed run
resumes); ``--preset full`` is the full-N study of ``linkage report --full``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

from linkage.robustness.measure import Settings
from linkage.robustness.montecarlo import budget, monte_carlo, samples_for_confidence
from linkage.robustness.oneatatime import FULL_LEVELS, QUICK_LEVELS, sweep
from linkage.robustness.tolerances import CASES, Case, Tolerances
from linkage.twin.imperfections import TableTop


@dataclasses.dataclass(frozen=True)
class Preset:
    """A resolution of the study: devices per case, run lengths, levels, budget factors."""

    name: str
    samples: int
    settings: Settings
    levels: dict[str, tuple[float, ...]]
    budget_factors: tuple[float, ...]
    budget_samples: int | dict[float, int]
    cases: tuple[Case, ...] = CASES
    ideal_seeds: int = 2


#: Multiples of the default tolerances where the budget is measured: from the defaults to x50,
#: where each bearing's friction reaches the law's peak torque and its damping mu (x100 would
#: allow a zero disk inertia), so the budget is bracketed.
BUDGET_FACTORS: tuple[float, ...] = (1.0, 3.0, 10.0, 30.0, 50.0)
#: Devices per multiple: 73 (all hyperbolic then puts the 95 % Wilson lower bound at 0.95) at the
#: multiples that carry the answer, fewer at x3 and at x50.
BUDGET_SAMPLES: dict[float, int] = {1.0: samples_for_confidence(), 3.0: 10, 10.0: samples_for_confidence(),
                                    30.0: samples_for_confidence(), 50.0: 20}


#: The resolutions: ``tiny`` (the report's smoke test: numbers without meaning), ``report`` (the
#: quick report's section, 6 devices, a few minutes of one core), ``docs`` (the numbers of
#: docs/robustness.md: ~350 devices of ~28 s, about 80 minutes on 2 cores, 250 of them the
#: budget), ``full`` (``linkage report --full``: ~440 devices of ~45 s, about 2.7 hours on 2 cores;
#: 200 devices per case at T = 400 would take about a day).
PRESETS: dict[str, Preset] = {
    "tiny": Preset("tiny", 1, Settings(T=1.0, transient=2.0, settle=1.0, tangent_transient=0.3, angle_align=0.3,
                                         blocks=2),
                   {"axle_friction": (0.3,)}, (), 0, cases=CASES[:1], ideal_seeds=1),
    "report": Preset("report", 3, Settings(T=10.0, transient=100.0, settle=10.0, tangent_transient=5.0),
                     {"axle": (0.03,), "axle_friction": (0.3,)}, (), 0, cases=CASES[:1], ideal_seeds=1),
    "docs": Preset("docs", 20, Settings(T=20.0, transient=150.0, settle=15.0, tangent_transient=8.0),
                   QUICK_LEVELS, BUDGET_FACTORS, BUDGET_SAMPLES, ideal_seeds=5),
    "full": Preset("full", 40, Settings(T=40.0, transient=300.0, settle=30.0, tangent_transient=20.0,
                                        blocks=10),
                   FULL_LEVELS, BUDGET_FACTORS, BUDGET_SAMPLES, ideal_seeds=10),
}


def si_table(case: Case, summary: dict[str, Any] | None = None, scale: TableTop | None = None) -> dict[str, Any]:
    """What a table-top build of ``case`` asks of its motors and bearings, in SI units.

    The law's peak torque and the speed where it peaks, the attractor's rms disk speed (from
    ``summary``'s ideal <W> if given), the default friction and damping tolerances, in N m,
    rad/s and N m s/rad at the scale ``scale`` (default :class:`TableTop`).
    """
    import math

    from linkage.catalog import TOLERANCE_DEFAULTS

    sc = TableTop() if scale is None else scale
    peak = case.peak_torque
    w_peak = math.sqrt(case.mu / (3.0 * case.nu))
    out = {"case": case.as_dict(), "scale": sc.as_dict(),
           "peak_torque_model": peak, "peak_torque_nm": peak * sc.torque_nm,
           "peak_rate_rad_s": w_peak * sc.rate_si,
           "friction_budget_nm": TOLERANCE_DEFAULTS["friction"] * peak * sc.torque_nm,
           "damping_budget_nms": TOLERANCE_DEFAULTS["damping"] * case.mu * sc.damping_si()}
    if summary is not None and summary.get("W_ideal") is not None:
        rms = math.sqrt(2.0 * summary["W_ideal"] / 3.0)  # per disk, unit inertia
        out["rms_rate_rad_s"] = rms * sc.rate_si
    return out


def run_study(preset: Preset, *, seed: int = 0, store: str | os.PathLike | None = None, inline: bool = False,
              scheduler: str | None = None, workers: int | None = None, progress: bool = True) -> dict[str, Any]:
    """Run ``preset``: returns the results (``monte_carlo`` per case key, ``one_at_a_time``, ``budget``, ``si``)."""
    t0 = time.perf_counter()
    for f in preset.budget_factors:  # refuse a multiple that makes a tolerance invalid before any run
        Tolerances().scaled(f)
    run = {"store": store, "inline": inline, "scheduler": scheduler, "workers": workers, "progress": progress}
    mc = {}
    for case in preset.cases:
        s = monte_carlo(case, Tolerances(), preset.samples, preset.settings, seed, ideal_seeds=preset.ideal_seeds,
                        **run)
        s.pop("devices")
        mc[case.key] = s
    oat = sweep(preset.cases[0], preset.levels, preset.settings, seed, **run)
    bud = None
    if preset.budget_factors:
        bud = budget(preset.cases[0], preset.budget_factors, Tolerances(), preset.budget_samples,
                     preset.settings, seed, **run)
        first = mc[preset.cases[0].key]
        if 1.0 not in preset.budget_factors:
            bud["rows"].insert(0, {"factor": 1.0, "fraction_hyperbolic": first["fraction_hyperbolic"],
                                   "ci_low": first["ci_low"], "ci_high": first["ci_high"],
                                   "fraction_chaotic": first["fraction_chaotic"], "samples": first["samples"],
                                   "fates": first["fates"], "tolerances": first["tolerances"]})
        ok = [r["factor"] for r in bud["rows"] if r["fraction_hyperbolic"] >= 0.95]
        sure = [r["factor"] for r in bud["rows"] if r["ci_low"] >= 0.95]
        bud["budget_factor"] = max(ok) if ok else None
        bud["budget_factor_ci"] = max(sure) if sure else None
    si = {}
    for case in preset.cases:
        ideal = oat["ideal"] if case == preset.cases[0] else None
        si[case.key] = si_table(case, {"W_ideal": ideal.get("W_mean")} if ideal else None)
    import platform

    return {"preset": preset.name, "seed": int(seed), "samples": preset.samples,
            "settings": preset.settings.as_dict(), "monte_carlo": mc, "one_at_a_time": oat, "budget": bud,
            "si": si, "wall_s": time.perf_counter() - t0, "host": platform.node(),
            "load_avg": list(os.getloadavg())}


def main(argv: list[str] | None = None) -> int:
    """``python -m linkage.robustness``: run a preset of the study and write its results file."""
    ap = argparse.ArgumentParser(prog="python -m linkage.robustness", description=main.__doc__)
    ap.add_argument("--preset", choices=PRESETS, default="docs", help="resolution (default: docs)")
    ap.add_argument("--out", required=True, help="results file (.json) to write")
    ap.add_argument("--store", default=None, help="folder that keeps each finished device (resumable)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the study (default: 0)")
    ap.add_argument("--workers", type=int, default=None, help="Dask workers of the local cluster")
    ap.add_argument("--inline", action="store_true", help="run here, one device after the other")
    args = ap.parse_args(argv)
    out = Path(args.out)
    if not out.parent.is_dir():
        ap.error(f"--out {out}: the folder {out.parent} does not exist")
    if args.seed < 0:
        ap.error("--seed must be >= 0")
    res = run_study(PRESETS[args.preset], seed=args.seed, store=args.store, inline=args.inline,
                    workers=args.workers)
    from linkage.jsonutil import jsonable
    from linkage.sweep.store import atomic_write_text

    atomic_write_text(out, json.dumps(jsonable(res), indent=1, sort_keys=True) + "\n")
    print(f"wrote {out}", file=sys.stderr)
    return 0
