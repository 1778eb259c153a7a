"""The study's results file (docs/results/robustness.json) and the README and docs lines written from it.

The numbers the README and docs/robustness.md state are the lines :func:`readme_lines` makes from
the results file; a test checks that the README holds every one of them, so the two cannot drift.
Regenerate both with ``python -m linkage.robustness --preset docs --out docs/results/robustness.json``
then ``python -m linkage.robustness.results --write`` (docs/figures/robustness_*.png; without
``--write`` it prints the block) and ``python scripts/docnumbers.py --write``, whose generator
``robustness`` writes :func:`block` between the markers ``<!-- numbers:robustness -->`` and
``<!-- /numbers:robustness -->`` of the README and docs/robustness.md.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

from linkage.catalog import R_PIN_DEFAULT
from linkage.robustness.figures import family_table, loss_table, mc_table

#: The results file of the docs preset, in the repository's docs folder.
ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results" / "robustness.json"
#: The markers around the generated block in README.md and docs/robustness.md.
BEGIN, END = "<!-- numbers:robustness -->", "<!-- /numbers:robustness -->"


def headline(data: dict[str, Any]) -> str:
    """One sentence: the fraction of built devices that stays hyperbolic in each case, with intervals."""
    parts = []
    for s in data["monte_carlo"].values():
        from linkage.robustness.tolerances import Case

        c = Case(**s["case"])
        parts.append(f"{c.label}: {s['fraction_hyperbolic'] * s['samples']:.0f} of {s['samples']} "
                     f"({s['ci_low']:.2f}–{s['ci_high']:.2f})")
    set_ = data["settings"]
    return (f"Hyperbolic devices at the default tolerances (95 % Wilson intervals; preset {data['preset']}, "
            f"T = {set_['T']:g} per device): " + "; ".join(parts) + ".")


def budget_sentence(data: dict[str, Any]) -> str:
    """The tolerance budget in one sentence (or that the study ran none)."""
    bud = data.get("budget")
    if not bud:
        return "No tolerance budget was run at this preset."
    f, fci = bud["budget_factor"], bud["budget_factor_ci"]
    return (f"Tolerance budget (law (18), μ = {bud['case']['mu']:g}; every tolerance times the same multiple): "
            f"the largest multiple with ≥ 95 % of devices hyperbolic is "
            f"{'none' if f is None else f'×{f:g}'} (point estimate) and "
            f"{'none' if fci is None else f'×{fci:g}'} with 95 % confidence (Wilson lower bound ≥ 0.95);"
            f" {_bracket(bud)}")


def _bracket(bud: dict[str, Any]) -> str:
    """Whether the budget is bracketed: the first multiple above it that falls below 95 %."""
    rows = sorted(bud["rows"], key=lambda r: r["factor"])
    f = bud["budget_factor"]
    above = [r for r in rows if (f is None or r["factor"] > f) and r["fraction_hyperbolic"] < 0.95]
    if not above:
        return "no multiple run falls below 95 %: the budget is not bracketed from above."
    r = above[0]
    return (f"at ×{r['factor']:g} the fraction falls to {r['fraction_hyperbolic']:.2f} "
            f"({r['ci_low']:.2f}–{r['ci_high']:.2f}).")


def budget_table(data: dict[str, Any]) -> list[str]:
    """The budget's rows as a markdown table: multiple, devices, fractions with intervals, fates."""
    bud = data.get("budget")
    if not bud:
        return []
    out = ["| multiple of the default tolerances | N | hyperbolic (95 % CI) | chaotic (95 % CI) | fates |",
           "|---|---|---|---|---|"]
    for r in sorted(bud["rows"], key=lambda r: r["factor"]):
        n = r["samples"]
        from linkage.robustness.montecarlo import wilson

        clo, chi = wilson(round(r["fraction_chaotic"] * n), n)
        fates = r.get("fates")
        ftxt = ", ".join(f"{k} {v}" for k, v in sorted(fates.items(), key=lambda kv: -kv[1])) if fates else "–"
        out.append(f"| ×{r['factor']:g} | {n} | {r['fraction_hyperbolic']:.2f} ({r['ci_low']:.2f}–{r['ci_high']:.2f})"
                   f" | {r['fraction_chaotic']:.2f} ({clo:.2f}–{chi:.2f}) | {ftxt} |")
    return out


def si_sentence(data: dict[str, Any]) -> str:
    """The table-top build's motor torques and friction budget in newton-metres."""
    parts = []
    for key, t in data["si"].items():
        parts.append(f"{key}: peak torque {t['peak_torque_nm'] * 1e3:.1f} mN m at {t['peak_rate_rad_s']:.2f} rad/s, "
                     f"friction tolerance {t['friction_budget_nm'] * 1e3:.2f} mN m")
    sc = next(iter(data["si"].values()))["scale"]
    return (f"Table-top build (axle circle {sc['length_m']:g} m, pins {R_PIN_DEFAULT * sc['length_m'] * 100:g} cm, steel "
            f"disks {sc['disk_radius_m'] * 100:g} cm × {sc['disk_thickness_m'] * 100:g} cm, time unit "
            f"{sc['time_s']:g} s): " + "; ".join(parts) + ".")


def readme_lines(data: dict[str, Any]) -> list[str]:
    """The lines of the README's robustness section that carry numbers (each must appear verbatim)."""
    lines = [headline(data), *mc_table(data["monte_carlo"]), *loss_table(data["one_at_a_time"], _tolerances(data))]
    if data.get("budget"):
        lines += [budget_sentence(data), *budget_table(data)]
    lines.append(si_sentence(data))
    return lines


def _tolerances(data: dict[str, Any]) -> dict[str, float] | None:
    """The default tolerances the study ran at (those of its first Monte Carlo case)."""
    first = next(iter(data["monte_carlo"].values()), {})
    return first.get("tolerances")


def check(data: dict[str, Any]) -> None:
    """Raise ``ValueError`` if the results lack a part the lines need or hold non-finite fractions."""
    for key in ("monte_carlo", "one_at_a_time", "si", "settings", "preset"):
        if key not in data:
            raise ValueError(f"the results file lacks {key!r}: regenerate it (python -m linkage.robustness)")
    for k, s in data["monte_carlo"].items():
        if not math.isfinite(s["fraction_hyperbolic"]):
            raise ValueError(f"the Monte Carlo of {k} has no devices")


def block(data: dict[str, Any]) -> str:
    """The generated block (markdown) of the README and docs/robustness.md, markers included."""
    lines = readme_lines(data)
    head, mc, rest = lines[0], lines[1 : 1 + len(data["monte_carlo"]) + 2], lines[1 + len(data["monte_carlo"]) + 2 :]
    n_loss = len(data["one_at_a_time"]["loss"]) + 2
    loss, tail = rest[:n_loss], rest[n_loss:]
    set_ = data["settings"]
    parts = [BEGIN, head, "", *mc, "",
             f"One imperfection at a time (law (18), μ = {data['one_at_a_time']['case']['mu']:g}; levels in "
             "the family's unit; friction as a fraction of the law's peak torque, damping of μ):", "",
             *loss, ""]
    n_bud = len(budget_table(data))
    if data.get("budget"):
        parts += [tail[0], "", *tail[1 : 1 + n_bud], ""]
        tail = tail[1 + n_bud :]
    for t in tail:
        parts += [t, ""]
    parts.append(f"(Preset {data['preset']}: {data['samples']} devices per case, T = {set_['T']:g}, transient "
                 f"{set_['transient']:g}, settle {set_['settle']:g}; the last run took {data['wall_s'] / 60:.0f} min "
                 f"of wall time on {data['host']!s}, reusing the devices its store held, load average "
                 f"{data['load_avg'][0]:.1f} at its end.)")
    parts.append(END)
    return "\n".join(parts)


def devices_block(data: dict[str, Any]) -> str:
    """docs/robustness.md's table of every device of the one-at-a-time sweep (markdown, no markers)."""
    check(data)
    return ("Every device of the one-at-a-time sweep (± standard errors over the run's segments; all from "
            "the same start):\n\n" + "\n".join(family_table(data["one_at_a_time"])) + "\n")


def findings(data: dict[str, Any]) -> str:
    """docs/robustness.md's findings in sentences: where each family loses hyperbolicity or assembly, and what its largest level does."""
    from linkage.catalog import TOLERANCE_DEFAULTS
    from linkage.robustness.figures import times_tolerance
    from linkage.robustness.measure import fate_of

    check(data)
    oat = data["one_at_a_time"]
    tol = _tolerances(data) or TOLERANCE_DEFAULTS
    ideal = oat["ideal"]
    lost, geometry, kept = [], [], []
    for fam, rows in oat["families"].items():
        loss = oat["loss"][fam]
        last = loss["last_hyperbolic"]
        if loss["first_lost"] is None:
            top = max(rows, key=lambda r: r["level"])
            kept.append(f"{fam} up to {top['level']:g} ({times_tolerance(fam, top['level'], tol)}× its "
                        f"tolerance: ⟨W⟩ {top['W_mean']:.4f} ± {top['W_err']:.4f}, λ1 {top['lyapunov'][0]:.3f} ± "
                        f"{top['lyapunov_err'][0]:.3f}, q0.1 % {math.degrees(top['phi_q001']):.1f}°)")
            continue
        there = next(r for r in rows if r["level"] == loss["first_lost"])
        f = fate_of(there)
        if f == "does not assemble":
            lim = oat.get("assembly_limit", {}).get(fam)
            exact = "" if lim is None else f"; the closure check fails from level {lim:.4g} on, bisected without running"
            geometry.append(f"{fam} at {loss['first_lost']:g} (hyperbolic at {last:g}{exact})")
        elif f == "decays":
            w = there["stationarity"]
            lost.append(f"{fam} between {last:g} and {loss['first_lost']:g} (decays there: measured "
                        f"{there.get('measured_fate', '?')} over the run, but ⟨W⟩ falls from {w['W1']:.4f} ± "
                        f"{w['W1_err']:.4f} to {w['W2']:.4f} ± {w['W2_err']:.4f} over the next two windows of "
                        f"{w['window']:g})")
        else:
            extra = (f", λ1 {there['lyapunov'][0]:.3f} ± {there['lyapunov_err'][0]:.3f}, q0.1 % "
                     f"{math.degrees(there['phi_q001']):.1f}°" if "lyapunov" in there else "")
            lost.append(f"{fam} between {last:g} and {loss['first_lost']:g} ({f} there{extra})")
    c = oat["case"]
    out = [f"One at a time (law ({'18' if c['torque'] == 'self' else '15'}), μ = {c['mu']:g}; the ideal twin: "
           f"⟨W⟩ {ideal['W_mean']:.4f} ± {ideal['W_err']:.4f}, λ1 {ideal['lyapunov'][0]:.3f} ± "
           f"{ideal['lyapunov_err'][0]:.3f}, q0.1 % {math.degrees(ideal['phi_q001']):.1f}°):", ""]
    out.append("- hyperbolicity lost: " + ("; ".join(lost) if lost else "by no family within the levels run") + ".")
    if geometry:
        out.append("- the mechanism no longer assembles (the geometry's own refusal): " + "; ".join(geometry) + ".")
    out.append("- chaotic and hyperbolic at every level run: " + "; ".join(kept) + ".")
    ratios = {True: [], False: []}
    for r in [ideal, *(r for rows in oat["families"].values() for r in rows)]:
        w = r.get("stationarity") or {}
        if "W1" in w and w["W1"] > 0:
            ratios[bool(w.get("decaying"))].append(w["W2"] / w["W1"])
    if ratios[False]:
        dec = (f"; of those that decay, {min(ratios[True]):.2f}–{max(ratios[True]):.2f}" if ratios[True] else "")
        out.append(f"- the stationarity check (mean W of the second window over the first's, "
                   f"{len(ratios[False]) + len(ratios[True])} devices measured chaotic): of the stationary "
                   f"ones, {min(ratios[False]):.2f}–{max(ratios[False]):.2f}{dec}.")
    return "\n".join(out) + "\n"


def write_figures(data: dict[str, Any], folder: Path = ROOT / "docs" / "figures") -> list[Path]:
    """docs/robustness.md's figures from the results: the q0.1 % histogram of the first case, the families."""
    from linkage.robustness.figures import family_curves, q001_histogram

    first = next(iter(data["monte_carlo"].values()))
    key = next((k for k in data["monte_carlo"] if k.startswith("self-mu0.06")), None)
    mc = data["monte_carlo"][key] if key else first
    return [q001_histogram(mc, folder / "robustness_q001.png"),
            family_curves(data["one_at_a_time"], folder / "robustness_families.png")]


def main(argv: list[str] | None = None) -> int:
    """``python -m linkage.robustness.results [--write] [FILE]``: print (or write) the lines of a results file."""
    argv = list(sys.argv[1:] if argv is None else argv)
    write = "--write" in argv
    argv = [a for a in argv if a != "--write"]
    path = Path(argv[0]) if argv else RESULTS
    data = json.loads(path.read_text())
    check(data)
    if write:
        for f in write_figures(data):
            print(f"wrote {f}")
        print("the text blocks: run `python scripts/docnumbers.py --write` (generator `robustness`)")
    else:
        print(block(data))
    return 0


if __name__ == "__main__":
    sys.exit(main())
