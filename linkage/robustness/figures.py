"""Figures and tables of the robustness study: the q0.1 % histogram against the ideal twin, the one-at-a-time curves, the budget table.

Angles in degrees on the figures (radians in the records), exponents in 1 / time unit. Files are
written atomically through :func:`linkage.figures.save`.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from linkage.figures import pyplot, save
from linkage.robustness.measure import PHI_HYPERBOLIC, fate_of
from linkage.robustness.tolerances import FAMILIES, FAMILY_TOLERANCE, Case


def q001_histogram(mc: dict[str, Any], path: str | os.PathLike) -> Path:
    """Histogram of the devices' 0.1 % angle quantiles (degrees) beside the ideal twin's orbits."""
    plt = pyplot()
    q = np.degrees(np.asarray(mc["phi_q001"], dtype=float))
    iq = np.degrees(np.asarray(mc["ideal"]["phi_q001"], dtype=float))
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    both = np.concatenate([q, iq]) if q.size + iq.size else np.array([0.0, 1.0])
    top = max(float(both.max()) * 1.1, math.degrees(PHI_HYPERBOLIC) * 2)
    bins = np.linspace(0.0, top, 21)
    ax.hist(q, bins=bins, color="tab:blue", alpha=0.75, label=f"built devices (N = {q.size})")
    for i, v in enumerate(iq):
        ax.axvline(v, color="k", ls="--", lw=1.2, label="ideal twin (one orbit each)" if i == 0 else None)
    ax.axvline(math.degrees(PHI_HYPERBOLIC), color="tab:red", lw=1.0, label="hyperbolicity threshold 2°")
    c = Case(**mc["case"])
    ax.set_title(f"twin, {c.label}: q0.1 % of φ, T = {mc['settings']['T']:g}", fontsize=10)
    ax.set_xlabel("0.1 % quantile of φ (degrees)")
    ax.set_ylabel("devices")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path, dpi=110)
    return Path(path)


def family_curves(oat: dict[str, Any], path: str | os.PathLike) -> Path:
    """The one-at-a-time curves: lambda1 (with error bars) and q0.1 % of phi against each family's level."""
    plt = pyplot()
    fams = oat["families"]
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 6.8), sharex=True)
    ideal = oat["ideal"]
    colours = plt.get_cmap("tab10")
    for i, (fam, rows) in enumerate(fams.items()):
        recs = [ideal, *rows]
        lv = np.array([0.0] + [r["level"] for r in rows])
        ok = np.array([("lyapunov" in r) for r in recs])
        if not ok.any():
            continue
        top = lv.max() if lv.max() > 0 else 1.0
        x = lv[ok] / top
        lam = np.array([r["lyapunov"][0] for r in recs if "lyapunov" in r])
        err = np.array([r["lyapunov_err"][0] for r in recs if "lyapunov" in r])
        q = np.degrees([r["phi_q001"] for r in recs if "lyapunov" in r])
        unit = FAMILIES[fam][1]
        lab = f"{fam} (max {top:g} {unit})"
        axes[0].errorbar(x, lam, yerr=err, marker="o", ms=3, lw=1, capsize=2, color=colours(i % 10), label=lab)
        axes[1].plot(x, q, marker="o", ms=3, lw=1, color=colours(i % 10))
        for r in recs:
            if r.get("fate") not in ("hyperbolic",) and "level" in r and "lyapunov" in r:
                axes[1].plot(r["level"] / top, math.degrees(r["phi_q001"]), "x", color="tab:red", ms=7)
    axes[1].axhline(math.degrees(PHI_HYPERBOLIC), color="tab:red", lw=1.0)
    axes[0].set_ylabel("λ1 (1/time)")
    axes[1].set_ylabel("q0.1 % of φ (degrees)")
    axes[1].set_xlabel("level / largest level of the family (0 = the ideal twin; × = not hyperbolic)")
    c = Case(**oat["case"])
    axes[0].set_title(f"twin, {c.label}: one imperfection at a time, T = {oat['settings']['T']:g}", fontsize=10)
    h, lab = axes[0].get_legend_handles_labels()  # under the figure: the curves fill both panels
    fig.tight_layout(rect=(0, 0.13, 1, 1))
    fig.legend(h, lab, fontsize=7, ncol=3, loc="lower center", bbox_to_anchor=(0.5, 0.0), frameon=False)
    save(fig, path, dpi=110)
    return Path(path)


def _deg(x: Any) -> str:
    return "–" if x is None or not math.isfinite(float(x)) else f"{math.degrees(float(x)):.1f}°"


def num(x: Any, spec: str = ".3f") -> str:
    """``x`` formatted with ``spec``, or ``–`` for None / NaN (a JSON null: one device has no spread)."""
    return "–" if x is None or not math.isfinite(float(x)) else format(float(x), spec)


def times_tolerance(family: str, level: float, tolerances: dict[str, float]) -> str:
    """``level`` as a multiple of the family's default tolerance bound, e.g. ``"50"``, ``"1000"``, ``"0.5"``."""
    x = level / tolerances[FAMILY_TOLERANCE[family]]
    return f"{x:.0f}" if x >= 100 else f"{x:.3g}"


def loss_table(oat: dict[str, Any], tolerances: dict[str, float] | None = None) -> list[str]:
    """Markdown rows: for each family, the last level still hyperbolic (and its multiple of the default tolerance), the first lost and the fate there."""
    from linkage.catalog import TOLERANCE_DEFAULTS

    tol = TOLERANCE_DEFAULTS if tolerances is None else tolerances
    rows = ["| imperfection | unit of the level | levels run | hyperbolic up to | × default tolerance | lost at | "
            "fate there |", "|---|---|---|---|---|---|---|"]
    for fam, loss in oat["loss"].items():
        last = "–" if loss["last_hyperbolic"] is None else f"{loss['last_hyperbolic']:g}"
        times = ("–" if loss["last_hyperbolic"] in (None, 0.0) or not tol.get(FAMILY_TOLERANCE[fam])
                 else times_tolerance(fam, loss["last_hyperbolic"], tol))
        levels = ", ".join(f"{r['level']:g}" for r in oat["families"].get(fam, []))
        first = "not within the levels run" if loss["first_lost"] is None else f"{loss['first_lost']:g}"
        there = [fate_of(r) for r in oat["families"].get(fam, []) if r["level"] == loss["first_lost"]]
        fate = (there[0] if there else loss["fate"]) or "–"
        lim = oat.get("assembly_limit", {}).get(fam)
        if fate == "does not assemble" and lim is not None:
            fate += f" (the closure fails from {lim:.4g} on)"
        rows.append(f"| {fam} | {FAMILIES[fam][1]} | {levels} | {last} | {times} | {first} | {fate} |")
    return rows


def family_table(oat: dict[str, Any]) -> list[str]:
    """Markdown rows: every measured device of the one-at-a-time sweep (<W>, lambda1, lambda2 with errors, q0.1 %, fate)."""
    rows = ["| imperfection | level | ⟨W⟩ | λ1 | λ2 | q0.1 % of φ | fate |", "|---|---|---|---|---|---|---|"]

    def cells(r: dict[str, Any]) -> str:
        if "lyapunov" not in r:
            return f"– | – | – | – | {fate_of(r)} |"
        lam, err = r["lyapunov"], r["lyapunov_err"]
        return (f"{num(r['W_mean'], '.4f')} ± {num(r['W_err'], '.4f')} | {num(lam[0])} ± {num(err[0])} | "
                f"{num(lam[1])} ± {num(err[1])} | {_deg(r['phi_q001'])} | {r['fate']} |")

    rows.append(f"| none (the ideal twin) | 0 | {cells(oat['ideal'])}")
    for fam, recs in oat["families"].items():
        for r in recs:
            rows.append(f"| {fam} | {r['level']:g} | {cells(r)}")
    return rows


def mc_table(mcs: dict[str, dict[str, Any]]) -> list[str]:
    """Markdown rows of the Monte Carlo per case: fractions with 95 % intervals, lambda1, q0.1 %."""
    rows = ["| case | N | hyperbolic (95 % CI) | chaotic (95 % CI) | λ1 mean ± std | ideal λ1 | median q0.1 % "
            "(ideal) | ideal orbits with q0.1 % > 2° |", "|---|---|---|---|---|---|---|---|"]
    for s in mcs.values():
        c = Case(**s["case"])
        iq = [q for q in s["ideal"]["phi_q001"] if q is not None and math.isfinite(q)]
        ideal_ok = f"{sum(q > PHI_HYPERBOLIC for q in iq)} of {len(iq)}"
        rows.append(f"| {c.label} | {s['samples']} | {s['fraction_hyperbolic']:.2f} ({s['ci_low']:.2f}–"
                    f"{s['ci_high']:.2f}) | {s['fraction_chaotic']:.2f} ({s['chaotic_ci_low']:.2f}–"
                    f"{s['chaotic_ci_high']:.2f}) | {num(s['lambda1_mean'])} ± {num(s['lambda1_std'])} | "
                    f"{num(s['ideal']['lambda1_mean'])} | {_deg(s['phi_q001_median'])} "
                    f"({_deg(s['ideal']['phi_q001_median'])}) | {ideal_ok} |")
    return rows


def budget_table(bud: dict[str, Any]) -> list[str]:
    """Markdown rows of the tolerance budget: each multiple of the default tolerances and its fraction."""
    rows = ["| tolerances × | N | hyperbolic (95 % CI) | chaotic |", "|---|---|---|---|"]
    for r in bud["rows"]:
        rows.append(f"| {r['factor']:g} | {r['samples']} | {r['fraction_hyperbolic']:.2f} ({r['ci_low']:.2f}–"
                    f"{r['ci_high']:.2f}) | {r['fraction_chaotic']:.2f} |")
    return rows


def write_summary(mc: dict[str, Any], path: str | os.PathLike) -> Path:
    """The Monte Carlo's summary (without the device records) as JSON, atomically."""
    from linkage.jsonutil import jsonable
    from linkage.sweep.store import atomic_write_text

    data = {k: v for k, v in mc.items() if k != "devices"}
    atomic_write_text(Path(path), json.dumps(jsonable(data), indent=1, sort_keys=True) + "\n")
    return Path(path)
