"""The generated numbers of docs/electronic.md: statistics, exponents, variants, sensitivities, the Monte Carlo (sections (1), (2): docnumbers_electronic_sections.py).

A plugin of ``scripts/docnumbers.py``: each function of ``GENERATORS`` takes the results folder
(``docs/results/``) and returns the Markdown of its block. The results files and what writes them:

- ``electronic_checks.json``: ``scripts/docresults_electronic.py``, one entry per part
  (``dc``, ``convergence``, ``statistics``, ``lyapunov``, ``variants``: ngspice and (27) runs;
  ``elements``, ``sensitivity``: (26) itself);
- ``electronic_montecarlo.json``: ``python -m linkage.electronic montecarlo --study all``.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable
from pathlib import Path

MAKE_CHECKS = ".venv/bin/python scripts/docresults_electronic.py"
#: The command that writes each results file.
COMMANDS = {
    "electronic_checks": MAKE_CHECKS,
    "electronic_montecarlo": ".venv/bin/python -m linkage.electronic montecarlo --study all --n 40 "
                             "--out docs/results/electronic_montecarlo.json",
}
#: The statistics of the table, in its order: key -> label.
STATS = {"u1_sq": "⟨u1²⟩", "u_sq": "⟨u_k²⟩ (k = 1, 2, 3)", "u1_std": "std u1", "W_mean": "mean W = Σu²/2",
         "W_std": "std W", "G_mean": "mean G", "G_std": "std G"}
QUANTILES = ("0.05", "0.25", "0.5", "0.75", "0.95")
#: The rows of the sensitivity table: label -> the elements it shows (one value, or equal up to the sign).
SENS_ROWS = {"R1, R3 (NIC)": ("R1", "R3"), "R2 (NIC)": ("R2",), "IS1 (the diodes' α)": ("IS1",), "N1": ("N1",),
             "R10 (R)": ("R10",), "R13 (R0), C1, C4": ("R13", "C1", "C4")}
#: z = 1.645: half the width of the 5-95 % range of a Gaussian, in standard deviations.
Z90 = 1.6448536269514722


def _load(folder: Path, name: str) -> dict:
    """The results file ``folder/NAME.json``; ``FileNotFoundError`` naming the command that writes it."""
    path = Path(folder) / f"{name}.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `{COMMANDS[name]}`")
    return json.loads(path.read_text())


def _part(folder: Path, name: str) -> dict:
    """One part of ``electronic_checks.json``; ``KeyError`` naming the command that computes it."""
    parts = _load(folder, "electronic_checks")["parts"]
    if name not in parts:
        raise KeyError(f"electronic_checks.json has no part {name!r}: run `{MAKE_CHECKS} --only {name}`")
    return parts[name]


def _m(s: str) -> str:
    return s.replace("-", "−")


def _digits(err: float) -> int:
    return max(0, 1 - math.floor(math.log10(err)))


def _pm(x: float, err: float) -> str:
    """``x ± err`` rounded to the error's first two significant digits."""
    if not math.isfinite(err) or err <= 0:
        raise ValueError(f"a measured number needs a positive finite error bar, got {x} ± {err}")
    d = _digits(err)
    return _m(f"{x:.{d}f} ± {err:.{d}f}")


def _pm_unit(x: float, err: float, unit: str) -> str:
    """``x unit ± err unit`` (as ``0.8 % ± 0.4 %``), rounded as :func:`_pm`."""
    a, b = _pm(x, err).split(" ± ")
    return f"{a} {unit} ± {b} {unit}"


def _v(stat: list) -> str:
    """A stored ``[value, stderr]`` as ``x ± err``."""
    return _pm(stat[0], stat[1])


def _z(z: float, digits: int = 2) -> str:
    s = f"{z:+.{digits}f}"
    return "0." + "0" * digits if float(s) == 0 else _m(s)


def _zab(a: list, b: list) -> float:
    """The z-score (a - b) / sqrt(err_a^2 + err_b^2) of two stored ``[value, stderr]``."""
    return (a[0] - b[0]) / math.hypot(a[1], b[1])


_SUP = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _sci(x: float, digits: int = 2) -> str:
    """``x`` as ``4.9·10⁻⁴`` (``digits`` significant digits)."""
    m, ex = f"{x:.{digits - 1}e}".split("e")
    return _m(m) + "·10" + str(int(ex)).translate(_SUP)


def _pow10(x: float) -> str:
    """A power of ten as ``10⁻⁴``."""
    return "10" + str(round(math.log10(x))).translate(_SUP)


def _run(meta: dict) -> str:
    """``date, wall time, load at the start`` of a part's run."""
    w = meta["wall_s"]
    return (f"{meta['date'][:10]}, {f'{w:.2g} s' if w < 60 else f'{w / 60:.1f} min'} of wall time at load "
            f"{meta['load_start'][0]:.1f} on {meta['cpus']} cores")


def _src(meta: dict) -> str:
    """Where a block's numbers come from: the command and its run."""
    return f"`scripts/docresults_electronic.py --only {meta['command'].rsplit(' ', 1)[-1]}`, {_run(meta)}"


def _tau(stats: dict, key: str) -> str:
    """The mean of the orbits' integrated autocorrelation times with its standard error over the orbits."""
    t = stats[f"tau_int_{key}_orbits"]
    mean = sum(t) / len(t)
    se = math.sqrt(sum((v - mean) ** 2 for v in t) / (len(t) - 1) / len(t))
    return f"{_pm(mean, se)} τ"


# --- (1) the element values and the DC characteristic; (2) the trajectory study --------------

def statistics_runs(folder: Path) -> str:
    """The run lengths of the statistics table and where they come from."""
    p = _part(folder, "statistics")
    r, s = p["runs"], p["spice_settings"]
    return (f"{r['chains']} independent ngspice orbits of {r['T_spice']:g} τ (defaults: {s['variants']['opamp']} "
            f"op-amps, the diode {s['variants']['nle']}, tmax = {s['tmax'] * 1e6:g} µs, reltol = "
            f"{_pow10(s['reltol'])}, sampled every {p['sample_dt']:g} τ, {r['transient_spice']:g} τ discarded) "
            f"against {r['chains']} orbits of (27) of {r['T_27']:g} τ (the project's RK4 kernel, dt = "
            f"{p['dt_27']:g}, sampled every {p['sample_dt']:g} τ, {r['transient_27']:g} τ discarded); each orbit "
            f"one block, jackknife errors over the blocks ({_src(p['meta'])}, "
            f"{p['wall_spice_s'] / 60:.1f} min of it the ngspice orbits, one process at a time):\n")


def statistics_table(folder: Path) -> str:
    """The table of statistics: ngspice against (27) with z-scores."""
    p = _part(folder, "statistics")
    a, b, c = p["spice"], p["circuit"], p["comparison"]
    rows = ["| statistic | ngspice | (27) | z |", "|---|---|---|---|"]
    rows += [f"| {lab} | {_v(a[k])} | {_v(b[k])} | {_z(c['z'][k])} |" for k, lab in STATS.items()]

    def quants(s: dict) -> str:
        errs = [s[f"G_q{q}"][1] for q in QUANTILES]
        lo, hi = min(errs), max(errs)
        return (" / ".join(_m(f"{s[f'G_q{q}'][0]:.3f}") for q in QUANTILES)
                + f" (± {lo:.2g}–{hi:.2g})")

    rows.append(f"| G quantiles {' / '.join(f'{100 * float(q):g}' for q in QUANTILES)} % | {quants(a)} | "
                f"{quants(b)} | {' / '.join(_z(c['z'][f'G_q{q}']) for q in QUANTILES)} |")
    rows.append(f"| std G from the demodulator | {_v(a['G_demod_std'])} | — | |")
    rows.append(f"| G histogram (20 bins on [−0.5, 0.5]) | χ² = {c['hist_G_chi2']:.1f} over {c['hist_G_bins']} "
                "occupied bins | | |")
    rows.append(f"| correlation time of W / of G (mean over the orbits) | {_tau(a, 'W')} / {_tau(a, 'G')} | "
                f"{_tau(b, 'W')} / {_tau(b, 'G')} | |")
    return "\n".join(rows) + "\n"


def statistics_reading(folder: Path) -> str:
    """What the statistics show: the prototype's numbers, mean W against (27), G's distribution and its errors."""
    p = _part(folder, "statistics")
    a, b, c = p["spice"], p["circuit"], p["comparison"]
    (wa, ea), (wb, eb) = a["W_mean"], b["W_mean"]
    rel, rel_err = 100 * (wa / wb - 1), 100 * abs(wa / wb) * math.hypot(ea / wa, eb / wb)
    z = c["z"]["W_mean"]
    proto = round(a["u1_sq"][0], 3) == 0.028 and round(wa, 3) == 0.042
    gain = 100 * (p["mu_eff"] / p["mu"] - 1)
    gz = [abs(c["z"][k]) for k in ("G_mean", "G_std", *(f"G_q{q}" for q in QUANTILES))]
    same = max(gz) < 3 and c["hist_G_chi2"] < 2 * c["hist_G_bins"]
    w, tg = p["windows_27"], b["tau_int_G"]
    q05 = w["G_q0.05"]
    gd, g = a["G_demod_std"], a["G_std"]
    out = ("The prototype's numbers (⟨u1²⟩ = 0.028, mean W = 0.042) are "
           + ("reproduced" if proto else f"not reproduced (⟨u1²⟩ = {_v(a['u1_sq'])}, mean W = {_v(a['W_mean'])})")
           + f". Mean W is {_pm_unit(abs(rel), rel_err, '%')} {'below' if rel < 0 else 'above'} (27)'s ({abs(z):.1f} σ); "
           f"the op-amps' finite gain lowers μ by {abs(gain):.2f} % (`mu_eff`), which accounts for about "
           f"{abs(gain):.2f} % of the {abs(rel):.2f} % if mean W moves in proportion to μ. G = Σ cos θ stays near "
           "the Schwarz surface as in "
           f"(27), "
           + (f"with the same distribution (χ² = {c['hist_G_chi2']:.1f} over {c['hist_G_bins']} bins, every |z| of "
              f"its mean, std and quantiles ≤ {max(gz):.1f})" if same else
              f"but its distribution differs (χ² = {c['hist_G_chi2']:.1f} over {c['hist_G_bins']} bins, |z| up to "
              f"{max(gz):.1f})")
           + f"; its correlation time is {'hundreds of τ' if tg >= 100 else f'{tg:.0f} τ'} (the orbit's slow "
           f"excursions), so its errors need independent orbits: over the {w['n']} windows of "
           f"{w['window']:g} τ of the orbits of (27), std G ranges over {w['G_std'][0]:.3f}–{w['G_std'][1]:.3f} "
           f"and its 5 % quantile over {_m(f'{q05[0]:.3f}')} to {_m(f'{q05[1]:.3f}')} "
           f"(standard deviation {w['G_q0.05_sd']:.3f}). ")
    if gd[0] > g[0]:
        out += (f"The demodulated phases give a slightly wider G ({_v(gd)} against {_v(g)}, the same runs): the "
                "filter's lag of ~0.5 τ is not the same for the three phases.\n")
    else:
        out += f"The demodulated phases give the same or a narrower G ({_v(gd)} against {_v(g)}, the same runs).\n"
    return out


# --- the largest exponent --------------------------------------------------------------------

def lyapunov_table(folder: Path) -> str:
    """The table of lambda_1: ngspice (defaults, three d0), (27) from nearby runs and by Benettin."""
    p = _part(folder, "lyapunov")
    r, s, b = p["runs"], p["spice"], p["benettin"]
    d0s = [f"{d:g}" for d in r["d0s"]]
    ref = f"{r['d0']:g}"
    names = ", ".join(_pow10(d) for d in r["d0s"])

    def spread(runs: dict) -> str:
        return _sci(max(abs(runs[k]["lambda1"] - runs[ref]["lambda1"]) for k in d0s), 1)

    sd, cd = p["spice_d0"], p["circuit_d0"]
    walls = [sd[k]["wall_s"] for k in d0s]
    rows = ["| system | λ1 (per τ) | how |", "|---|---|---|",
            f"| ngspice, defaults | {_pm(s['lambda1'], s['lambda1_err'])} | {s['chains']} chains × {s['T']:g} τ, "
            f"{s['wall_s']:.0f} s |",
            f"| ngspice, defaults, d0 = {names} | {_pm(sd[ref]['lambda1'], sd[ref]['lambda1_err'])} (d0 = "
            f"{_pow10(r['d0'])}), the others within {spread(sd)} of it | {r['chains']} chains × {r['T_d0']:g} τ each, "
            f"{min(walls):.0f}–{max(walls):.0f} s |",
            f"| (27), divergence of nearby runs | {_pm(cd[ref]['lambda1'], cd[ref]['lambda1_err'])} | "
            f"{r['chains_27']} chains × {r['T_27']:g} τ (dt = {r['dt_27']:g}, {r['transient_27']:g} τ transient); "
            f"the same for d0 = {names} to {spread(cd)} |",
            f"| (27), Benettin (tangent map) | {_pm(b['lambda1'], b['lambda1_err'])} | `analysis.lyapunov_spectrum`, "
            f"{b['T']:g} τ, {b['wall_s']:.0f} s |"]
    z = _zab([s["lambda1"], s["lambda1_err"]], [b["lambda1"], b["lambda1_err"]])
    return ("\n".join(rows) + f"\n\n({_src(p['meta'])}; one ngspice process at a time. The ngspice exponent "
            f"differs from Benettin's by {_pm(s['lambda1'] - b['lambda1'], math.hypot(s['lambda1_err'], b['lambda1_err']))}"
            f" per τ, z = {_z(z, 1)}; the d0 variants rerun the same chains, so their differences are the "
            "dependence on d0, not noise.)\n")


# --- variants --------------------------------------------------------------------------------

def _variant_rows(folder: Path) -> tuple[dict, dict, dict]:
    st, va = _part(folder, "statistics"), _part(folder, "variants")
    return st, va, va["variants"]


def variants_table(folder: Path) -> str:
    """The variants' statistics against (27) and their distance from the defaults after 10 tau."""
    st, va, v = _variant_rows(folder)
    r, a, b = va["runs"], st["spice"], st["circuit"]
    n_def = f"{st['runs']['chains']} × {st['runs']['T_spice']:g} τ"
    seg = r["T"] / r["segments_per_orbit"]

    def cells(s: dict) -> str:
        return (f"{_v(s['u_sq'])} | {_v(s['W_mean'])} | {_v(s['W_std'])} | "
                f"{_z(_zab(s['W_mean'], b['W_mean']), 1)}, {_z(_zab(s['W_std'], b['W_std']), 1)}")

    rows = ["| variant | ⟨u_k²⟩ | mean W | std W | z of mean W, std W | after 10 τ |", "|---|---|---|---|---|---|",
            f"| defaults: ideal op-amps, diode pair ({n_def}) | {cells(a)} | — |"]
    labels = {"poly": "polynomial element", "1pole_1MHz": "single-pole op-amps, GBW = 1 MHz",
              "1pole_10MHz": "single-pole op-amps, GBW = 10 MHz"}
    for name, lab in labels.items():
        row = v[name]
        body = cells(row["stats"]) if "stats" in row else " | | | "
        rows.append(f"| {lab} | {body} | {_sci(row['distance'])} |")
    rows.append(f"| (27) | {_v(b['u_sq'])} | {_v(b['W_mean'])} | {_v(b['W_std'])} | | |")
    walls = [row["wall_s"] for row in v.values() if "wall_s" in row]
    return (f"Orbits of {r['T']:g} τ ({r['chains']} of each variant, each cut into {r['segments_per_orbit']} "
            f"segments of {seg:g} τ for the jackknife, ≫ W's correlation time), against the "
            f"{st['runs']['chains']} orbits of {st['runs']['T_27']:g} τ of (27) above; the defaults from the table "
            f"above. Last column: the largest difference in (θ, u, w) from the defaults after "
            f"{r['T_distance']:g} τ from the same state ({_src(va['meta'])}; "
            f"{min(walls):.0f}–{max(walls):.0f} s per variant's orbits).\n\n" + "\n".join(rows) + "\n")


def variants_reading(folder: Path) -> str:
    """What the variants show: the polynomial is the pair; the single pole's lag; the distance against GBW."""
    st, va, v = _variant_rows(folder)
    a, b = st["spice"], st["circuit"]
    sens = _part(folder, "sensitivity")
    poly, one, ten = v["poly"], v["1pole_1MHz"], v["1pole_10MHz"]
    keys = {"u_sq": "⟨u_k²⟩", "W_mean": "mean W", "W_std": "std W"}
    zp = {k: _zab(poly["stats"][k], a[k]) for k in keys}
    off = [f"{keys[k]} by {abs(z):.1f} σ" for k, z in zp.items() if abs(z) >= 2.5]
    out = ("The polynomial and the pair are the same circuit to within the statistics' errors (|z| against the "
           f"defaults ≤ {max(abs(z) for z in zp.values()):.1f})" if not off else
           "The polynomial and the pair differ: " + ", ".join(off))
    lag, C = sens["GBW_lag"]["C_extra_nF"], sens["C_nF"]
    zw = {k: _zab(one["stats"][k], a[k]) for k in ("W_mean", "W_std")}
    dstd = 100 * (one["stats"]["W_std"][0] / b["W_std"][0] - 1)
    z27 = _zab(one["stats"]["W_std"], b["W_std"])
    out += (f". The single pole changes the orbits {one['distance'] / poly['distance']:.0f} times more (after 10 τ: "
            f"{_sci(one['distance'])} against {_sci(poly['distance'])}): its lag puts 4/(2π·GBW·R1) = {lag:.2f} nF in "
            f"parallel with each {C:g} nF capacitor (Vout ≈ 2U (1 − 2s/ω_GBW) in the NIC), which slows the whole "
            f"u-equation by {100 * lag / C:.1f} % (μ, ν and the coupling alike) and so ")
    out += ("leaves the energy balance, hence mean W, nearly where it was (z = "
            f"{_z(zw['W_mean'], 1)} against the defaults)" if abs(zw["W_mean"]) < 2.5 else
            f"should leave mean W where it was; measured, it moves by z = {_z(zw['W_mean'], 1)} against the defaults")
    out += (f"; std W is {abs(dstd):.0f} % {'lower' if dstd < 0 else 'higher'} than (27)'s ({abs(z27):.1f} σ; "
            f"{abs(zw['W_std']):.1f} σ against the defaults). From GBW = 1 to 10 MHz the distance falls "
            f"{one['distance'] / ten['distance']:.1f}-fold (1/GBW: 10). (G is not compared here: "
            f"{va['runs']['T']:g}-τ orbits are a few of its correlation "
            "times.)\n")
    return out


# --- Monte Carlo: which component dominates ---------------------------------------------------

def _sens_cell(S: dict, names: tuple[str, ...]) -> tuple[str, str]:
    vals = [S[n] for n in names]
    mags = {f"{abs(x):.3g}" for x in vals}
    if len(mags) != 1:
        raise ValueError(f"the sensitivities of {', '.join(names)} differ: {vals}; regroup SENS_ROWS")
    signs = {math.copysign(1.0, x) for x in vals}
    each = " each" if len(names) > 1 else ""
    val = (f"±{abs(vals[0]):.3g}" if len(signs) > 1 else _m(f"{vals[0]:+.3g}")) + each
    std = abs(vals[0]) * 0.01 / math.sqrt(3)
    return val, f"{std:.2g}{each}"


def sensitivity_table(folder: Path) -> str:
    """dmu_1/d ln(value) of (26) at the nominal elements and the spread of mu_1 that +-1 % parts give."""
    p = _part(folder, "sensitivity")
    S, rc = p["sensitivities"], p["rc_elements"]
    shown = {n for names in SENS_ROWS.values() for n in names}
    zero = [e for e in rc if e not in shown]
    S_temp = S["TEMP"]
    if any(abs(S[e]) > 1e-9 for e in zero):
        raise ValueError(f"elements outside SENS_ROWS move mu_1: {[e for e in zero if abs(S[e]) > 1e-9]}")
    rows = ["| element | dμ_1 / d ln(value) | std of μ_1 from a uniform ±1 % |", "|---|---|---|"]
    for lab, names in SENS_ROWS.items():
        val, std = _sens_cell(S, names)
        rows.append(f"| {lab} | {val} | {std} |")
        if lab == "N1":
            rows.append(f"| temperature | {_m(f'{S_temp:.3g}')} per K | — |")
    rows.append(f"| {', '.join(zero)} | 0 | 0 |")
    mid = 0.5 * (p["gR"] + p["alphaR"])
    return (f"**Which component dominates.** μ = {p['prefactor']:.1f} (g R − α R − 1) is a small difference of two "
            f"numbers near {mid:.0f} (g R = {p['gR']:.1f} with g = R2/(R1 R3), α R = {p['alphaR']:.1f}). The "
            "sensitivities dμ_1/d ln(value) of (26) at the nominal elements (`montecarlo.sensitivities()`, "
            "central differences; computed from (26), not measured: `scripts/docresults_electronic.py --only "
            "sensitivity`, also in `electronic_montecarlo.json`); the standard deviation of a uniform ±1 % is "
            "|dμ_1/d ln(value)| · 0.01/√3:\n\n" + "\n".join(rows) + "\n")


def _frac(sm: dict, fate: str = "chaotic, near the surface") -> str:
    """``k/n`` of a Monte Carlo configuration as ``55 % [40 %, 69 %]`` (95 % Wilson)."""
    k, n, (lo, hi) = sm["counts"][fate], sm["n"], sm["wilson95"][fate]

    def pct(x: float) -> str:
        v = 100.0 * x
        return f"{v:.0f}" if v >= 20 or v == 0 or v == 100 else f"{v:.2g}"

    return f"{pct(k / n)} % [{pct(lo)} %, {pct(hi)} %]"


def sensitivity_reading(folder: Path) -> str:
    """What the sensitivities mean for +-1 % parts and a kelvin, beside the Monte Carlo's circuits."""
    p = _part(folder, "sensitivity")
    mc = _load(folder, "electronic_montecarlo")
    S, rc = p["sensitivities"], p["rc_elements"]
    sd = math.sqrt(sum(S[e] ** 2 for e in rc)) * 0.01 / math.sqrt(3)
    lev = sum(abs(S[e]) for e in ("R1", "R2", "R3", "IS1", "N1")) / 5
    cfg = mc["configs"]
    q = cfg["rc1"]["summary"]["mu_quantiles"]
    nq = cfg["all_trim"]["summary"]["nu_quantiles"]
    circ = cfg["rc1"]["circuits"]
    mixed = sum(1 for c in circ if 0 < sum(m < 0 for m in c["mu_k"]) < 3 and c["fate"] == "chaotic, near the surface")
    return (f"So the NIC's three resistors and the diode pair set μ, each with a leverage of ~{lev:.0f}: ±1 % "
            f"resistors and capacitors give μ_1 a standard deviation of {sd:.2f} about {p['mu1']:.3f} (5–95 %: "
            f"±{Z90 * sd:.2f} if Gaussian; the Monte Carlo's ±1 % circuits: μ_k from {_m(f'{q[0]:.2f}')} to "
            f"{q[2]:.2f}), and a kelvin moves it by {abs(S['TEMP']):.2f} (note 10 of docs/errata.md). Every other "
            f"element hardly matters. The rest of (26) is tolerant: ν_k may range over {nq[0]:.2f}–{nq[2]:.2f} and "
            "the couplings may be mismatched by the ±5 % of R13–R15 and C1–C3 without losing the attractor, once "
            f"every μ_k is right. Mismatch in μ is tolerated too: at ±1 %, {mixed} of the {len(circ)} circuits have "
            "one or two μ_k < 0 and stay chaotic near the surface, fed by the others through the integrator.\n")


def _surface_threshold() -> float:
    """The Monte Carlo's rms-of-G threshold of "near the surface" (a setting of the code, not a result)."""
    root = str(Path(__file__).resolve().parents[1])
    if root not in sys.path:
        sys.path.insert(0, root)
    from linkage.electronic.montecarlo import G_RMS_SURFACE

    return float(G_RMS_SURFACE)


def montecarlo_trimmed(folder: Path) -> str:
    """The Monte Carlo's gamma over its circuits, and the trimmed builds' separation rates and rms of G."""
    mc = _load(folder, "electronic_montecarlo")
    ly = _part(folder, "lyapunov")["spice"]
    cfg = mc["configs"]
    gq = [c["summary"]["gamma_quantiles"] for c in cfg.values()]
    trim = [k for k, c in cfg.items() if c["summary"]["trim"]]

    def med(v: list[float]) -> float:
        v = sorted(v)
        n = len(v)
        return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])

    def rng(vals: list[float], digits: int = 2) -> str:
        lo, hi = f"{min(vals):.{digits}f}", f"{max(vals):.{digits}f}"
        return lo if lo == hi else f"{lo}–{hi}"

    rates = [[c["rate"] for c in cfg[k]["circuits"]] for k in trim]
    grms = [[c["G_rms"] for c in cfg[k]["circuits"]] for k in trim]
    thr = _surface_threshold()
    return (f"γ stays within {min(q[0] for q in gq):.3f}–{max(q[2] for q in gq):.3f} (5–95 % of every "
            f"configuration; R16, C4, the time unit). The trimmed builds are chaotic (separation rates "
            f"{min(map(min, rates)):.2f}–{max(map(max, rates)):.2f} per τ, median {rng([med(r) for r in rates])}; "
            f"λ1 = {_pm(ly['lambda1'], ly['lambda1_err'])} at (30)) and near the surface (rms of G: median "
            f"{rng([med(g) for g in grms])}, at most {rng([max(g) for g in grms])}, below the threshold {thr:g}), "
            "the spread of ν_k and of the couplings making some of them fluffier than (30).\n")


def designer(folder: Path) -> str:
    """What a designer would change: trimming, temperature, a cubic element (its sensitivity from (26))."""
    p = _part(folder, "sensitivity")
    cfg = {k: v["summary"] for k, v in _load(folder, "electronic_montecarlo")["configs"].items()}
    cu = p["cubic"]
    d, s1 = cu["dmu_dlnR1"], p["sensitivities"]["R1"]
    spread = Z90 * abs(d) * 0.01          # three NIC resistors +-1 %: sqrt(3) |d| 0.01/sqrt(3), 5-95 %
    return (f"- Trim R1, R4, R7 (a trimmer per subsystem) to μ_k = {p['mu1']:.3f} against the diodes actually "
            f"fitted: this alone turns {_frac(cfg['rc5'])} of ±5 % builds into {_frac(cfg['rc5_trim'])}.\n"
            "- Hold μ over temperature: either a temperature-controlled enclosure (a fraction of a kelvin: ±0.5 K "
            f"with 1 % parts leaves {_frac(cfg['rc1_temp1'])}) or a g that tracks the diodes' α (a diode or "
            f"thermistor in the NIC; the compensated row above: {_frac(cfg['all_trim'])} over 20–35 °C).\n"
            "- Or a different nonlinear element: one with almost no linear conductance (a cubic law from a "
            f"multiplier, I = β U³, instead of the diode pair), so that the NIC alone sets μ = {p['prefactor']:.1f} "
            f"(g R − 1). By (26), g R = {cu['gR']:.3f} then, and dμ/d ln R1 = −{p['prefactor']:.1f} g R = "
            f"{_m(f'{d:.3f}')}, {abs(s1) / abs(d):.0f} times less than now ({_m(f'{s1:.1f}')}); ±1 % NIC resistors "
            f"would then move μ by about ±{spread:.3f} (5–95 %, derived from (26), not simulated).\n")


#: The blocks of docs/electronic.md, by name; each function takes the results folder.
GENERATORS: dict[str, Callable[[Path], str]] = {
    "electronic-statistics-runs": statistics_runs, "electronic-statistics": statistics_table,
    "electronic-statistics-reading": statistics_reading, "electronic-lyapunov": lyapunov_table,
    "electronic-variants": variants_table, "electronic-variants-reading": variants_reading,
    "electronic-sensitivity": sensitivity_table, "electronic-sensitivity-reading": sensitivity_reading,
    "electronic-designer": designer, "electronic-montecarlo-trimmed": montecarlo_trimmed,
}
