"""The generated numbers of docs/electronic.md's sections (1) and (2): the element values through (26), the DC characteristic, the convergence in tmax and reltol.

A plugin of ``scripts/docnumbers.py`` beside ``docnumbers_electronic.py`` (whose formatting and
results-file helpers it shares): each function of ``GENERATORS`` takes the results folder and
returns the Markdown of its block, from the parts ``elements``, ``dc`` and ``convergence`` of
``docs/results/electronic_checks.json`` (``scripts/docresults_electronic.py --only elements,dc,convergence``).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from pathlib import Path


def _base():
    """``docnumbers_electronic.py`` (the helpers), loaded from beside this file."""
    path = Path(__file__).with_name("docnumbers_electronic.py")
    spec = importlib.util.spec_from_file_location("docnumbers_electronic_helpers", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


_B = _base()
_m, _part, _pm, _pow10, _sci, _src, _z = _B._m, _B._part, _B._pm, _B._pow10, _B._sci, _B._src, _B._z


def _agree(vals: dict, fmt: str) -> str:
    """One value where the diode pair and the polynomial agree to the digits shown, else both."""
    a, b = format(vals["pair"], fmt), format(vals["poly"], fmt)
    return a if a == b else f"{a} (pair) / {b} (polynomial)"


def elements_table(folder: Path) -> str:
    """The table netlist vs (30) through (26), the diode pair's IS, N and dmu/dT (computed, not measured)."""
    p = _part(folder, "elements")
    eq, pap, d = p["netlist"], p["paper"], p["dmu_dT"]
    rows = [f"| {lab} | {_agree({n: eq[n][k] for n in eq}, f)} | {pap[k]:g} |" for k, lab, f in
            (("mu", "μ", ".6f"), ("nu", "ν", ".6f"), ("gamma", "γ", ".6f"), ("Omega", "Ω", ".5f"))]
    rows += [f"| μ at R1 = R4 = R7 = {p['R1_hard'] / 1e3:g} kΩ | {_agree(p['mu_R1_2500'], '.5f')} | "
             f"{p['paper_mu_R1_2500']:g} |", f"| μ with the op-amps' A0 = {_pow10(p['A0'])} (`mu_eff`) | "
             f"{_agree({n: eq[n]['mu_eff'] for n in eq}, '.6f')} | — |"]
    dev = max(abs(p["alpha_taylor"] / p["alpha"] - 1), abs(p["beta_taylor"] / p["beta"] - 1))
    return ("From the netlist's `.param` values as the Python side reads them (`equation_parameters(element_values())`, "
            "both nonlinear-element variants, one value where they agree to the digits shown; computed from (26), not "
            "measured: `scripts/docresults_electronic.py --only elements`):\n\n| | netlist | (30) |\n|---|---|---|\n"
            + "\n".join(rows) + f"\n\nThe diodes' IS = {p['IS'] * 1e6:.9f} µA, N = {p['N']:.9f} give α = "
            f"1/{1 / p['alpha']:.0f} S and β = {p['beta']:g} A/V³ at 27 °C to {_sci(dev, 1)} (relative). μ moves by "
            f"dμ/dT = {_m(f'{d:.2f}')} per kelvin ({abs(d) / eq['pair']['mu']:.0f} times μ itself; a central difference "
            f"over ±{p['dT']:g} K): the pair's α grows {p['alpha_35_over_27']:.2f}-fold between 27 and 35 °C "
            "([note 10](errata.md#note-10-the-temperature-sensitivity-of-μ-not-an-erratum)).\n")


def dc_characteristic(folder: Path) -> str:
    """The ngspice .dc sweep of the pair against its formula and against alpha U + beta U^3."""
    p = _part(folder, "dc")
    c, a, umv = p["checks"]["27"], p["alpha"], p["umax"] * 1e3
    temps = " and ".join(f"{_sci(v['formula_rel_dev'])} at {t} °C" for t, v in p["checks"].items())
    return ("**The DC characteristic** (`dc_check`, an ngspice `.dc` sweep of `diode_dc.cir`; "
            f"{_src(p['meta'])}): ngspice's current equals 2 IS sinh(U/(N Vt)) + 2 gmin U to {temps} (relative to its "
            "largest value: the Python side's constants and temperature law are ngspice's). A least-squares αU + βU³ "
            f"over |U| ≤ {umv:g} mV gives α = {_sci(c['alpha_fit'], 6)} S (1/{1 / a:.0f} = {_sci(a, 6)}, "
            f"{_sci(c['alpha_fit'] / a - 1, 1)}) and β = {c['beta_fit']:.6f} A/V³ "
            f"({_m(format(100 * (c['beta_fit'] / p['beta'] - 1), '+.2f'))} %: the U⁵ term of sinh, (U/NVt)²/20 = "
            f"{_sci(p['u5_term'])} at {umv:g} mV); αU + βU³ with the paper's α, β reproduces the simulated current to "
            f"{_sci(c['cubic_rel_dev'])} of its largest value over that range, {100 * abs(p['far']['rel_dev']):.1f} % "
            f"at {p['far']['U'] * 1e3:.0f} mV.\n")


def _row(r: dict, demod: bool, dflt: dict) -> str:
    o = ["" if r[k] is None else _z(r[k]).lstrip("+") for k in ("order_err", "order_err_demod")]
    tag = " (default)" if not demod and (r["tmax"], r["reltol"]) == (dflt["tmax"], dflt["reltol"]) else ""
    return (f"| {r['tmax']:.3g} | {r['reltol']:.0e}{tag} | {r['err']:.2e} | {o[0]} |"
            + (f" {r['err_demod']:.2e} | {o[1]} |" if demod else "") + f" {r['timepoints']:.0f} | {r['rejected']:.0f} |\n")


def convergence_tables(folder: Path) -> str:
    """The setting of the trajectory study and its two tables: errors and orders in tmax and in reltol."""
    p = _part(folder, "convergence")
    s, t_us, head = p["study"], p["study"]["T"] * p["t0_s"] * 1e6, "| tmax (s) | reltol | error (θ, u, w) | order |"
    return (f"From a state on the attractor (seed {s['seed']}, after {s['tau0']:g} τ of (27)), the ngspice run and the "
            "netlist's own equations (`linkage.electronic.reference`: (22)–(24) written element by element, finite A0 "
            f"included, integrated by DOP853 at rtol {_pow10(p['reference_rtol'])}) are compared after {s['T']:g} τ "
            f"({t_us:.0f} µs, {t_us * 1e-6 * p['F5']:.0f} carrier periods), at the run's last point (an exact solver "
            "point). Error: the largest difference over (θ, u, w) in the units of (25); separately over the "
            f"demodulator's outputs (V). {'Polynomial element' if s['nle'] == 'poly' else 'The diode pair'} "
            f"({_src(p['meta'])}; one ngspice process at a time).\n\n{head} error demod (V) | order | time points | "
            "rejected |\n|---|---|---|---|---|---|---|---|\n" + "".join(_row(r, True, p["defaults"]) for r in s["tmax_sweep"])
            + f"\n{head} time points | rejected |\n|---|---|---|---|---|---|\n"
            + "".join(_row(r, False, p["defaults"]) for rows in s["reltol_sweep"] for r in rows))


def _holds(ok: bool, what: str) -> None:
    if not ok:
        raise ValueError(f"the convergence study no longer shows that {what}: rewrite the reading in docs/electronic.md "
                         "and scripts/docnumbers_electronic.py")


def convergence_reading(folder: Path) -> str:
    """What the tables say (each conclusion checked on the stored numbers), and the model's distance to (27)."""
    p = _part(folder, "convergence")
    s, d, us, ly = p["study"], p["defaults"], lambda r: f"{r['tmax'] * 1e6:g} µs", _part(folder, "lyapunov")["spice"]
    rows_t, (coarse, fine), m, T = s["tmax_sweep"], s["reltol_sweep"], s["model"], f"{s['T']:g} τ"
    orders, c0, tight, runs = [r["order_err"] for r in rows_t[1:]], coarse[0], coarse[1:], [*rows_t, *coarse, *fine]
    worst, cheap = max(tight, key=lambda r: r["err"]), min(runs, key=lambda r: r["timepoints"])
    _holds(all(1.8 < o < 2.3 for o in orders), "the order in tmax is 2")
    _holds(min(r["err"] for r in tight) >= c0["err"], "tightening reltol at the default tmax does not help")
    _holds((cheap["tmax"], cheap["reltol"]) == (d["tmax"], d["reltol"]), "the default is the cheapest setting")
    return (f"What they say. The trapezoidal rule's order 2 in the step ({min(orders):.2f}–{max(orders):.2f}) as long "
            f"as the step is tmax (reltol = {_pow10(rows_t[0]['reltol'])}: no rejections for tmax ≤ "
            f"{max(r['tmax'] for r in rows_t if r['rejected'] == 0) * 1e6:g} µs, {rows_t[0]['rejected']:.0f} at "
            f"{us(rows_t[0])}). At the default reltol = {_pow10(d['reltol'])} the step is tmax throughout "
            f"({c0['timepoints']:.0f} time points for {s['T'] * p['t0_s'] / c0['tmax']:.0f} steps of tmax, "
            f"{c0['rejected']:.0f} rejected) and tmax sets the accuracy ({_sci(c0['err'])} over {T} at {us(c0)}); at "
            f"{us(fine[0])} the Newton iteration's tolerance (reltol·|v| + vntol) has taken over ({_sci(fine[0]['err'])}, "
            f"where order 2 from {us(c0)} would give {_sci(c0['err'] * (fine[0]['tmax'] / c0['tmax']) ** 2)}; "
            f"{_sci(fine[1]['err'])} at reltol = {_pow10(fine[1]['reltol'])}). Tightening reltol at tmax = {us(c0)} "
            "does not help: the truncation-error control then rejects and shortens steps irregularly "
            f"({', '.join(format(r['rejected'], '.0f') for r in tight)} rejected at reltol = "
            f"{', '.join(_pow10(r['reltol']) for r in tight)}), and the error grows (up to {_sci(worst['err'])} at "
            f"{_pow10(worst['reltol'])}) and is still {_sci(tight[-1]['err'])} at {_pow10(tight[-1]['reltol'])}, above "
            f"the default's. So: reduce tmax, keep reltol at {_pow10(d['reltol'])}–{_pow10(fine[1]['reltol'])}. The "
            f"default ({us(c0)}, {_pow10(d['reltol'])}) is the cheapest of the {len(runs)} settings run "
            f"({cheap['timepoints']:.0f} time points); its error over {T}, {_sci(c0['err'])}, is far below what chaos "
            f"does with it in a few tens of τ (λ1 = {_pm(ly['lambda1'], ly['lambda1_err'])} per τ).\n\n"
            "The reference equations themselves are (27) through (25) when idealised (A0 → 10¹², polynomial element): "
            f"the distance to the project's `circuit` kernel after {T} is {_sci(m['ideal_vs_27'])} (RK4 at dt = "
            f"{p['dt_27']:g}), which holds the derivation of (27) from the circuit, the cos ωt of erratum 9 included, "
            f"element by element. The nominal netlist differs from (27) by {_sci(m['nominal_vs_27'])} after {T} "
            f"(polynomial; {_sci(m['nominal_pair_vs_27'])} with the pair): the op-amps' finite gain (μ_eff − μ = "
            f"{_sci(m['mu_eff'] - m['mu'])}) and the U⁵ term.\n")


# --- (3) statistics --------------------------------------------------------------------------


GENERATORS: dict[str, Callable[[Path], str]] = {
    "electronic-elements": elements_table, "electronic-dc": dc_characteristic,
    "electronic-convergence": convergence_tables, "electronic-convergence-reading": convergence_reading,
}
