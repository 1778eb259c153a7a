"""The generated numbers of docs/massive.md, docs/systems.md and models/triple_linkage/README.md.

A plugin of ``scripts/docnumbers.py``: each function of ``GENERATORS`` takes the results folder
(``docs/results/``) and returns the Markdown of its block. The results files and what writes them:

- ``huntmackay_full.json``, ``huntmackay_quick.json``: the report's (r, m) map, ``linkage report
  [--full] --only huntmackay --out DIR`` then ``scripts/docresults_massive.py --from-report DIR``;
- ``massive_checks.json``: the cheap reruns of ``scripts/docresults_massive.py``, one entry per part.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

MAKE_CHECKS = ".venv/bin/python scripts/docresults_massive.py"
#: The command that writes each results file.
COMMANDS = {
    "massive_checks": MAKE_CHECKS,
    "twin_checks": ".venv/bin/python scripts/docresults_twin.py --only closure",
    "huntmackay_full": ".venv/bin/linkage report --full --only huntmackay --no-video --out out/hm_full "
                       f"&& {MAKE_CHECKS} --from-report out/hm_full",
    "huntmackay_quick": ".venv/bin/linkage report --only huntmackay --no-video --out out/hm_quick "
                        f"&& {MAKE_CHECKS} --from-report out/hm_quick",
}
#: Rod masses of the edge table (the values of the plain sweep of docs/massive.md).
EDGE_M = (0.0, 0.1, 0.2, 0.3)


def _load(folder: Path, name: str) -> dict:
    """The results file ``folder/NAME.json``; ``FileNotFoundError`` naming the command that writes it."""
    path = Path(folder) / f"{name}.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `{COMMANDS[name]}`")
    return json.loads(path.read_text())


def _part(folder: Path, name: str) -> dict:
    """One part of ``massive_checks.json``; ``KeyError`` naming the command that computes it."""
    parts = _load(folder, "massive_checks")["parts"]
    if name not in parts:
        raise KeyError(f"massive_checks.json has no part {name!r}: run `{MAKE_CHECKS} --only {name}`")
    return parts[name]


def _pm(x: float, err: float) -> str:
    """``x ± err`` rounded to the error's first two significant digits."""
    if not math.isfinite(err) or err <= 0:
        raise ValueError(f"a measured number needs a positive finite error bar, got {x} ± {err}")
    d = max(0, 1 - math.floor(math.log10(err)))
    return f"{x:.{d}f} ± {err:.{d}f}".replace("-", "−")


def _e(x: float, digits: int = 2) -> str:
    """``x`` as ``4.3e-5`` (``digits`` significant digits, no padded exponent)."""
    m, ex = f"{x:.{digits - 1}e}".split("e")
    return f"{m}e{int(ex)}"


def _run(meta: dict) -> str:
    """``date, load L at the start`` of a part's run."""
    return f"{meta['date'][:10]}, load {meta['load_start'][0]:.1f} on {meta['cpus']} cores"


def _src(meta: dict) -> str:
    """The parenthesis naming where a paragraph's numbers come from."""
    return f"(`scripts/docresults_massive.py --only {meta['command'].rsplit(' ', 1)[-1]}`, {_run(meta)})"


# --- docs/massive.md ---------------------------------------------------------------------------

def massive_rod_share(folder: Path) -> str:
    """The rods' share of the kinetic energy over 200 initial states, at r = 0.1 and 0.2."""
    p = _part(folder, "massive")
    a, b = p["rod_share_r0.1"], p["rod_share_r0.2"]
    return (f"The rods' share of the energy is O(m r²). At the defaults (m = 0.01, r = 0.1) it is "
            f"{_e(a['median'])} of the total in the median over the {a['n']} states `initial_state(0 … "
            f"{a['n'] - 1})` and at most {_e(a['max'])}; over every velocity direction at those points "
            f"(the twin's `rod_energy_bound`) at most {_e(a['max_over_directions'])}. At r = 0.2 the same "
            f"three are {_e(b['median'])}, {_e(b['max'])} and {_e(b['max_over_directions'])} "
            f"{_src(p['meta'])}.\n")


def massive_mlimit(folder: Path) -> str:
    """The distance to ``exact`` for light rods: linear in m."""
    p = _part(folder, "massive")
    s, n = p["mlimit_self"], p["mlimit_none"]
    ratios = np.array(s["dist"][2:]) / np.array(s["dist"][1:-1])
    return (f"For light rods the distance to `exact` is linear in m. Over {s['T']:g} time units at dt = "
            f"{s['dt']:g}, r = {s['r']:g}, from the same state, it is "
            + ", ".join(_e(v) for v in s["dist"][1:]) + " at m = "
            + ", ".join(_e(v, 1) for v in s["rod_mass"][1:]) + " for law (18) (ratio "
            + "–".join(sorted({f"{v:.4f}" for v in ratios})) + " per decade; the test holds 10 to 1e-4), and "
            f"{_e(s['dist'][0], 1)} at m = 1e-12 ({_e(n['dist'][0], 1)} without torque at W = 0.3; the test "
            f"holds < 1e-13; {_src(p['meta'])[1:-1]}).\n")


def massive_checks(folder: Path) -> str:
    """The table of the reduced model's checks: each test's bound and, where rerun, the measured value."""
    p = _part(folder, "massive")
    eo, sm = p["energy_order"], p["exponent_sum"]
    order = "; ".join(_e(v) for v in eo["err"]) + ": slopes " + ", ".join(f"{v:.2f}" for v in eo["slopes"])
    rows = [
        ("field against the (θ, φ) KKT formulation (3 laws, m up to 0.5, r up to 0.3, I ≠ 1)",
         "θ̈ and Λ = Σ F_k · u_k to 1e-13", "—"),
        ("Λ against a finite difference of F along the unconstrained motion", "1e-5 relative (the difference's accuracy)",
         "—"),
        (f"energy without torque, {eo['T']:g} time units, dt = "
         + " … ".join(f"{v:g}" for v in (eo["dt"][0], eo["dt"][-1])), "slopes 3.7 … 4.3, the last < 1e-10", order),
        (f"energy drift over {_e(p['energy_drift']['T'], 1)} time units at the default dt {p['energy_drift']['dt']:g} "
         "(slow)", "< 1e-9", _e(p["energy_drift"]["err"])),
        ("energy balance dE/dt = Σ M_k θ̇_k, laws (15) and (18), m = 0.05", "1e-8 relative", "—"),
        ("phase volume without torque, 10 time units: the canonical 2-form of (θ, p = M θ̇) on the physical "
         "space", "1e-7 relative; log det = boundary term to 1e-9", "—"),
        (f"sum of the 4 physical exponents, T = {sm['T']:g}, m = {sm['rod_mass']:g} (slow)", "< 2e-3",
         _e(sm["sum"])),
        ("Jacobian against Richardson differences; tangent map against differences of `advance`",
         "1e-11; 1e-7 relative", f"{_e(p['jacobian_vs_richardson'], 1)}; {_e(p['tangent_vs_differences'], 1)}"),
        ("residual max(\\|F\\|, \\|Ḟ\\|) over 1e5 steps (1e7 slow)", "< 1e-12", f"{_e(p['residual_1e5']['max'], 1)} "
         "(1e5 steps)"),
        ("the reduced systems' interface contract (`test_reduced_massive_interface.py`: the generic tests of "
         "`test_reduced_interface.py` and `test_reduced_tangent.py` run on three massive cases, W read as the "
         "total kinetic energy, F as the closure)", "passes", "—"),
    ]
    out = ["| check | the test holds | measured |", "|---|---|---|"]
    out += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(out) + f"\n\nMeasured: {_src(p['meta'])[1:-1]}; — where the test's bound is the statement.\n"


def massive_fidelity(folder: Path) -> str:
    """The twin against ``massive``: each fidelity test's bound beside the value measured."""
    p = _part(folder, "fidelity")
    c, c5, sh, pl = p["calibrated"], p["calibrated_5e-5"], p["shipped"], p["shipped_plain_lift"]
    ce, ch, cl = p["case_energy"], p["case_heavy"], p["case_light"]
    cons, ex = p["conservative"], p["to_exact"]["calibrated"]
    rows = [
        ("`regularizer=\"calibrated\"`, `dt=1e-4`, law (18)", "1e-10 (tangential velocity too; along ∇F 5e-8)",
         f"{_e(c['theta'])} (tangential velocity {_e(c['w_tangential'])}, along ∇F {_e(c['w_normal'])}); at dt = "
         f"5e-5 {_e(c5['theta'])} ({_e(c5['w_tangential'])}, {_e(c5['w_normal'])})"),
        ("shipped (dt 1e-3, MuJoCo's regulariser), law (18)", "2e-7",
         f"{_e(sh['theta'])} (with the plain lift {_e(pl['theta'])})"),
        ("calibrated, dt 1e-4: law (15) at μ = 0.12; r = 0.2 with rod mass 0.05, a = 0.02, I = 0.8; rod mass 1e-3 "
         "(slow)", "1e-10 each; shipped 2e-7 except at rod mass 1e-3, where MuJoCo's regulariser grows as 1/rod mass "
         "([twin.md](twin.md))",
         f"{_e(ce['calibrated'])}; {_e(ch['calibrated'])}; {_e(cl['calibrated'])}; shipped {_e(ce['shipped'])}; "
         f"{_e(ch['shipped'])}; {_e(cl['shipped'])}"),
        (f"calibrated, no torque at W = {cons['W']:g} (slow)", "1e-10 at dt = 5e-5, 2e-9 at dt = 1e-4",
         f"{_e(cons['dt_5e-5'])}; {_e(cons['dt_1e-4'])} ({_e(cons['dt_1e-4_t5'])} over the first 5 time units)"),
        ("for scale: the calibrated twin against `exact`", "more than 1e4 × the calibrated twin's distance to "
         "`massive` (the rods' inertia)", f"{_e(ex)} ({ex / c['theta']:.1e} ×)".replace("e+0", "e").replace("e+", "e")),
    ]
    out = ["| twin | the test holds max \\|Δθ\\| to | measured |", "|---|---|---|"]
    out += [f"| {a} | {b} | {v} |" for a, b, v in rows]
    s = p["shift_2pi"]
    return ("\n".join(out) + f"\n\n(Measured by {_src(p['meta'])[1:-1]}. The reference's own error, `massive` at dt = 5e-4 "
            f"against 1e-3, is {_e(p['reference_dt_5e-4'], 1)}; a start shifted by 2π in every angle moves the twin by "
            f"{_e(s['twin'], 1)} and `massive` by {_e(s['massive'], 1)}.)\n")


def massive_fidelity_tau(folder: Path) -> str:
    """What is left of the calibrated difference: the step and the closure's time constant."""
    p = _part(folder, "fidelity")
    f, t2 = p["tau_fixed"], p["tau_2dt"]
    a, b = f["dt=0.0001,tau=0.0002"], f["dt=5e-05,tau=0.0002"]
    soft, softer = f["dt=0.0001,tau=0.0004"], f["dt=0.0001,tau=0.001"]
    dts = sorted(t2, key=float, reverse=True)
    return (f"Against `massive` at dt = 5e-4 ({_src(p['meta'])[1:-1]}): at a fixed τ = 2e-4 halving the step cuts the "
            f"difference from {_e(a)} to {_e(b)} ({a / b:.1f}×; the slow test holds more than 3×); at dt = 1e-4 a softer "
            f"closure, τ = 4e-4, {'helps' if soft < a else 'does not help'} ({_e(soft)}) and a much softer one, "
            f"τ = 1e-3, {'hurts' if softer > a else 'does not hurt'} ({_e(softer)}), its compliance ~τ² dominating. "
            "At the default pairing τ = 2 dt the difference is " + ", ".join(
                f"{_e(t2[k])} at dt = {_e(float(k), 1)}" for k in dts) + ".\n")


def massive_cost(folder: Path) -> str:
    """CPU time per RK4 step of ``massive`` and ``exact``, plain and with 4 tangent vectors."""
    p = _part(folder, "cost")
    m, e = p["massive"], p["exact"]

    def t(d, k):
        return _pm(d[k], d[k.replace("_us", "_se")]) + " µs"

    return (f"Measured side by side ({_src(p['meta'])[1:-1]}; mean ± standard error over {m['repeats']} repeats): a step of "
            f"`massive` costs {t(m, 'plain_us')} against `exact`'s {t(e, 'plain_us')} "
            f"({m['plain_us'] / e['plain_us']:.1f}×), with 4 tangent vectors {t(m, 'tangent_us')} against "
            f"{t(e, 'tangent_us')} ({m['tangent_us'] / e['tangent_us']:.1f}×).\n")


# --- docs/massive.md: Hunt and MacKay's map ----------------------------------------------------

def _map(folder: Path, name: str) -> tuple[dict, dict]:
    """The results of a map and its arrays (numpy; angles in degrees)."""
    d = _load(folder, name)
    n = d["numbers"]
    a = {k: np.asarray(n[k], dtype=float) for k in ("r", "m", "kappa", "kappa_err", "lambda_sum")}
    for k in ("phi_min", "phi_q01", "phi_q01_err"):
        a[k] = np.degrees(np.asarray(n[k], dtype=float))
    a["hyp"] = np.asarray(n["hyperbolic"], dtype=bool)
    a["sep"] = math.degrees(n["phi_separated"])
    return d, a


def _values(v) -> str:
    """A grid axis as ``0.05 … 0.5 step 0.05`` when evenly spaced and long, else listed."""
    v = [float(x) for x in v]
    steps = np.diff(v)
    if len(v) > 4 and np.allclose(steps, steps[0]):
        return f"{v[0]:g} … {v[-1]:g} step {steps[0]:g}"
    return ", ".join(f"{x:g}" for x in v)


def _at(a: dict, i: int, j: int) -> str:
    return f"r = {a['r'][i]:g}, m = {a['m'][j]:g}"


def huntmackay_resolutions(folder: Path) -> str:
    """The table of the map's resolutions: grid, run lengths, cost of the recorded runs."""
    rows = ["| resolution | grid (r × m) | run lengths (after transient) | cost |", "|---|---|---|---|"]
    for name in ("huntmackay_quick", "huntmackay_full"):
        d = _load(folder, name)
        g = d["numbers"]["grid"]
        where = ("one in-process worker" if d["resolution"] != "full" else
                 f"{d['cpu_count']} worker processes, one per core")
        note = f", {d['note']}" if d.get("note") else ""
        load = (f"load average {d['load_avg'][0]:.1f} at its end" if d.get("load_avg") else "load not recorded")
        rows.append(f"| `--resolution {d['resolution']}` | r = {_values(g['r'])} × m = {_values(g['m'])} "
                    f"({len(g['r']) * len(g['m'])} points) | T = {g['T_lyap']:g} (κ), {g['T_angles']:g} "
                    f"(angles), transient {g['transient']:g} | {d['wall_s']:.0f} s wall on {d['cpu_count']} "
                    f"cores, {where}; {load} ({d['started'][:10]}{note}) |")
    return "\n".join(rows) + "\n"


def _group(a: dict, sel: np.ndarray) -> dict:
    """Mean of kappa over the points ``sel`` with its standard error, the scatter and the median error bar."""
    k, e = a["kappa"][sel], a["kappa_err"][sel]
    return {"n": k.size, "mean": k.mean(), "se": k.std(ddof=1) / math.sqrt(k.size), "sd": k.std(ddof=1),
            "err": float(np.median(e))}


def huntmackay_full(folder: Path) -> str:
    """What the full map shows: the margin, the edge and its unresolved boundary, kappa per region."""
    d, a = _map(folder, "huntmackay_full")
    r, m, phi, hyp, sep = a["r"], a["m"], a["phi_min"], a["hyp"], a["sep"]
    bad_rows = [i for i in range(r.size) if not hyp[i].all()]
    i0 = bad_rows[0]
    safe = np.broadcast_to(np.arange(r.size)[:, None] < i0, phi.shape)
    order = sorted(zip(phi[safe], *np.nonzero(safe), strict=True))
    (p1, i1, j1), (p2, _i2, _j2) = order[0], order[1]
    q = np.unravel_index(np.argmin(np.where(safe, a["phi_q01"], np.inf)), phi.shape)
    edge = ~safe
    closed = sorted(zip(phi[edge & ~hyp], *np.nonzero(edge & ~hyp), strict=True), key=lambda t: (t[1], t[2]))
    near = sorted(zip(phi[edge & hyp], *np.nonzero(edge & hyp), strict=True))
    n_pairs = len(d["numbers"]["boundary_pairs"])
    lo, hi = _group(a, np.broadcast_to(np.arange(r.size)[:, None] < i0 - 1, phi.shape)), _group(a, edge)
    sel = np.arange(r.size) < i0 - 1
    fit, cov = np.polyfit(np.tile(m, sel.sum()), a["kappa"][sel].ravel(), 1, cov=True)
    slope, slope_err = fit[0], math.sqrt(cov[0, 0])
    resolved = abs(slope) > 2 * slope_err
    diff_err = math.hypot(lo["se"], hi["se"])
    dr, dm = np.min(np.diff(r)), np.min(np.diff(m))
    return (
        f"* **Hyperbolic with a wide margin for r ≤ {r[i0 - 1]:g}.** At all {int(safe.sum())} points with "
        f"r ≤ {r[i0 - 1]:g}, for every rod mass in [{m[0]:g}, {m[-1]:g}], φ_min > {sep:g}°: the smallest is "
        f"{p1:.1f}° ({_at(a, i1, j1)}), the next {p2:.1f}°; the smallest 1 % quantile there is "
        f"{_pm(a['phi_q01'][q], a['phi_q01_err'][q])}° ({_at(a, *q)}).\n"
        f"* **The edge lies between r = {r[i0 - 1]:g} and {r[-1]:g}**, where the smallest angle closes "
        f"(φ_min ≤ {sep:g}°) at {len(closed)} of the {r.size * m.size} points ("
        + "; ".join(f"{p:.1f}° at {_at(a, i, j)}" for p, i, j in closed)
        + f"), with {', '.join(f'{p:.1f}°' for p, _, _ in near[:3])} at the next three ("
        + "; ".join(_at(a, i, j) for _, i, j in near[:3])
        + f") and {near[3][0]:.0f}–{near[-1][0]:.0f}° at the other {len(near) - 3}. Tangencies thus appear "
        f"from r = {r[i0]:g} on at some rod masses and not at others: {n_pairs} pairs of grid neighbours "
        f"differ in verdict, so the boundary is not resolved below the grid step (Δr = {dr:g}, Δm = {dm:g}). "
        f"φ_min is one run's minimum over {d['numbers']['grid']['T_angles']:g} time units; a longer run can "
        "only lower it, so a point marked hyperbolic near the edge may still have rarer near-tangencies.\n"
        f"* **κ = {_pm(lo['mean'], lo['se'])} for r ≤ {r[i0 - 2]:g}** (mean of {lo['n']} points ± its "
        f"standard error; their scatter {lo['sd']:.3f}, their error bars {lo['err']:.3f} in the median) — "
        f"the geodesic flow's 0.70 of the paper — **and {_pm(hi['mean'], hi['se'])} for r ≥ {r[i0]:g}** "
        f"({hi['n']} points, scatter {hi['sd']:.3f} against error bars {hi['err']:.3f}): the expansion rate "
        f"falls by {_pm(lo['mean'] - hi['mean'], diff_err)} where the angles close. "
        + (f"A linear fit over the rod mass at r ≤ {r[i0 - 2]:g} gives dκ/dm = {_pm(slope, slope_err)}: "
           + ("a dependence on the rod mass." if resolved else "no dependence on the rod mass is resolved."))
        + f"\n* The exponents sum to zero within {_e(np.nanmax(np.abs(a['lambda_sum'])))} at every point (the "
        "flow keeps phase volume).\n")


def huntmackay_quick(folder: Path) -> str:
    """The quick map against the full one at the points they share."""
    dq, q = _map(folder, "huntmackay_quick")
    _df, f = _map(folder, "huntmackay_full")
    ii = [int(np.argmin(np.abs(f["r"] - v))) for v in q["r"]]
    jj = [int(np.argmin(np.abs(f["m"] - v))) for v in q["m"]]
    fk, fe, fp = (f[k][np.ix_(ii, jj)] for k in ("kappa", "kappa_err", "phi_min"))
    z = (q["kappa"] - fk) / np.hypot(q["kappa_err"], fe)
    closed = [(q["phi_min"][i, j], i, j) for i, j in zip(*np.nonzero(~q["hyp"]), strict=True)]
    drop = np.unravel_index(np.argmax(q["phi_min"] - fp), fp.shape)
    g = dq["numbers"]["grid"]
    return (f"The quick map ({q['r'].size} × {q['m'].size}, {g['T_angles']:g} time units of angles) sees the "
            f"same picture coarsely: φ_min > {q['sep']:g}° at {int(q['hyp'].sum())} of {q['hyp'].size} points"
            + ("".join(f", {p:.1f}° at {_at(q, i, j)}" for p, i, j in closed))
            + f" (κ {np.min(q['kappa']):.3f} … {np.max(q['kappa']):.3f} ± {np.min(q['kappa_err']):.3f} … "
            f"{np.max(q['kappa_err']):.3f}). Against the full map at the same points, κ differs by "
            f"{np.sqrt(np.mean(z ** 2)):.1f} combined error bars (rms; 1 if the error bars of T = "
            f"{g['T_lyap']:g} were right). Its short angle runs miss rare near-tangencies: {_at(q, *drop)} "
            f"gives {q['phi_min'][drop]:.1f}° there, {fp[drop]:.1f}° over the full map's "
            f"{_df['numbers']['grid']['T_angles']:g} time units.\n")


def huntmackay_edge(folder: Path) -> str:
    """The edge r >= the first tangency at rod masses 0, 0.1, 0.2, 0.3, from the full map."""
    d, a = _map(folder, "huntmackay_full")
    i0 = next(i for i in range(a["r"].size) if not a["hyp"][i].all())
    ii = list(range(i0, a["r"].size))
    jj = [int(np.argmin(np.abs(a["m"] - v))) for v in EDGE_M]
    g = d["numbers"]["grid"]
    cmd = (f"`linkage sweep --system massive --torque none --W {d['numbers']['W']:g} --R 1 --param r --values "
           + ",".join(f"{a['r'][i]:g}" for i in ii) + f" --param2 rod_mass --values2 0:{EDGE_M[-1]:g}:"
           f"{EDGE_M[1]:g} --quantity angles --T {g['T_angles']:g} --transient {g['transient']:g} --out edge.nc`")
    rows = [f"The edge, from the full map (the plain sweep {cmd} reruns these points with the same settings "
            "and per-point seeds). φ_min in degrees (bold: φ_min ≤ "
            f"{a['sep']:g}°):", "", "| r \\ m | " + " | ".join(f"{v:g}" for v in EDGE_M) + " |",
            "|---" * (len(EDGE_M) + 1) + "|"]
    for i in ii:
        cells = [(f"**{a['phi_min'][i, j]:.1f}**" if not a["hyp"][i, j] else f"{a['phi_min'][i, j]:.1f}")
                 for j in jj]
        rows.append(f"| {a['r'][i]:g} | " + " | ".join(cells) + " |")
    sub = np.ix_(ii, jj)
    q, qe, k, ke = (a[x][sub] for x in ("phi_q01", "phi_q01_err", "kappa", "kappa_err"))
    per_r = "; ".join(f"{_pm(q[n].min(), qe[n][np.argmin(q[n])])}° … {_pm(q[n].max(), qe[n][np.argmax(q[n])])}° at "
                      f"r = {a['r'][i]:g}" for n, i in enumerate(ii))
    return ("\n".join(rows) + f"\n\n(1 % quantiles {per_r}; `--quantity lyapunov --T {g['T_lyap']:g}`: κ "
            f"{k.min():.3f} … {k.max():.3f} ± {ke.min():.3f} … {ke.max():.3f}, |Σλ| ≤ "
            f"{_e(np.abs(a['lambda_sum'][sub]).max(), 1)}.)\n")


# --- docs/systems.md ---------------------------------------------------------------------------

def systems_geodesic_drift(folder: Path) -> str:
    """The geodesic flow's energy drift over 1e4 time units against the step."""
    p = _part(folder, "systems")
    g = p["geodesic_drift"]
    e = g["err"]
    return (f"`geodesic` is `hinge` with M = 0; it conserves W. With the default dt = 0.01 at W = 0.3 the "
            f"relative drift of W over {_e(g['T'], 1)} time units is {_e(e['0.01'])} (it scales as dt^5: "
            f"{_e(e['0.02'])} at 0.02, {_e(e['0.005'])} at 0.005, log-log slopes "
            + ", ".join(f"{v:.1f}" for v in g["slopes"]) + f"; {_src(p['meta'])[1:-1]}); since the flow has no "
            "time scale the default step scales as 1 / sqrt(W).\n")


def systems_exact_order(folder: Path) -> str:
    """The exact model's approach to the hinge model as r -> 0: the measured order."""
    p = _part(folder, "systems")
    x = p["exact_to_hinge"]
    rs = x["r"]
    c = [v / r for v, r in zip(x["err"], rs, strict=True)]
    return ("(For F = G, g = -sin theta, H = -diag cos theta, this is the hinge formula.) At R = 1, "
            "F = -(r/3) G + O(r^2), so the model tends to the hinge model as r -> 0. **Measured rate: order "
            f"{x['order']['err']:.2f}** (from a state on the Schwarz surface projected onto F = 0, r = "
            + ", ".join(f"{r:g}" for r in rs) + f", geodesic W = 0.3: the trajectories differ after "
            f"{x['T']:g} time units by {min(c):.2f}–{max(c):.2f} r; the surface itself moves by "
            f"{x['shift'][-1] / rs[-1]:.2f} r and the vector field by {x['field'][-1] / rs[-1]:.3f} r; fitted "
            f"log-log slopes {x['order']['err']:.2f}, {x['order']['shift']:.2f}, {x['order']['field']:.2f}; "
            f"{_src(p['meta'])[1:-1]}; `test_exact_model_tends_to_the_hinge_model_at_first_order_in_r` holds "
            "each slope within 0.95–1.05).\n")


def systems_circuits(folder: Path) -> str:
    """The circuits' limits: (29) -> (21) linear in gamma, (27) -> (29) as 1/Omega."""
    p = _part(folder, "systems")
    a, c = p["averaged_to_potential"], p["circuit_to_average"]
    d = a["dist"]
    return (f"Measured ({_src(p['meta'])[1:-1]}): the distance between (29) and (21) after {a['T']:g} time units "
            f"is linear in gamma (ratio {d['0.001'] / d['0.0001']:.2f} between gamma = 1e-3 and 1e-4; "
            f"{_e(d['0'], 1)} at gamma = 0; the test holds 10 ± 1 and < 1e-8); between (27) and (29) after "
            f"{c['T']:g} time units it falls as 1/Omega (order {c['order']:.2f} over Omega = "
            + ", ".join(f"{v:.0f}" for v in c["Omega"]) + "; the test holds 0.85–1.15).\n")


def systems_dop853(folder: Path) -> str:
    """DOP853 against RK4 on the geodesic energy over 1000 time units."""
    p = _part(folder, "systems")
    d = p["dop853_geodesic"]
    return (f"On the geodesic energy over {d['T']:g} time units at rtol = {d['rtol']:g}, DOP853 takes "
            f"{d['accepted']} steps ({d['rk4_steps'] / d['accepted']:.0f}x fewer than RK4 at dt = {d['rk4_dt']:g}, "
            f"{4 * d['rk4_steps'] / d['nfev']:.1f}x fewer field evaluations) for a relative energy error of "
            f"{_e(d['err'])} at the end (RK4: {_e(d['rk4_err'])} at most over its run; {_src(p['meta'])[1:-1]}).\n")


# --- models/triple_linkage/README.md -----------------------------------------------------------

def model_viewer(folder: Path) -> str:
    """The keyframe ``start`` in the viewer: the kinetic energy's growth to the attractor."""
    p = _part(folder, "model")
    lo, hi = p["W_40_80"]
    return ("The model opens at its reference pose (a closed linkage at rest; rest is an equilibrium of the law). "
            "Load the keyframe `start` (Simulation panel → Key → Load) and the disks self-oscillate with law "
            f"(18), μ = 0.06, ν = 1.5: the disks' kinetic energy grows from {p['W_start']:.3f} to the "
            f"attractor's {lo:.3f}–{hi:.3f} (its range over time units 40–80; {_src(p['meta'])[1:-1]}). A drag "
            "on a disk (mouse perturbation) starts it as well. `mujoco.rollout` and `mujoco.batch` run the "
            "model as it is: the law lives in the model (no callbacks).\n")


def _round2(x: float) -> str:
    """A ratio to two significant digits, written out (1237 -> 1200)."""
    return f"{round(x, 1 - math.floor(math.log10(x))):.0f}" if x >= 10 else f"{x:.2g}"


def _study(folder: Path) -> tuple[dict, dict]:
    p = _part(folder, "study")
    return p, {r["label"]: r for r in p["rows"]}


def model_study(folder: Path) -> str:
    """The defaults study's table and what it says, from the part ``study``."""
    p, r = _study(folder)
    gap0 = _part(folder, "model")["gap_energy_mu0.75"]
    target, d = p["gap_target"], r["default"]
    head = ["| variant | steps | max closure gap / R | max abs(F) / R | integration error T=10 | distance to exact "
            "T=10 | max abs(W/W* - 1), law (15) | rod energy share | cost per time unit |", "|---|---|---|---|---|---|---|---|---|"]
    for v in p["rows"]:
        head.append(f"| {v['label']} | {v['steps']:.0e} | {v['gap_max']:.1e} | {v['F_max']:.1e} | {v['int_err_T10']:.1e} "
                    f"| {v['err_T10']:.1e} | {v['W_dev_max']:.1e} | {v['eps_rod']:.1e} | {v['cost']:.2f} |")
    m3, m4, cal, c4 = r["rod_mass 1e-3"], r["rod_mass 1e-4"], r["calibrated"], r["rod_mass 1e-4 calibrated"]
    eu, dt2 = r["Euler"], r["dt 2e-3"]
    m_min = 0.01 * d["gap_max"] / target
    meets3 = m3["gap_max"] <= target
    say = [
        f"* The target (≤ {_e(target, 1)} R at dt = 1e-3) needs d = 0.9999, timeconst = 2 dt and rods of mass ≥ ~"
        f"{_e(m_min)} (gap ∝ 1/rod mass); at 0.01 it holds with a margin of {target / d['gap_max']:.0f} "
        f"({_e(d['gap_max'])} over {_e(d['steps'], 1)} steps). The stiff settings cost nothing (cost column: the Newton "
        "solver converges in one iteration whatever the stiffness).",
        f"* Rod mass trades the closure against the rods' inertia: the distance to `exact` is {_e(m3['err_T10'])} at "
        f"rod mass 1e-3 against {_e(d['err_T10'])} at 0.01 and {_e(m4['err_T10'])} at 1e-4 (inertia ∝ m against "
        f"compliance ∝ 1/m), but 1e-3 {'meets' if meets3 else 'misses'} the closure target ({_e(m3['gap_max'])}). "
        f"0.01 keeps the rods' energy share ≤ {_e(d['eps_rod'])}, far below the error bars of the spectra the twin "
        "is compared on.",
        f"* The calibrated regulariser (last two rows) removes the compliance term: the gap falls to "
        f"{_e(cal['gap_max'])} ({_e(c4['gap_max'])} at rod mass 1e-4) at a cost of {cal['cost']:.2f}, and the "
        f"distance to `exact` is then the rods' inertia alone, ∝ m: {_e(c4['err_T10'])} at rod mass 1e-4 "
        f"({d['err_T10'] / c4['err_T10']:.0f}× closer than the default, {m4['err_T10'] / c4['err_T10']:.0f}× closer than "
        "uncalibrated rods of 1e-4). It is applied after compiling (MJCF cannot express it), so the shipped file "
        "keeps MuJoCo's own regulariser.",
        f"* RK4 integrates {_round2(eu['int_err_T10'] / d['int_err_T10'])}× more accurately than Euler at "
        f"{1 / eu['cost']:.1f}× the cost per step; the default's integration error ({_e(d['int_err_T10'])}) is at the "
        f"level of the closure gap itself. dt = 2e-3 costs {dt2['cost']:.2f} and "
        + (f"still meets the target, with a margin of only {target / dt2['gap_max']:.1f} (and none at higher "
           "energies, below)." if dt2["gap_max"] <= target else f"misses the target ({_e(dt2['gap_max'])})."),
        f"* The gap grows with the rod force ∝ I θ̇²/r: on the attractor of (15) at μ = 0.75 (W* = "
        f"{gap0['W_star']:g}) the default's gap is {_e(gap0['gap_max'])} over {_e(gap0['steps'], 1)} steps, "
        f"{'within' if gap0['gap_max'] <= target else 'above'} the target. Smaller r or larger energies: raise "
        "`rod_mass` or lower `dt` (cost ∝ 1/dt).",
        f"* The energy law holds within the rods' energy share (W/W* − 1 ≤ {_e(d['W_dev_max'])} ≤ "
        f"{_e(d['eps_rod'])}): the engine relaxes the mechanism's total kinetic energy, of which the disks carry "
        "all but that share.",
    ]
    return ("\n".join(head) + f"\n\n({_src(p['meta'])[1:-1]}.) What the table says:\n\n* The closure gap is the soft "
            "constraint's compliance, not drift: it is bounded and scales as (1 − d) × timeconst² × (rod force) / rod "
            "mass (rows solimp, timeconst, rod_mass, dt): MuJoCo's regulariser R = (1 − d)/d · Â, with Â ∝ 1 / rod "
            "mass, leaks the rods' acceleration into the closure mode that moves the disks, and K = 1/timeconst² sets "
            "the stretch that balances it (docs/twin.md, \"The soft loop closure\").\n" + "\n".join(say) + "\n")


def model_mechanism(folder: Path) -> str:
    """The measured numbers behind the mechanism table's choices."""
    _p, r = _study(folder)
    d, eu = r["default"], r["Euler"]
    c = _load(folder, "twin_checks")["parts"].get("closure")
    if c is None:
        raise KeyError(f"twin_checks.json has no part 'closure': run `{COMMANDS['twin_checks']}`")
    lo, hi = c["d_eff"]
    return (f"Measured for the table: the integration error of RK4 at 1e-3 is {_e(d['int_err_T10'])} over T = 10 "
            f"(Euler: {_e(eu['int_err_T10'])}, {1 / eu['cost']:.1f}× cheaper; the study below); the closure mode that "
            f"moves the disks gets an impedance of only {lo:.2f}–{hi:.2f} along the attractor of law (18) through "
            f"MuJoCo's diagonal regulariser (`regularizer=\"calibrated\"` in `make_twin` fixes it after compile; "
            f"[docs/twin.md](../../docs/twin.md); `{c['meta']['command']}`); the rods' kinetic-energy share is at most "
            f"{_e(d['eps_rod'])} (the study's bound at rod mass 0.01); on the closure surface |Σcos θ| reaches "
            f"{c['G_max']['0.1']:.2f} at r = 0.1 and {c['G_max']['0.2']:.2f} at r = 0.2 (the largest over "
            f"{c['G_points']} placed points each).\n")


#: The blocks of the three documents, by name; each function takes the results folder.
GENERATORS: dict[str, Callable[[Path], str]] = {
    "massive-rod-share": massive_rod_share, "massive-mlimit": massive_mlimit, "massive-checks": massive_checks,
    "huntmackay-resolutions": huntmackay_resolutions, "huntmackay-full": huntmackay_full,
    "huntmackay-quick": huntmackay_quick, "huntmackay-edge": huntmackay_edge,
    "systems-geodesic-drift": systems_geodesic_drift, "systems-exact-order": systems_exact_order,
    "systems-circuits": systems_circuits, "systems-dop853": systems_dop853, "model-viewer": model_viewer,
    "massive-fidelity": massive_fidelity, "massive-fidelity-tau": massive_fidelity_tau, "massive-cost": massive_cost,
    "model-study": model_study, "model-mechanism": model_mechanism,
}
