"""The generated numbers of docs/compare.md and the README's comparison section, from ``compare_full.json``.

A plugin of ``scripts/docnumbers.py``: each function of ``GENERATORS`` takes the results folder
(``docs/results/``) and returns the Markdown of its block. The results file is the JSON of the full
study (:func:`linkage.compare.study.run_paper_study`, ``{"cases": [compact(case), ...], ...}``)::

    .venv/bin/linkage compare --paper --full --out out/compare-full --json > docs/results/compare_full.json

Every table is built from whatever cases, labels, r values and studies the file holds; a file
without a part a table needs is refused with an error naming that command.
"""

from __future__ import annotations

import ast
import functools
import json
import math
import sys
from collections.abc import Callable
from pathlib import Path

#: The command that writes the results file.
COMMAND = (".venv/bin/linkage compare --paper --full --out out/compare-full --json "
           "> docs/results/compare_full.json")
FILE = "compare_full.json"
#: Readable names of the two-sample tests.
TESTS = {"W_mean": "⟨W⟩", "W_std": "std W", "lambda1": "λ1", "lambda2": "λ2", "lambda3": "λ3",
         "lambda4": "λ4", "phi_mean": "⟨φ⟩", "hist_cos_theta1": "cos θ1 hist.", "hist_phi": "φ hist.",
         "spectrum_cos_theta1": "cos θ1 spectrum", "spectrum_theta_dot1": "θ̇1 spectrum"}
#: The trajectory pairs, in the order of the table: (first model, second model, what it measures).
PAIRS = (("twin", "massive", "the engine"), ("massive", "exact", "the rods' inertia"),
         ("twin", "exact", "engine and rods"), ("exact", "hinge", "the pin radius"),
         ("twin", "hinge", "everything"))
SERIES = {"damped": "MuJoCo, ζ = 1", "spring": "MuJoCo, ζ = 1/τ", "calibrated": "calibrated, ζ = 1"}


@functools.cache
def _pm_of_docnumbers() -> Callable[..., str]:
    """The rounding ``pm`` of ``scripts/docnumbers.py``, the module that loads this plugin.

    Taken from that module when it is loaded under its name or as ``__main__``; otherwise its
    definition alone is compiled from the file's source, so that loading it does not load every
    plugin again (it needs only ``math``).
    """
    path = Path(__file__).resolve().parent / "docnumbers.py"
    for mod in (sys.modules.get("__main__"), sys.modules.get("docnumbers")):
        f = getattr(mod, "__file__", None)
        if f and Path(f).resolve() == path and callable(getattr(mod, "pm", None)):
            return mod.pm
    source = path.read_text()
    fn = next((n for n in ast.parse(source).body if isinstance(n, ast.FunctionDef) and n.name == "pm"), None)
    if fn is None:
        raise ImportError(f"{path} defines no function pm")
    ns: dict = {"math": math}
    exec(compile("from __future__ import annotations\n" + ast.get_source_segment(source, fn), str(path), "exec"), ns)
    return ns["pm"]


def pm(x: float, err: float, digits: int | None = None) -> str:
    """``x ± err`` with the rounding of ``scripts/docnumbers.py``."""
    return _pm_of_docnumbers()(x, err, digits)


def load(folder: Path) -> dict:
    """The study's results ``folder/compare_full.json``; ``FileNotFoundError`` naming the command that writes it."""
    path = Path(folder) / FILE
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `{COMMAND}`")
    data = json.loads(path.read_text())
    if not isinstance(data, dict) or not data.get("cases"):
        raise ValueError(f"{path} holds no cases: it is not the output of `{COMMAND}`")
    return data


def cases(folder: Path, *parts: str) -> list[dict]:
    """The cases of the study, each holding every one of ``parts``; ``ValueError`` naming the command if one lacks a part."""
    data = load(folder)
    for part in parts:
        lacking = [title(c["case"]) for c in data["cases"] if part not in c]
        if lacking:
            raise ValueError(f"{Path(folder) / FILE} has no {part!r} part for {', '.join(lacking)}: "
                             f"rerun `{COMMAND}` (all parts)")
    return data["cases"]


def title(case: dict) -> str:
    """A case as ``energy μ = 0.12``."""
    return f"{case['torque']} μ = {case['mu']:g}"


def _minus(s: str) -> str:
    return s.replace("-", "−")


def sig(x: float | None, n: int = 2) -> str:
    """``x`` to ``n`` significant digits (``1.8e−4``, ``0.044``, ``26``, ``6700``); ``—`` for None or NaN."""
    if x is None or not math.isfinite(x):
        return "—"
    if x == 0:
        return "0"
    if abs(x) < 1e-2 or abs(x) >= 1e6:
        m, e = f"{x:.{n - 1}e}".split("e")
        return _minus(f"{m}e{int(e)}")
    x = float(f"{x:.{n - 1}e}")  # rounded first, so that 9.99 -> 10 counts its digits right
    k = math.floor(math.log10(abs(x)))
    return _minus(f"{x:.{max(0, n - 1 - k)}f}")


def val(d: dict | None) -> str:
    """A ``{"value", "err"}`` statistic as ``value ± err`` (``(m ± e)e−k`` for small values)."""
    if d is None or d.get("value") is None:
        return "—"
    x, e = d["value"], d.get("err")
    if e is None or not math.isfinite(e) or e <= 0:
        return sig(x, 4) + " (no error bar)"
    if x != 0 and e < 1e-4 * abs(x):  # an error far below the value: the value to 4 places, the error's size
        return pm(x, e, 4) if abs(x) >= 1e-3 else _minus(f"{x:.3e} ± {e:.0e}")
    if x != 0 and abs(x) < 1e-3 and e < abs(x):
        k = math.floor(math.log10(abs(x)))
        return f"({pm(x / 10 ** k, e / 10 ** k)})e{_minus(str(k))}"
    return pm(x, e)


def _parse(label: str) -> tuple[str, float | None]:
    """(model, r) of a label such as ``"twin r=0.1"`` or ``"hinge"``."""
    parts = label.split()
    r = next((float(p[2:]) for p in parts if p.startswith("r=")), None)
    return parts[0], r


def _pair(key: str) -> tuple[str, str, float | None]:
    """(model a, model b, r) of a pair key ``"twin r=0.1 vs exact r=0.1"``."""
    a, b = key.split(" vs ")
    (ma, ra), (mb, rb) = _parse(a), _parse(b)
    return ma, mb, ra if ra is not None else rb


def _rs(keys) -> list[float]:
    """The r values of the pair keys, largest first."""
    return sorted({_pair(k)[2] for k in keys if _pair(k)[2] is not None}, reverse=True)


def _join(xs) -> str:
    return " / ".join(xs)


def trajectory(folder: Path) -> str:
    """docs/compare.md's trajectory table: distance at t = 0 and 10 and times to each tolerance, per case and pair."""
    cs = cases(folder, "trajectory")
    tols = list(next(iter(cs[0]["trajectory"]["time_to_tol"].values())))
    t10 = min(10.0, *(c["trajectory"]["T"] for c in cs))
    rows = [f"| case | pair (what it measures) | r | distance at t = 0 | at t = {t10:g} | "
            + " | ".join(f"t({sig(float(t), 1)})" for t in tols) + " |", "|---" * (5 + len(tols)) + "|"]
    for c in cs:
        tr = c["trajectory"]
        for a, b, what in PAIRS:
            keys = {_pair(k)[2]: k for k in tr["time_to_tol"] if _pair(k)[:2] == (a, b)}
            rs = sorted(keys, reverse=True)
            if not rs:
                continue
            cells = [_join(sig(tr["distance_at_0"][keys[r]]) for r in rs),
                     _join(sig(tr["distance_at_10"][keys[r]]) for r in rs)]
            cells += [_join(sig(tr["time_to_tol"][keys[r]][t], 3) for r in rs) for t in tols]
            rows.append(f"| {title(c['case'])} | {a}–{b} ({what}) | {_join(f'{r:g}' for r in rs)} | "
                        + " | ".join(cells) + " |")
    horizon = ", ".join(sorted({f"{c['trajectory']['T']:g}" for c in cs}))
    return ("\n".join(rows) + f"\n\n(Horizon T = {horizon} time units; — = not reached within it; "
            "distance in (θ, θ̇), angles mod 2π.)\n")


def _conv_table(cs: list[dict]) -> tuple[list[str], list[str]]:
    studies = list(cs[0]["convergence"])
    head = ("| study | what it isolates | swept: coarse … fine | "
            + " | ".join(f"order: {title(c['case'])}" for c in cs) + " | expected |")
    rows = [head, "|---" * (4 + len(cs)) + "|"]
    for s in studies:
        c0 = cs[0]["convergence"][s]
        v = c0["values"]
        orders = [f"{c['convergence'][s]['order']:.3f}" if s in c["convergence"] else "—" for c in cs]
        rows.append(f"| `{s}` | {c0.get('component') or ''}; against {c0['reference']} | "
                    f"{c0['parameter']}: {v[0]:g} … {v[-1]:g} ({len(v)} values) | "
                    + " | ".join(orders) + f" | {c0['expected']:g} |")
    return rows, studies


def convergence(folder: Path) -> str:
    """docs/compare.md's convergence tables: orders per study and case; errors, pairwise orders and C of e = C v^p."""
    cs = cases(folder, "convergence")
    rows, studies = _conv_table(cs)
    rows += ["", "Errors coarse → fine, the range of the pairwise orders of neighbouring values and the "
             "prefactor C of the fit e = C v^p:", "",
             "| study | " + " | ".join(title(c["case"]) for c in cs) + " |", "|---" * (1 + len(cs)) + "|"]
    for s in studies:
        cells = []
        for c in cs:
            d = c["convergence"].get(s)
            if d is None:
                cells.append("—")
                continue
            pw = [p for p in d["pairwise"] if p is not None and math.isfinite(p)]
            rng = f"{min(pw):.2f}–{max(pw):.2f}" if pw else "—"
            cells.append(f"{sig(d['error'][0])} … {sig(d['error'][-1])}; pairwise {rng}; "
                         f"C = {sig(d['prefactor'])}")
        rows.append(f"| `{s}` | " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def leak(folder: Path) -> str:
    """The leak and compliance prefactors (e = C τ^p) of each case and their ratio, for the convergence prose."""
    cs = [c for c in cases(folder, "convergence") if {"solref", "solref_calibrated"} <= set(c["convergence"])]
    if not cs:
        raise ValueError(f"{Path(folder) / FILE} has no solref studies: rerun `{COMMAND}`")
    rows = ["| case | leak: `solref` | compliance: `solref_calibrated` | leak / compliance over the τ sweep | "
            "`timestep_tied`, per τ (τ = 2·dt) | `timestep_tied_calibrated`, per τ |", "|---|---|---|---|---|---|"]

    def law(d: dict, per_tau: bool = False) -> str:
        # e = C dt^p with tau = 2 dt is C / 2^p tau^p
        if d.get("prefactor") is None or d.get("order") is None:
            return "—"
        c = d["prefactor"] / 2 ** d["order"] if per_tau else d["prefactor"]
        return f"e = {sig(c, 3)} τ^{d['order']:.2f}"

    for c in cs:
        cv = c["convergence"]
        ratio = [x / y for x, y in zip(cv["solref"]["error"], cv["solref_calibrated"]["error"]) if x and y]
        lo, hi = sig(min(ratio)), sig(max(ratio))
        tied = [law(cv[k], True) if k in cv else "—" for k in ("timestep_tied", "timestep_tied_calibrated")]
        rows.append(f"| {title(c['case'])} | {law(cv['solref'])} | {law(cv['solref_calibrated'])} | "
                    f"{lo if lo == hi else f'{lo}–{hi}'} | " + " | ".join(tied) + " |")
    return "\n".join(rows) + "\n"


def _models(c: dict) -> list[tuple[str, dict]]:
    order = {"hinge": 0, "exact": 1, "massive": 2, "twin": 3}
    return sorted(c["models"].items(), key=lambda kv: (order.get(_parse(kv[0])[0], 9),
                                                       -(_parse(kv[0])[1] or 0), kv[0]))


def statistics(folder: Path) -> str:
    """docs/compare.md's statistics table: every model of every case with its error bars."""
    cs = cases(folder, "models")
    keys = ("W_mean", "W_std", "lambda1", "lambda2", "lambda3", "lambda4", "phi_mean")
    rows = ["| case | model | " + " | ".join(TESTS[k] + (" (rad)" if k == "phi_mean" else "") for k in keys)
            + " | φ_min (rad) |", "|---" * (3 + len(keys)) + "|"]
    for c in cs:
        for i, (lab, m) in enumerate(_models(c)):
            rows.append(f"| {title(c['case']) if i == 0 else ''} | {lab} | "
                        + " | ".join(val(m.get(k)) for k in keys) + f" | {sig(m.get('phi_min'), 3)} |")
    lo = min((m["phi_min"], lab, title(c["case"])) for c in cs for lab, m in c["models"].items()
             if m.get("phi_min") is not None)
    return ("\n".join(rows) + f"\n\n(The smallest angle measured in any model: {lo[0]:.3f} rad "
            f"= {math.degrees(lo[0]):.1f}°, {lo[1]} at {lo[2]}.)\n")


def _verdict(cmp: dict) -> str:
    return "agree" if cmp["agree"] else "differ: " + ", ".join(TESTS.get(t, t) for t in cmp["rejected"])


def verdicts(folder: Path) -> str:
    """docs/compare.md's verdict table: per pair and case, agree or the tests that differ (Holm, 5 %)."""
    cs = cases(folder, "comparisons")
    order = {"twin": 0, "massive": 1, "exact": 2}
    keys = sorted({k for c in cs for k in c["comparisons"]},
                  key=lambda k: (_pair(k)[1] == "hinge", order.get(_pair(k)[0], 9), -(_pair(k)[2] or 0), k))
    rows = ["| pair | " + " | ".join(title(c["case"]) for c in cs) + " |", "|---" * (1 + len(cs)) + "|"]
    for k in keys:
        rows.append(f"| {k} | " + " | ".join(_verdict(c["comparisons"][k]) if k in c["comparisons"] else "—"
                                            for c in cs) + " |")
    return "\n".join(rows) + "\n"


def rdependence(folder: Path) -> str:
    """docs/compare.md's r-dependence: r_match overall and by test, and the W1 distance of cos θ1 to the hinge per r."""
    cs = cases(folder, "r_dependence", "comparisons")
    rows = ["| case | model | r of the sweep | r_match (all tests, Holm) | tests that limit it: r_match of each | "
            "W1(cos θ1) to the hinge, per r |", "|---|---|---|---|---|---|"]
    for c in cs:
        for fam, d in c["r_dependence"].items():
            if not d["r"]:
                continue
            rs = sorted(d["r"], reverse=True)
            rm = "none" if d["r_match"] is None else f"≤ {d['r_match']:g}"
            lim = [f"{TESTS.get(t, t)} {'none' if v is None else f'≤ {v:g}'}"
                   for t, v in sorted(d["r_match_by_test"].items()) if v is None or v < rs[0]]
            w1 = []
            for r in rs:
                key = next((k for k in c["comparisons"] if _pair(k) == (fam, "hinge", r)), None)
                t = c["comparisons"][key]["tests"].get("hist_cos_theta1", {}) if key else {}
                w1.append(sig(t.get("wasserstein")))
            rows.append(f"| {title(c['case'])} | {fam} | {_join(f'{r:g}' for r in rs)} | {rm} | "
                        f"{', '.join(lim) or 'none: every test matches at every r'} | {_join(w1)} |")
    return "\n".join(rows) + "\n"


def _loglog_slope(rs: list[float], ys: list[dict]) -> str:
    """Least-squares slope of log y against log r; "—" unless every y is resolved (above 2 error bars)."""
    if any(not (y["value"] > 2 * (y.get("err") or 0.0)) for y in ys):
        return "— (not resolved)"
    pts = [(math.log(r), math.log(y["value"])) for r, y in zip(rs, ys)]
    if len(pts) < 2:
        return "—"
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    return f"{sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x, _ in pts):.2f}"


def _ratio(d: dict, w: float) -> dict:
    """``d`` / ``w`` for a ``{"value", "err"}`` statistic (``w`` with a negligible error)."""
    return {"value": d["value"] / w, "err": None if d.get("err") is None else d["err"] / w}


def energy_law(folder: Path) -> str:
    """The energy-law quantities: std W / ⟨W⟩ and λ4 + 2μ per model and r, with their errors and log-log slopes in r."""
    cs = [c for c in cases(folder, "models") if c["case"]["torque"] == "energy"]
    if not cs:
        raise ValueError(f"{Path(folder) / FILE} has no energy-law case: rerun `{COMMAND}`")
    rows = ["| case | model | r | std W / ⟨W⟩ | slope in r | λ4 + 2μ | slope in r |", "|---|---|---|---|---|---|---|"]
    for c in cs:
        mu = c["case"]["mu"]
        for fam in ("hinge", "exact", "massive", "twin"):
            ms = sorted(((_parse(lab)[1], m) for lab, m in c["models"].items() if _parse(lab)[0] == fam),
                        key=lambda x: -(x[0] or 0))
            if not ms:
                continue
            rel = [_ratio(m["W_std"], m["W_mean"]["value"]) for _, m in ms]
            l4 = [{"value": m["lambda4"]["value"] + 2 * mu, "err": m["lambda4"]["err"]} for _, m in ms]
            rs = [r for r, _ in ms]
            slopes = (["—", "—"] if rs[0] is None else
                      [_loglog_slope(rs, rel), _loglog_slope(rs, l4)])
            rows.append(f"| {title(c['case'])} | {fam} | {'—' if rs[0] is None else _join(f'{r:g}' for r in rs)} | "
                        f"{_join(val(x) for x in rel)} | {slopes[0]} | {_join(val(x) for x in l4)} | {slopes[1]} |")
    return "\n".join(rows) + "\n"


def _bold(phi: float, threshold: float) -> str:
    return f"**{phi:.3f}**" if phi < threshold else f"{phi:.3f}"


def _soft_row(c: str, series: str, pts: list[dict], phi_hyperbolic: float) -> str:
    e = [p["exponents"] for p in pts]
    s = [p["stderr"] for p in pts]
    phi = ", ".join(_bold(p["phi_min"], phi_hyperbolic) for p in pts)
    if len(pts) == 1:
        lam = [val({"value": e[0][i], "err": s[0][i]}) for i in (0, 2, 3)]
        return (f"| {c} | {series} | {pts[0]['tau']:g} | {sig(pts[0]['residual_G_rms'])} | " + " | ".join(lam)
                + f" | {sig(pts[0]['constraint_exponent'], 3)} | {phi} |")

    def rng(xs, f=lambda x: sig(x, 3)):
        return f"{f(min(xs))} … {f(max(xs))}"

    lam = [f"{rng([x[i] for x in e])} (± ≤ {sig(max(x[i] for x in s))})" for i in (0, 2, 3)]
    return (f"| {c} | {series} | {pts[0]['tau']:g} … {pts[-1]['tau']:g} ({len(pts)} points) | "
            f"{sig(pts[0]['residual_G_rms'])} … {sig(pts[-1]['residual_G_rms'])} | " + " | ".join(lam)
            + f" | {sig(pts[0]['constraint_exponent'], 3)} … {sig(pts[-1]['constraint_exponent'], 3)} | "
            f"{rng([p['phi_min'] for p in pts], lambda x: f'{x:.3f}')} |")


def softness(folder: Path) -> str:
    """docs/compare.md's softness table: each series condensed (hyperbolic runs as ranges, the rest point by point)."""
    data = load(folder)
    phi_hyp = _linkage().compare.softness.PHI_HYPERBOLIC
    cs = [c for c in data["cases"] if "softness" in c]
    if not cs:
        raise ValueError(f"{Path(folder) / FILE} has no 'softness' part: rerun `{COMMAND}`")
    rows = ["| case | series | solref τ | rms 3\\|F\\|/r | λ1 | λ3 | λ4 | closure exponent | φ_min (rad) |",
            "|---|---|---|---|---|---|---|---|---|"]
    notes = []
    for c in cs:
        sf, t = c["softness"], title(c["case"])
        for name, lab in SERIES.items():
            pts = sorted((p for p in sf["points"] if p["series"] == name), key=lambda p: p["tau"])
            run: list[dict] = []
            for p in pts:  # consecutive hyperbolic points as one range row, the others one by one
                if p["phi_min"] >= phi_hyp:
                    run.append(p)
                    continue
                if run:
                    rows.append(_soft_row(t, lab, run, phi_hyp))
                    run = []
                rows.append(_soft_row(t, lab, [p], phi_hyp))
            if run:
                rows.append(_soft_row(t, lab, run, phi_hyp))
        pot = sf["potential"]
        e, s = pot["exponents"], pot["stderr"]
        rows.append(f"| {t} | potential (21) | — | {sig(pot['residual_G_rms'])} (\\|G\\|) | "
                    + " | ".join(val({"value": e[i], "err": s[i]}) for i in (0, 2, 3))
                    + f" | (λ5 = {sig(e[4], 3)}) | {_bold(pot['phi_min'], phi_hyp)} |")
        w = c.get("models", {}).get("hinge", {}).get("W_mean")
        rate = ""
        if w and w["value"] > 0:
            k = math.sqrt(2 * w["value"] / 3)  # d sqrt(2W/3) / dW = 1 / (3 sqrt(2W/3))
            rate = f" The disks' rate √(2⟨W⟩/3) (hinge ⟨W⟩) is {val({'value': k, 'err': w['err'] / (3 * k)})}"
            for key, lab in (("tau_break", "MuJoCo's"), ("tau_break_calibrated", "the calibrated")):
                tb = sf["answer"].get(key)
                if tb:
                    rate += f"; {lab} closure first loses hyperbolicity at τ = {tb:g}, τ·√(2⟨W⟩/3) = {sig(tb * k)}"
            rate += "."
        v = c["verdicts"]
        notes.append(f"*{t}:* {v.get('softness', '')}." + (f" {v['softness_calibrated']}." if
                                                           v.get("softness_calibrated") else "") + rate)
        notes += [f"*{t}:* solref {f['solref']} ({f['series']}): the loops came apart." for f in sf.get("failed", [])]
    return ("\n".join(rows) + f"\n\n(Bold: φ_min below {phi_hyp:g} rad. Ranges give the smallest and "
            "largest value over the points, ± ≤ the largest error bar.)\n\n" + "\n\n".join(notes) + "\n")


def _linkage():
    """The project's ``linkage`` package (the repository root on ``sys.path``)."""
    root = str(Path(__file__).resolve().parents[1])
    if root not in sys.path:
        sys.path.insert(0, root)
    import linkage.catalog
    import linkage.compare.softness

    return linkage


def _default_r(labels) -> float | None:
    """The twin's default pin radius if the study ran it, else the largest twin r."""
    r0 = _linkage().catalog.R_PIN_DEFAULT

    rs = sorted({r for lab in labels for m, r in [_parse(lab)] if m == "twin" and r is not None})
    return r0 if r0 in rs else (rs[-1] if rs else None)


def readme(folder: Path) -> str:
    """The README's comparison block: the orders (range over the cases) and, at the twin's default r, verdicts and λ1."""
    cs = cases(folder, "convergence")
    rows = ["| study: what it isolates | observed order (over the cases) | expected |", "|---|---|---|"]
    for s in cs[0]["convergence"]:
        o = [c["convergence"][s]["order"] for c in cs if s in c["convergence"]]
        c0 = cs[0]["convergence"][s]
        rng = f"{min(o):.3f}" if max(o) - min(o) < 5e-4 else f"{min(o):.3f}–{max(o):.3f}"
        rows.append(f"| `{s}`: {c0.get('component') or ''}, against {c0['reference']} | {rng} | "
                    f"{c0['expected']:g} |")
    cs = cases(folder, "comparisons", "models")
    r = _default_r(next(iter(cs))["models"])
    tw, ms, ex = (f"{m} r={r:g}" for m in ("twin", "massive", "exact"))
    pairs = [f"{tw} vs {ms}", f"{ms} vs {ex}", f"{tw} vs {ex}", f"{tw} vs hinge"]
    rows += ["", "| pair (Holm, 5 %) | " + " | ".join(title(c["case"]) for c in cs) + " |",
             "|---" * (1 + len(cs)) + "|"]
    for k in pairs:
        rows.append(f"| {k} | " + " | ".join(_verdict(c["comparisons"][k]) if k in c["comparisons"] else "—"
                                            for c in cs) + " |")
    for lab in ("hinge", ex, ms, tw):
        rows.append(f"| λ1, {lab} | " + " | ".join(val(c["models"].get(lab, {}).get("lambda1"))
                                                   for c in cs) + " |")
    return "\n".join(rows) + "\n"


def softness_verdicts(folder: Path) -> str:
    """The README's softness answer: the study's verdict on each case of the sweep, both regularisers."""
    cs = [c for c in load(folder)["cases"] if "softness" in c]
    if not cs:
        raise ValueError(f"{Path(folder) / FILE} has no 'softness' part: rerun `{COMMAND}`")
    lines = []
    for c in cs:
        v = c["verdicts"]
        lines.append(f"- {title(c['case'])}: MuJoCo's regulariser: {v.get('softness', 'not measured')}"
                     + (f"; {v['softness_calibrated']}" if v.get("softness_calibrated") else "") + ".")
    return "\n".join(lines) + "\n"


#: Every generator, by block name.
GENERATORS: dict[str, Callable[[Path], str]] = {
    "compare-trajectory": trajectory,
    "compare-convergence": convergence,
    "compare-leak": leak,
    "compare-statistics": statistics,
    "compare-verdicts": verdicts,
    "compare-rdependence": rdependence,
    "compare-energy-law": energy_law,
    "compare-softness": softness,
    "compare-readme": readme,
    "compare-readme-softness": softness_verdicts,
}
