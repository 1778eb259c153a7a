"""Markdown summary of the comparison: trajectory times, convergence orders, statistics with error bars, verdicts, softness."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from linkage.compare import statistics as stat


def _pm(v: dict[str, float], digits: int = 4) -> str:
    val, err = v["value"], v["err"]
    if err is None or not math.isfinite(err):
        return f"{val:.{digits}g}"
    return f"{val:.{digits}g} ± {err:.2g}"


def _title(c: dict[str, Any]) -> str:
    from linkage.figures import params_text

    return params_text({"torque": c["torque"], "mu": c["mu"], "nu": c["nu"]})


def trajectory_section(out: dict[str, Any]) -> list[str]:
    """Lines: times to reach each tolerance, per pair of models."""
    tr = out["trajectory"]
    tols = list(next(iter(tr["time_to_tol"].values())))
    lines = [f"Same initial point, horizon T = {tr['T']:g}; time at which the distance in (θ, θ̇) "
             "first reaches each tolerance (— = not within T):", "",
             f"| pair | distance at t = 0 | at t = {min(10.0, tr['T']):g} | " + " | ".join(f"t(tol = {t})" for t in tols) + " |",
             "|---|---|---|" + "---|" * len(tols)]
    for k, d in tr["time_to_tol"].items():
        cells = ["—" if d[t] is None else f"{d[t]:.1f}" for t in tols]
        lines.append(f"| {k} | {tr['distance_at_0'][k]:.2g} | {tr['distance_at_10'][k]:.2g} | "
                     + " | ".join(cells) + " |")
    return lines


def convergence_section(out: dict[str, Any]) -> list[str]:
    """Lines: the convergence table (errors per value, observed and expected orders, prefactor)."""
    lines = ["| study | what it isolates | parameter (values) | error | observed order | e = C v^p: C | expected |",
             "|---|---|---|---|---|---|---|"]
    for name, c in out["convergence"].items():
        vals = ", ".join(f"{v:g}" for v in c["values"])
        what = ("max \\|Δθ\\| to " if c.get("metric") == "theta" else "late max distance to ") + f"{c['reference']}: "
        lines.append(f"| {name} | {c.get('component') or ''} | {c['parameter']} ({vals}) | {what}"
                     + ", ".join(f"{e:.2g}" for e in c["error"])
                     + f" | {c['order']:.2f} | {c.get('prefactor', float('nan')):.2g} | {c['expected']:g} |")
    return lines


def models_section(out: dict[str, Any]) -> list[str]:
    """Lines: each statistic of each model with its error bar."""
    keys = [k for k in stat.SCALARS]
    lines = ["| model | " + " | ".join(keys) + " | phi_min |", "|---|" + "---|" * (len(keys) + 1)]
    for lab, m in out["models"].items():
        lines.append(f"| {lab} | " + " | ".join(_pm(m[k]) if k in m else "" for k in keys)
                     + f" | {m['phi_min']:.3f} |")
    return lines


def comparisons_section(out: dict[str, Any]) -> list[str]:
    """Lines: per pair, the verdict and the p-values of the distribution and spectrum tests."""
    lines = ["| pair | verdict (Holm, 5 %) | max \\|z\\| (scalars) | p: hist cos θ1 | p: hist φ | "
             "p: spectrum cos θ1 | p: spectrum θ̇1 |", "|---|---|---|---|---|---|---|"]
    for k, c in out["comparisons"].items():
        t = c["tests"]
        zs = [abs(t[s]["z"]) for s in stat.SCALARS if s in t and t[s].get("z") is not None]
        verdict = "agree" if c["agree"] else "differ: " + ", ".join(c["rejected"])
        ps = [t.get(n, {}).get("p_value") for n in ("hist_cos_theta1", "hist_phi", "spectrum_cos_theta1",
                                                     "spectrum_theta_dot1")]
        lines.append(f"| {k} | {verdict} | {max(zs) if zs else float('nan'):.2f} | "
                     + " | ".join("" if p is None else f"{p:.3g}" for p in ps) + " |")
    rd = out["r_dependence"]
    lines += ["", "r at and below which the model matches the hinge limit within the error bars (all tests, "
              "Holm): " + ", ".join(f"{f}: {'none of the sweep' if d['r_match'] is None else d['r_match']}"
                                   for f, d in rd.items()) + ". Each test alone:", "",
              "| test | " + " | ".join(rd) + " |", "|---|" + "---|" * len(rd)]
    names = sorted(set.union(*(set(d.get("r_match_by_test", {})) for d in rd.values())))
    for k in names:
        cells = []
        for d in rd.values():
            v = d.get("r_match_by_test", {}).get(k, "n/a")
            cells.append("none" if v is None else f"{v:g}" if isinstance(v, float) else str(v))
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    return lines


def softness_section(out: dict[str, Any]) -> list[str]:
    """Lines: the softness sweep table (both series) and the potential model beside it."""
    sf = out["softness"]
    lines = ["| solref (τ, ζ) | regulariser (slowest mode's impedance) | timestep | rms 3\\|F\\|/r | max gap / R | "
             "λ1 | λ2 | λ3 | λ4 | λ5 (closure) | φ_min | φ 1 % |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    order = {"damped": 0, "spring": 1, "calibrated": 2}
    for p in sorted(sf["points"], key=lambda p: (order[p.get("series", "damped")], p["tau"])):
        e = p["exponents"]
        s = p["stderr"]
        sm = p.get("slow_mode") or {}
        reg = "calibrated" if p.get("series") == "calibrated" else "MuJoCo"
        reg += f" ({sm['impedance']:.3g})" if sm.get("impedance") is not None else ""
        lines.append(f"| ({p['tau']:g}, {p['dampratio']:.3g}) | {reg} | {p['timestep']:g} | "
                     f"{p['residual_G_rms']:.2g} | "
                     f"{p['gap_max']:.2g} | " + " | ".join(f"{e[i]:.3f} ± {s[i]:.3f}" for i in range(4))
                     + f" | {e[4]:.3g} | {p['phi_min']:.3f} | {p['phi_q01']:.3f} |")
    for f in sf.get("failed", []):
        lines.append(f"| ({f['solref'][0]:g}, {f['solref'][1]:.3g}) | {f.get('series', '')} | — | loops came "
                     f"apart: {f['error'][:80]}… | | | | | | | | |")
    pot = sf["potential"]
    e, s = pot["exponents"], pot["stderr"]
    lines.append(f"| potential (21) | — | — | {pot['residual_G_rms']:.2g} (rms \\|G\\|) | — | "
                 + " | ".join(f"{e[i]:.3f} ± {s[i]:.3f}" for i in range(4))
                 + f" | {e[4]:.3g} | {pot['phi_min']:.3f} | {pot['phi_q01']:.3f} |")
    return lines


def case_markdown(out: dict[str, Any]) -> list[str]:
    """All sections of one case."""
    lines = [f"## {_title(out['case'])} (preset {out['preset']})", ""]
    if "trajectory" in out:
        lines += ["### Trajectory agreement", "", *trajectory_section(out), ""]
    if "convergence" in out:
        lines += ["### Convergence", "", *convergence_section(out), ""]
    if "models" in out:
        lines += ["### Statistics (value ± standard error)", "", *models_section(out), ""]
        lines += ["### Two-sample tests", "", *comparisons_section(out), ""]
    if "softness" in out:
        lines += ["### Softness of the loop closure", "", *softness_section(out), ""]
    v = out["verdicts"]
    lines += ["### Verdicts", ""]
    if "orders" in v:
        lines.append("- observed orders: " + ", ".join(f"{k} {o['observed']:.2f} (expected {o['expected']:g})"
                                                       for k, o in v["orders"].items()))
    if "agreement" in v:
        lines += [f"- {k}: {a}" for k, a in v["agreement"].items()]
        lines.append("- r_match: " + ", ".join(f"{f} {r}" for f, r in v["r_match"].items()))
    if "softness" in v:
        lines.append(f"- softness: {v['softness']}")
    if "softness_calibrated" in v:
        lines.append(f"- softness, calibrated regulariser: {v['softness_calibrated']}")
    return [*lines, ""]


def write_summary(raws: list[dict[str, Any]], outs: list[dict[str, Any]], path: Path) -> Path:
    """Write the Markdown summary of the cases ``outs`` (compact results) to ``path``; returns it.

    It shows the figures of ``raws`` (:func:`linkage.compare.figures.planned`) that exist beside
    ``path``, and only those: a comparison without some parts (e.g. the quick one) has fewer.
    """
    from linkage.compare.figures import planned

    path = Path(path)
    figs = [f for f in planned(raws) if (path.parent / f).exists()]
    lines = ["# Twin versus reduced equations: comparison summary", ""]
    if figs:
        lines += ["Figures beside this file: " + ", ".join(f"[{f}]({f})" for f in figs) + ".", ""]
        for f in figs:
            lines += [f"![{Path(f).stem}]({f})", ""]
    else:
        lines += ["No figures were written beside this file.", ""]
    for out in outs:
        lines += case_markdown(out)
    path.write_text("\n".join(lines))
    return path
