"""Trajectory agreement of the ngspice run with the netlist's equations (23)/(24): convergence in tmax and reltol.

From one state on the attractor, the ngspice run and the reference (``reference.solve_reference``,
DOP853 at rtol 1e-13: the unnormalised equations of the ideal-op-amp netlist element by element)
are compared at the end of a horizon of a few tau (an exact time point of the simulator: no
interpolation error), as the largest difference over the 7 coordinates (theta, u, w) of (25), and
separately over the demodulator's outputs (V).
"""

from __future__ import annotations

import concurrent.futures
import math
import os
from typing import Any

import numpy as np

from linkage.electronic.generator import Generator
from linkage.electronic.reference import reference_state

#: Horizon of the trajectory comparison (tau), and the start's transient of (27).
HORIZON = 5.0
START_TRANSIENT = 200.0
#: The study's grids: tmax (s) at a fixed reltol, and reltol at a fixed tmax.
TMAXES = (1e-6, 5e-7, 2.5e-7, 1.25e-7)
RELTOLS = (1e-3, 1e-4, 1e-5, 1e-6)
TMAX_SWEEP_RELTOL = 1e-4
#: reltol is swept at the default tmax and at the finest one.
RELTOL_SWEEP_TMAXES = (1e-6, 1.25e-7)


def start_state(seed: int = 0, transient: float = START_TRANSIENT) -> np.ndarray:
    """A 7-state (theta, u, w) on the attractor of (27) at (30).

    The project's circuit kernel from its initial state ``seed`` after ``transient`` tau.
    """
    from linkage.reduced import make_reduced

    s = make_reduced("circuit")
    return s.advance(s.initial_state(seed), 0.0, s.default_dt, round(transient / s.default_dt))


def run_error(gen: Generator, x, tau0: float, T: float, ref: np.ndarray) -> dict[str, float]:
    """The ngspice run's error at ``tau0 + T`` against ``ref`` (13,): ``err`` (theta, u, w), ``err_demod``."""
    r = gen.run(x, tau0, T, 1)
    e = np.abs(r.X[-1] - ref)
    return {"err": float(e[:7].max()), "err_demod": float(e[7:].max()), "timepoints": r.info.get("timepoints"),
            "rejected": r.info.get("rejected"), "wall_s": r.info["wall_s"]}


def observed_orders(h, e) -> list[float | None]:
    """log(e_i / e_{i+1}) / log(h_i / h_{i+1}) between consecutive entries (None where not defined)."""
    out: list[float | None] = []
    for i in range(len(h) - 1):
        if e[i] > 0 and e[i + 1] > 0 and h[i] != h[i + 1]:
            out.append(math.log(e[i] / e[i + 1]) / math.log(h[i] / h[i + 1]))
        else:
            out.append(None)
    return out


def convergence_study(*, T: float = HORIZON, tmaxes=TMAXES, reltols=RELTOLS, tmax_reltol: float = TMAX_SWEEP_RELTOL,
                      reltol_tmaxes=RELTOL_SWEEP_TMAXES, nle: str = "poly", seed: int = 0,
                      workers: int | None = None) -> dict[str, Any]:
    """The study: errors and observed orders in tmax and in reltol.

    In tmax at ``tmax_reltol``, in reltol at each of ``reltol_tmaxes``: rows ``tmax_sweep`` and
    ``reltol_sweep`` (a list of row lists).

    Also reports ``model``: the distance at ``T`` between the reference and the project's (27)
    (through (25)): that of the nominal netlist (finite A0 = 1e6, the variant ``nle``) and that
    of the idealised netlist (A0 = 1e12, polynomial element), which is (27) itself.
    """
    from linkage.reduced import make_reduced

    x = start_state(seed)
    tau0 = START_TRANSIENT
    base = Generator(variants={"nle": nle})
    ref = reference_state(base, x, tau0, T)
    cases = [("tmax", tm, tmax_reltol) for tm in tmaxes]
    cases += [(f"reltol{i}", tm, rt) for i, tm in enumerate(reltol_tmaxes) for rt in reltols]
    workers = workers or os.cpu_count() or 1
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        res = list(pool.map(lambda c: run_error(Generator(variants={"nle": nle}, tmax=c[1], reltol=c[2]),
                                                x, tau0, T, ref), cases))
    rows_t = [{"tmax": c[1], "reltol": c[2], **r} for c, r in zip(cases, res) if c[0] == "tmax"]
    rows_r = [[{"tmax": c[1], "reltol": c[2], **r} for c, r in zip(cases, res) if c[0] == f"reltol{i}"]
              for i in range(len(reltol_tmaxes))]
    for rows, key in ((rows_t, "tmax"), *((r, "reltol") for r in rows_r)):
        for name in ("err", "err_demod"):
            orders = observed_orders([r[key] for r in rows], [r[name] for r in rows])
            for r, o in zip(rows, [None, *orders]):
                r[f"order_{name}"] = o
    c27 = make_reduced("circuit", **{k: base.equations[k] for k in ("mu", "nu", "gamma", "Omega")})
    x27 = c27.advance(x, tau0, 0.0005, round(T / 0.0005))
    ideal = Generator(overrides={"A0": 1e12}, variants={"nle": "poly"})
    c27i = make_reduced("circuit", **{k: ideal.equations[k] for k in ("mu", "nu", "gamma", "Omega")})
    x27i = c27i.advance(x, tau0, 0.0005, round(T / 0.0005))
    ref_i = reference_state(ideal, x, tau0, T)
    model = {"nominal_vs_27": float(np.abs(ref[:7] - x27).max()),
             "ideal_vs_27": float(np.abs(ref_i[:7] - x27i).max()), "mu_eff": base.equations["mu_eff"],
             "mu": base.equations["mu"]}
    return {"T": T, "tau0": tau0, "seed": seed, "nle": nle, "tmax_sweep": rows_t, "reltol_sweep": rows_r,
            "model": model}


def format_table(study: dict[str, Any]) -> str:
    """The study as two Markdown tables (the ones of docs/electronic.md)."""
    lines = []
    for rows in (study["tmax_sweep"], *study["reltol_sweep"]):
        lines += ["| tmax (s) | reltol | error (theta, u, w) | order | error demod (V) | order | time points | rejected |",
                  "|---|---|---|---|---|---|---|---|"]
        for r in rows:
            o1 = "" if r["order_err"] is None else f"{r['order_err']:.2f}"
            o2 = "" if r["order_err_demod"] is None else f"{r['order_err_demod']:.2f}"
            lines.append(f"| {r['tmax']:.3g} | {r['reltol']:.0e} | {r['err']:.2e} | {o1} | {r['err_demod']:.2e} | "
                         f"{o2} | {r['timepoints']:.0f} | {r['rejected']:.0f} |")
        lines.append("")
    m = study["model"]
    lines.append(f"model: reference vs (27) at T = {study['T']:g}: nominal netlist {m['nominal_vs_27']:.2e}, "
                 f"idealised (A0 = 1e12, polynomial) {m['ideal_vs_27']:.2e}")
    return "\n".join(lines)
