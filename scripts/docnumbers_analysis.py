"""The generated numbers of docs/analysis.md (the validation table) and of docs/twin.md (the zero exponents).

A plugin of ``scripts/docnumbers.py``: each function of ``GENERATORS`` takes the results folder
(``docs/results/``) and returns the Markdown of its block. The results files and what writes them:

- ``analysis_validation.json``: ``.venv/bin/python scripts/docresults_analysis.py`` (every
  row; ``--only NAME`` or ``--group twin`` reruns some and merges them);
- ``report_quick.json``: ``.venv/bin/linkage report --out report`` then
  ``.venv/bin/python scripts/docnumbers.py --from-report report``;
- ``bench_analysis.json``: ``.venv/bin/python bench/bench_analysis.py --T 1000 --runs 5 --record
  docs/results/bench_analysis.json``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

#: The command that writes each results file.
COMMANDS = {
    "analysis_validation": ".venv/bin/python scripts/docresults_analysis.py",
    "report_quick": ".venv/bin/linkage report --out report && .venv/bin/python scripts/docnumbers.py "
                    "--from-report report",
    "bench_analysis": ".venv/bin/python bench/bench_analysis.py --T 1000 --runs 5 "
                      "--record docs/results/bench_analysis.json",
}
#: The paper's κ = λ1/√W of the geodesic flow (two digits) and the published Lorenz and Hénon exponents.
KAPPA, LORENZ, HENON_L1 = 0.70, (0.9056, 0.0, -14.5723), 0.4192


def _load(folder: Path, name: str) -> dict:
    """The results file ``folder/NAME.json``; ``FileNotFoundError`` naming the command that writes it."""
    path = Path(folder) / f"{name}.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `{COMMANDS[name]}`")
    return json.loads(path.read_text())


def _rows(folder: Path) -> dict:
    return _load(folder, "analysis_validation")["rows"]


def _pm(x: float, err: float) -> str:
    """``x ± err`` rounded to the error's first two significant digits."""
    if not math.isfinite(err) or err <= 0:
        raise ValueError(f"a measured number needs a positive finite error bar, got {x} ± {err}")
    d = max(0, 1 - math.floor(math.log10(err)))
    if d > 6:  # an error far below the digits worth showing: give its size
        return f"{x:.6f} ± {_e(err)}".replace("-", "−")
    return f"{x:.{d}f} ± {err:.{d}f}".replace("-", "−")


def _f(x: float, digits: int) -> str:
    return f"{x:.{digits}f}".replace("-", "−")


def _e(x: float) -> str:
    """``x`` as ``5e−5`` (one significant digit)."""
    m, ex = f"{x:.0e}".split("e")
    return f"{m}e{int(ex)}".replace("-", "−")


def _lam(r: dict) -> str:
    return ", ".join(_pm(x, e) for x, e in zip(r["exponents"], r["stderr"], strict=True))


def _when(meta: dict) -> str:
    return meta["date"][:10]


def validation_run(folder: Path) -> str:
    """The run line above the validation table: date, machine, load, wall time and versions."""
    rows = _rows(folder)
    metas = [r["meta"] for k, r in rows.items() if r["meta"]["group"] == "analysis"]
    dates = sorted({_when(m) for m in metas})
    loads = [m["load_start"][0] for m in metas] + [m["load_end"][0] for m in metas]
    v = metas[0]["versions"]
    wall = sum(m["wall_s"] for m in metas)
    return (f"Numbers measured by `{COMMANDS['analysis_validation']}` (seed 0 unless a row says otherwise; the "
            f"parameters are the tests'; `--only NAME` reruns one row) on {' to '.join(dates)}: "
            f"{metas[0]['cpus']} cores shared with other jobs (load average {min(loads):.1f}–{max(loads):.1f}), "
            f"{wall / 60:.1f} min of wall time in all; Python {v['python']}, numpy {v['numpy']}, numba "
            f"{v['numba']}, mujoco {v['mujoco']}. The last column gives the published values (Sprott's "
            f"for Lorenz and the Hénon map), the paper's, or what the theory requires:\n")


def _row_geodesic(g: dict) -> str:
    runs = g["runs"]
    long, short, dts = runs[0:2], runs[2:4], runs[4:6]

    def k(r):
        return _pm(r["kappa"], r["kappa_err"])

    zero = max(abs(x) for r in runs for x in r["exponents"][1:3])
    pair = max(abs(r["exponents"][0] + r["exponents"][3]) for r in runs)
    return (f"| geodesic (8), W = 0.3 and 1.2, T {long[0]['T']:g} (seed {long[0]['seed']}) | κ = λ1/√W = "
            f"{k(long[0])} and {k(long[1])} (T {short[0]['T']:g}, seed {short[0]['seed']}: {k(short[0])}, "
            f"{k(short[1])}; W 1.2, T {dts[0]['T']:g}, seed {dts[0]['seed']}: {k(dts[0])} at dt "
            f"{dts[0]['dt']:g}, {k(dts[1])} at dt {dts[1]['dt']:g}); |λ2|, |λ3| ≤ {_e(zero)}, "
            f"|λ1 + λ4| ≤ {_e(pair)}. All {len(runs)} runs: κ = "
            f"{_pm(g['kappa_weighted_mean'], g['kappa_weighted_err'])} (weighted mean); their scatter is "
            f"{g['scatter_over_errorbar']:.1f}× the batch-means error bar (√(χ²/{len(runs) - 1})), and the "
            f"tests allow 4 error bars | κ = {KAPPA:.2f} |")


def _angle(a: dict, keys=("phi_min", "phi_q001", "phi_q01", "phi_median")) -> str:
    names = {"phi_min": "φ_min", "phi_q001": "q0.001", "phi_q01": "q0.01", "phi_median": "median"}
    return ", ".join(f"{names[k]} {_sig(a[k])}" for k in keys)


def _sig(x: float) -> str:
    """An angle with three significant digits."""
    return f"{x:.3g}"


def validation_table(folder: Path) -> str:
    """The validation table of docs/analysis.md: every measured row from the results file."""
    d = _rows(folder)
    lo, ro, hh, cl, mp = d["lorenz"], d["rossler"], d["henon_heiles"], d["clorenz"], d["maps"]
    he, an, fl, tw = d["hinge_energy"], d["angles"], d["floquet"], d["twin_r005"]
    hp, W, mu = he["physical"], he["W"], he["mu"]
    ks = KAPPA * math.sqrt(W)
    cl_full = cl["full"]
    rows = [
        "| system | measured | expected |", "| --- | --- | --- |",
        f"| Lorenz (10, 28, 8/3), dt {lo['dt']:g}, T {lo['T']:g} | λ = {_lam(lo)}; Σλ = {_f(lo['sum'], 5)} "
        f"(mean divergence {_f(lo['mean_divergence'], 5)}; the gap is the RK4 map's O(dt⁴)) | "
        f"{_f(LORENZ[0], 4)}, 0, {_f(LORENZ[2], 4)} |",
        f"| Rössler (0.2, 0.2, 5.7), T {ro['T']:g} | λ = {_lam(ro)}; Σλ = {_f(ro['sum'], 6)}, mean divergence "
        f"{_f(ro['mean_divergence'], 6)} | Σλ = mean divergence |",
        f"| Hénon-Heiles, E = {hh['E']:g}, T {hh['T']:g} | λ = {_lam(hh)}; λ1 + λ4 = {_e(hh['exponents'][0] + hh['exponents'][3])} "
        f"| ± pairs |",
        f"| Lorenz on an unstable surface in R⁴ (c = {cl['c']:g}), T {cl_full['T']:g} | physical {_lam(cl['physical'])}; "
        f"full {_lam(cl_full)} | the restriction removes +c |",
        f"| Hénon map / perturbed cat map (ε = {mp['cat_eps']:g}), {mp['iterations']} iterations | φ_min = "
        f"{_e(mp['henon']['phi_min'])} / {mp['cat']['phi_min']:.2f}; λ1(Hénon) = "
        f"{_pm(mp['henon_lyapunov']['exponents'][0], mp['henon_lyapunov']['stderr'][0])} | tangencies / Anosov; "
        f"{HENON_L1} |",
        _row_geodesic(d["geodesic"]),
        f"| hinge + energy law, μ {mu:g}, ν {he['nu']:g}, T {hp['T']:g} | {_lam(hp)} | κ√W = {_f(ks, 3)} "
        f"(W = μ/2ν), 0, {_f(-ks, 3)}, −2μ = {_f(-2 * mu, 2)} |",
        f"| hinge + energy, full space, unprojected (`project=False`), T {he['full_unprojected']['T']:g} | "
        f"{_lam(he['full_unprojected'])} | two extra non-physical zeros |",
    ]
    p39, h5, h20 = an["potential_039"], an["hinge_self_039_T500"], an["hinge_self_039_T2000"]
    rows += [
        f"| potential (21), μ 0.39, angles T {p39['T']:g} | {_angle(p39)} | reaches 0 (non-hyperbolic) |",
        f"| hinge + self law, μ 0.39, angles T {h5['T']:g} ({h20['T']:g}) | φ_min {_sig(h5['phi_min'])} "
        f"({_sig(h20['phi_min'])}), q0.01 {_sig(h5['phi_q01'])} ({_sig(h20['phi_q01'])}), median "
        f"{_sig(h5['phi_median'])} ({_sig(h20['phi_median'])}) | away from 0 |",
        f"| other angles, physical space, T {an['hinge_energy_012']['T']:g} | hinge+energy μ 0.12: φ_min "
        f"{_sig(an['hinge_energy_012']['phi_min'])}, μ 0.75: {_sig(an['hinge_energy_075']['phi_min'])}; "
        f"hinge+self μ 0.06: {_sig(an['hinge_self_006']['phi_min'])}; potential μ 0.06: "
        f"{_sig(an['potential_006']['phi_min'])} | away from 0 |",
        f"| full space, unprojected hinge (T {an['full_energy_012']['T']:g}) | φ_min "
        f"{_sig(an['full_energy_012']['phi_min'])} (energy 0.12), {_sig(an['full_self_006']['phi_min'])} "
        f"(self 0.06), {_sig(an['full_self_039']['phi_min'])} (self 0.39) | away from 0, smaller: the "
        f"non-physical neutral directions join E_s+E_0 |",
        f"| uniform rotation of (21), ν {fl['nu']:g}, Floquet | exponents equal the co-rotating-frame "
        f"eigenvalues to {_e(fl['max_deviation'])} (μ = 0.3, 0.6); loses its instability at μ_c = "
        f"{fl['mu_c']:.6f} (closed form 4μ² + μ/ν = 3/2: {fl['mu_c_closed_form']:.7f}) | paper: ≈ 0.54 |",
        f"| twin, r {tw['r']:g}, energy μ {tw['mu']:g}, dt {tw['twin']['dt']:g}, T {tw['twin']['T']:g} "
        f"({tw['twin']['wall_s']:.0f} s wall at load {tw['meta']['load_start'][0]:.0f}) | "
        f"{_lam(tw['twin'])} | `exact` r {tw['r']:g}, T {tw['exact']['T']:g}: {_lam(tw['exact'])}; hinge "
        f"(r → 0), T {tw['hinge']['T']:g}: {_lam(tw['hinge'])} |",
    ]
    return "\n".join(rows) + "\n"


def full_projected(folder: Path) -> str:
    """The note on the full space of the constrained reduced systems, with the projected run's exponents."""
    p = _rows(folder)["hinge_energy"]["full_projected"]
    neg = [x for x in p["exponents"] if x < -10]
    return ("Note on the full space: the constrained reduced systems (`hinge`, `geodesic`, `exact`) carry "
            "their tangent vectors through the linearised projection onto the constraint, so with "
            "`physical=False` their two non-physical directions come out strongly negative ("
            + " and ".join(_f(x, 0) for x in neg) + f" for the hinge model with law (15) at dt = {p['dt']:g}, "
            f"T = {p['T']:g}: killed at every step) instead of the paper's two zeros; "
            f"`make_system(..., project=False, on_drift=\"warn\")` gives the paper's unprojected 6-D "
            f"variational flow (row above). An exact zero R_ii gives an exponent of −inf, not an error.\n")


def bench(folder: Path) -> str:
    """The default path's costs from the analysis bench, as multiples of a Lyapunov run."""
    b = _load(folder, "bench_analysis")
    m, h, p = b["meta"], b["hinge-energy"], b["potential"]
    return (f"**Benchmark** (`{COMMANDS['bench_analysis']}`, {m['date'][:10]}, {m['cpus']} cores, load "
            f"{m['load_start'][0]:.1f}; the tables are in [benchmarks.md](benchmarks.md)): the compiled "
            f"fast path against the generic loop of one `advance_tangent` per interval, "
            f"{h['generic_over_fast']:.0f}× (hinge with law (15)) and {p['generic_over_fast']:.0f}× (potential "
            f"(21)) faster per step; angles cost {h['angles']:.1f}× and {p['angles']:.1f}×, all-pairs CLVs "
            f"{h['clv']:.1f}× and {p['clv']:.1f}× a Lyapunov run over the same T = {m['T']:g}.\n")


def cycle(folder: Path) -> str:
    """The paragraph on chaos and the cycle of (21) around μ_c, from the lifetimes of the cycle row."""
    d = _rows(folder)
    c, fl = d["cycle"], d["floquet"]
    lam = c["below_lyapunov"]
    above = c["above"]
    finite = all(v["n_finite"] == c["above_n"] for v in above.values())
    life = ", ".join(f"{_pm(v['mean'], v['mean_err'])} at μ = {mu}" for mu, v in above.items()
                     if v["mean"] is not None and v["mean_err"])
    ends = (f"all {c['above_n']} orbits per μ end on the cycle within {c['above_T']:g} time units"
            if finite else "not every orbit ended on the cycle within the run: "
            + ", ".join(f"{v['n_finite']} of {c['above_n']} at μ = {mu}" for mu, v in above.items()))
    return (f"**Chaos and the cycle (potential model, ν = 1.5).** Below μ_c = {fl['mu_c']:.5f} the uniform "
            f"rotation is unstable and the orbits tried stay chaotic (μ = {c['below_mu']:g}: "
            f"{c['below_chaotic']} of {c['below_n']} over {c['below_T']:g} time units; λ1 = "
            f"{_pm(lam['exponents'][0], lam['stderr'][0])} over T = {lam['T']:g}); just below μ_c it is "
            f"only weakly unstable (Floquet +{_e2(fl['leading_0534'])} at μ = 0.534, an e-folding time of "
            f"{1 / fl['leading_0534']:.0f} time units), so orbits can linger near it long before leaving. Above μ_c the cycle attracts, and chaos "
            f"survives only as a transient (a chaotic saddle): {ends}, after a mean chaotic lifetime "
            f"(± its standard error over the orbits; resolution 100 time units, the sampled chunk) of {life}. Chaos and the stable cycle therefore "
            f"coexist above μ_c in the sense that runs of 10²–10³ time units see both, depending on the "
            f"initial state; no orbit remained chaotic indefinitely above μ_c, so no chaotic attractor "
            f"was found to coexist with the cycle. That transient chaos is why a finite run puts the "
            f"transition \"approximately at 0.54\". (Orbits: `initial_state(seed)`, seeds 0 to "
            f"{c['above_n'] - 1}; settled = W within 1e-3 of the cycle's for 3000 time units.)\n").replace("-", "−")


def twin_zero_bias(folder: Path) -> str:
    """The twin's zero exponents against the energy shear's bias at three (T, t0)."""
    d = _rows(folder)
    runs = [d[f"twin_bias_{n}"] for n in (200, 300, 100)]

    def one(r):
        (l2, l3), (e2, e3) = r["exponents"][1:3], r["stderr"][1:3]
        z = max(abs(x) for x in r["z_zero"])
        return (f"T = {r['T']:g}, t0 = {r['tangent_transient']:g}: {_pm(l2, e2)}, {_pm(l3, e3)} "
                f"(up to {z:.1f}σ from zero) against the bias ±{r['bias']:.4f}")

    def after(r):
        return ", ".join(f"{z:+.2f}σ" for z in r["z_after_bias"]).replace("-", "−")

    r0 = runs[0]
    m = r0["meta"]
    return ("Measured (`" + COMMANDS["analysis_validation"] + " --group twin`, "
            f"{_when(m)}, load {m['load_start'][0]:.1f}; one run each, `analysis.lyapunov_spectrum` of "
            f"`make_system(\"twin\", torque=\"none\", W={r0['W']:g})` at dt = {r0['dt']:g}, "
            f"`ortho_every={r0['ortho_every']}`, `nseg={r0['nseg']}`, `tangent_transient=t0`, seed "
            f"{r0['seed']}, as the report calls it): " + "; ".join(one(r) for r in runs)
            + ". After the bias they are " + "; ".join(f"{after(r)} (T = {r['T']:g}, t0 = "
                                                         f"{r['tangent_transient']:g})" for r in runs)
            + f". κ = λ1/√W at T = {r0['T']:g}: {_pm(r0['kappa'], r0['kappa_err'])} "
            f"({r0['meta']['cpu_s']:.0f} s of CPU at load {m['load_start'][0]:.1f}).\n").replace("−−", "−")


def twin_report_zero(folder: Path) -> str:
    """The quick report's own twin run: κ, the zero exponents and their distance from the bias."""
    rep = _load(folder, "report_quick")
    t = rep["numbers"]["lyap_stated"]["twin_geodesic"]
    (l2, l3), (e2, e3) = t["exponents"][1:3], t["stderr"][1:3]
    z = ", ".join(f"{x:+.2f}σ" for x in t["zero_z_after_bias"]).replace("-", "−")
    return (f"The quick report's own run ({rep['started'][:10]}, T = {t['T']:g}, t0 = {t['tangent_transient']:g}, "
            f"dt = {t['dt']:g}, QR every {t['ortho_every']} steps): zero exponents {_pm(l2, e2)}, {_pm(l3, e3)} "
            f"against the bias ±{t['shear_bias']:.4f}, after it {z}; κ = λ1/√W = {_pm(t['kappa'], t['kappa_err'])}. "
            f"Regenerate: `.venv/bin/linkage report --out report --only lyapunov` (`results.json`, item "
            f"`lyap_stated`, `twin_geodesic`: `shear_bias`, `zero_z_after_bias`), then "
            f"`scripts/docnumbers.py --from-report report`; the other runs by "
            f"`{COMMANDS['analysis_validation']} --group twin`.\n")


def _g2(x: float) -> str:
    """Two significant digits, ``4.8e−9`` below 0.001."""
    return (_e2(x) if abs(x) < 1e-3 else f"{x:.2g}").replace("-", "−")


def _e2(x: float) -> str:
    m, ex = f"{x:.1e}".split("e")
    return f"{m}e{int(ex)}"


def twin_closure_modes(folder: Path) -> str:
    """The table of the closure modes at ``initial_state(0)``: eigenvalues of A, R and the impedances."""
    modes = _rows(folder)["twin_closure"]["modes"]
    rows = ["| twin (at `initial_state(0)`) | eigenvalues of A | R | impedance of the closure modes |",
            "|---|---|---|---|"]
    for i, (label, m) in enumerate(modes.items()):
        lam = ", ".join(f"{x:.2g}" if x < 1 else f"{x:.0f}" for x in m["inverse_inertia"])
        imp = m["impedance"]
        rest = ", ".join(f"{x:.5f}".rstrip("0") if x < 0.99999995 else "1.0" for x in imp[1:])
        lead = f"{imp[0]:.5f}" if imp[0] > 0.999 else f"{imp[0]:.2f}"
        rows.append(f"| {label} | {lam} | {_g2(m['regularizer'][0])} | **{lead}**, "
                    f"{rest if i == 0 or imp[0] > 0.999 else '…'} |")
    return "\n".join(rows) + "\n"


def twin_closure_residuals(folder: Path) -> str:
    """The table of the closure residual and the distance to `exact` over T = 10, per regulariser."""
    c = _rows(folder)["twin_closure"]
    res = c["residuals"]
    rows = [f"Measured by `{COMMANDS['analysis_validation']} --only twin_closure` ({_when(c['meta'])}; law (18), "
            f"μ = {c['mu']:g}, r = {c['r']:g}, T = {c['T']:g} from the same point of F = 0, "
            f"`place_state(attractor_point(\"self\", {c['mu']:g}, {c['nu']:g}), {c['r']:g})`, against `exact` at "
            f"dt = 0.001; the residual is `observe`'s, sampled every {c['sampled_every']:g}; engine dt "
            f"{_g2(next(iter(res.values()))['dt'])}):", "",
            f"| twin | max closure residual | distance to exact at T = {c['T']:g} |", "|---|---|---|"]
    for label, v in res.items():
        rows.append(f"| {label} | {_g2(v['max_residual'])} | {_g2(v['distance_exact'])} |")
    a, b = (np.asarray(res[k]["final_state"]) for k in ("defaults, MuJoCo's R", "defaults, calibrated"))
    d = a - b
    d[:3] = np.remainder(d[:3] + math.pi, 2 * math.pi) - math.pi
    rows += ["", f"At the default settings the two regularisers agree to {_g2(float(np.linalg.norm(d)))} in the "
             f"disk state after {c['T']:g} time units; the rods' inertia (rod mass 0.01) dominates the distance "
             f"to `exact` there."]
    return "\n".join(rows) + "\n"


#: The blocks of docs/analysis.md and docs/twin.md, by name; each function takes the results folder.
GENERATORS: dict[str, Callable[[Path], str]] = {
    "analysis-validation-run": validation_run,
    "analysis-validation-table": validation_table,
    "analysis-full-projected": full_projected,
    "analysis-bench": bench,
    "analysis-cycle": cycle,
    "twin-zero-bias": twin_zero_bias,
    "twin-report-zero": twin_report_zero,
    "twin-closure-modes": twin_closure_modes,
    "twin-closure-residuals": twin_closure_residuals,
}
