"""Sections of long-run statistics: <W> versus mu (Figs. 7, 12), Lyapunov exponents (8, 13, 23), angles (5, 9, 14, 24)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from linkage.report import config as C
from linkage.report import figures as F
from linkage.report import tasks as T
from linkage.report.measures import (
    angle_verdict,
    classify,
    cycle_onset,
    quantile_error,
    transition_mu,
)
from linkage.report.page import Item, Row, Section
from linkage.report.sections.common import CIRC, HINGE_ENERGY, HINGE_SELF, POT, TWIN_DT, twin_failed
from linkage.report.sections.floquet import floquet_item, floquet_task
from linkage.report.tasks import Context, fmt

# =================================================================== Figs. 7, 12


def _energy_settings(ctx: Context, dt: float | None = None, twin: bool = False) -> dict[str, Any]:
    r = ctx.res
    if twin:
        return {"dt": TWIN_DT, "T": r.twin_energy_T, "transient": r.twin_energy_transient,
                "every": 10, "blocks": r.blocks}
    return {"dt": dt, "T": r.energy_T, "transient": r.energy_transient, "every": 10, "blocks": r.blocks}


def _curve(ds, var: str, label: str, **style) -> dict:
    ok = ds["point_ok"].values.astype(bool)
    err = f"{var}_err"
    return {"x": ds["mu"].values[ok], "y": ds[var].values[ok],
            "err": ds[err].values[ok] if err in ds else None, "label": label, "style": style}


def _ds_numbers(ds, vars_: tuple[str, ...]) -> dict[str, Any]:
    out: dict[str, Any] = {"mu": ds["mu"].values.tolist(), "file": ds.attrs.get("report_file"),
                           "points_ok": int(ds["point_ok"].sum())}
    for v in vars_:
        for name in (v, f"{v}_err"):
            if name in ds:
                out[name] = ds[name].values.tolist()
    return out


def energy_vs_mu(ctx: Context) -> Section:
    """Mean and standard deviation of W versus mu (Figs. 7, 12), the twin beside the hinge model."""
    r = ctx.res
    sec = Section("energy", "Mean and spread of W versus μ (Figs. 7, 12)",
                  f"Each point: W sampled over T = {r.energy_T:g} after a transient of "
                  f"{r.energy_transient:g}, error bars from {r.blocks} batch means.")
    it = Item("fig07", "Fig. 7 — ⟨W⟩ and σ_W versus μ, self-rotators with hinge constraint (19), ν = 1.5",
              "The mean kinetic energy and its standard deviation grow with the supercriticality μ.")
    ds = T.sweep(ctx, "fig07_hinge_energy", "hinge", "energy", r.energy_mu_hinge, HINGE_SELF,
                 _energy_settings(ctx))
    curves = [_curve(ds, "W_mean", "(19): ⟨W⟩"), _curve(ds, "W_std", "(19): σ_W", ls="--", mfc="white")]
    it.numbers["hinge"] = _ds_numbers(ds, ("W_mean", "W_std"))
    try:
        dt_ = T.sweep(ctx, "fig07_twin_energy", "twin", "energy", r.twin_energy_mu, HINGE_SELF,
                      _energy_settings(ctx, twin=True))
        curves += [_curve(dt_, "W_mean", "twin: ⟨W⟩", marker="D", ls="none", ms=5),
                   _curve(dt_, "W_std", "twin: σ_W", marker="D", ls="none", ms=5, mfc="white")]
        it.numbers["twin"] = _ds_numbers(dt_, ("W_mean", "W_std"))
    except Exception as exc:
        twin_failed(it, "energy sweep", exc)
    it.figures.append(ctx.fig(F.sweep_figure(curves, ctx.fig_dir, "fig07_energy",
                                             "Fig. 7: hinge constraint, law (18), ν = 1.5", F.LABEL["W"])))
    h = it.numbers["hinge"]
    Wm = np.asarray(h["W_mean"], dtype=float)
    mono = bool(np.all(np.diff(Wm[np.isfinite(Wm)]) > 0))
    it.rows.append(Row("⟨W⟩ versus μ", "grows with μ", "monotonic increase" if mono else "not monotonic",
                       f"{len(Wm)} values of μ in [{min(h['mu']):g}, {max(h['mu']):g}]"))
    mus = np.asarray(h["mu"])
    for mu in (0.06, 0.39):
        k = int(np.argmin(np.abs(mus - mu)))
        it.rows.append(Row(f"⟨W⟩, σ_W at μ = {mus[k]:g}", "(plotted only)",
                           f"{fmt(h['W_mean'][k], h['W_mean_err'][k])}, {fmt(h['W_std'][k])}",
                           f"bound 3μ/(2ν) = {fmt(3 * mus[k] / (2 * C.NU))} (all disks at ±√(μ/ν))"))
    if "twin" in it.numbers:
        tn = it.numbers["twin"]
        for k, mu in enumerate(tn["mu"]):
            j = int(np.argmin(np.abs(mus - mu)))
            it.rows.append(Row(f"twin ⟨W⟩ at μ = {mu:g}", "(the paper has no twin)",
                               fmt(tn["W_mean"][k], tn["W_mean_err"][k]),
                               f"(19) at μ = {mus[j]:g}: {fmt(h['W_mean'][j])}"))
    sec.items.append(it)

    it = Item("fig12", "Fig. 12 — ⟨W⟩ and σ_W versus μ, potential interaction (21), ν = 1.5",
              "Like Fig. 7 at small μ; at μ ≈ 0.54 the nature of the dynamics changes: chaos gives "
              "way to a regular regime (a limit cycle).")
    ds = T.sweep(ctx, "fig12_potential_energy", "potential", "energy", r.energy_mu_potential, POT,
                 _energy_settings(ctx))
    curves = [_curve(ds, "W_mean", "(21): ⟨W⟩"), _curve(ds, "W_std", "(21): σ_W", ls="--", mfc="white")]
    mus = ds["mu"].values
    curves.append({"x": mus, "y": 3 * mus / (2 * C.NU), "label": "3μ/(2ν): uniform rotation",
                   "style": {"marker": "", "ls": ":", "color": "grey"}})
    it.numbers["potential"] = _ds_numbers(ds, ("W_mean", "W_std"))
    it.figures.append(ctx.fig(F.sweep_figure(curves, ctx.fig_dir, "fig12_energy",
                                             "Fig. 12: potential interaction (21), ν = 1.5", F.LABEL["W"],
                                             vline=_transition_marks(ctx, it))))
    p = it.numbers["potential"]
    mu_lc = cycle_onset(p["mu"], p["W_mean"], p["W_std"])
    it.numbers["limit_cycle_from_mu"] = mu_lc
    before = [m for m in p["mu"] if mu_lc is not None and m < mu_lc]
    it.rows.append(Row("change of regime (chaos → limit cycle)", "μ ≈ 0.54",
                       "none within the grid" if mu_lc is None else
                       f"between μ = {before[-1] if before else float('nan'):g} and {mu_lc:g}",
                       "σ_W/⟨W⟩ < 1e-3 from there on; see Fig. 13 for the exponents"))
    if mu_lc is not None:
        k = p["mu"].index(mu_lc)
        it.rows.append(Row(f"⟨W⟩ on the limit cycle (μ = {mu_lc:g})", "a regular regime",
                           fmt(p["W_mean"][k]), f"3μ/(2ν) = {fmt(3 * mu_lc / (2 * C.NU))}: the uniform "
                           "rotation θ_k = φ − 2πk/3"))
    sec.items.append(it)
    return sec


def _transition_marks(ctx: Context, it: Item) -> list[tuple[float, str, str]]:
    """The vertical lines of Figs. 12, 13: mu_c from the Floquet exponents (cached) and the paper's 0.54."""
    marks = [(C.MU_POTENTIAL_TRANSITION, "paper: μ ≈ 0.54", "--")]
    try:
        mu_c = float(floquet_task(ctx, tuple(ctx.res.floquet_mu))["mu_c"])
    except Exception as exc:
        if isinstance(exc, KeyboardInterrupt):
            raise
        it.text += f" μ_c not drawn ({type(exc).__name__}: {exc})."
        return marks
    it.numbers["mu_c_floquet"] = mu_c
    return [(mu_c, rf"$\mu_c$ = {mu_c:.4f} (Floquet exponents)", "-"), *marks]


# =================================================================== Figs. 8, 13, 23 (+ stated numbers)


def _lyap_settings(ctx: Context, system: str, params: dict[str, Any]) -> dict[str, Any]:
    r = ctx.res
    h = T.default_dt(system, params)
    return {"dt": h, "T": r.lyap_T, "transient": r.lyap_transient,
            "ortho_every": T.ortho_every(h, r.ortho_time), "blocks": r.blocks}


def lyapunov_vs_mu(ctx: Context) -> Section:
    """Lyapunov exponents versus mu (Figs. 8, 13, 23) and the exponents the text states (kappa = 0.70)."""
    r = ctx.res
    sec = Section("lyapunov", "Lyapunov exponents (Figs. 8, 13, 23, and the numbers of §§ 1-2)",
                  f"Benettin's method with QR every {r.ortho_time:g} time units, averaged over "
                  f"T = {r.lyap_T:g} after {r.lyap_transient:g}, restricted to the physical tangent "
                  f"space (the two perturbations that violate the constraint excluded); error bars: "
                  f"standard error over {r.blocks} segments.")
    # ---- stated numbers: geodesic kappa, the energy-surface oscillator, the twin
    it = Item("lyap_stated", "Exponents stated in the text: geodesic flow (8) and the oscillator (16)",
              "Geodesic flow: λ = ±κ√W with κ = 0.70, plus two zeros. Oscillator (16) on its energy "
              "surface W = μ/(2ν): κ√W, 0, −κ√W and −2μ (two non-physical zeros excluded).")
    geo = T.lyapunov(ctx, "lyap_geodesic", "geodesic", {"W": C.W_GEODESIC}, T=r.stated_lyap_T,
                     transient=0.0, ortho_time=r.ortho_time)
    kap = geo["exponents"][0] / math.sqrt(C.W_GEODESIC)
    kap_err = geo["stderr"][0] / math.sqrt(C.W_GEODESIC)
    it.numbers["geodesic"] = {**_lyap_nums(geo), "kappa": kap, "kappa_err": kap_err, "W": C.W_GEODESIC}
    lw = C.KAPPA * math.sqrt(C.W_GEODESIC)
    groups = [(f"(8), W = {C.W_GEODESIC}", [lw, 0, 0, -lw], list(geo["exponents"]), list(geo["stderr"]))]
    mu = C.MU_ENERGY
    Ws = mu / (2 * C.NU)
    en = T.lyapunov(ctx, "lyap_energy", "hinge", {**HINGE_ENERGY, "mu": mu}, T=r.stated_lyap_T,
                    transient=r.lyap_transient, ortho_time=r.ortho_time)
    stated_en = [C.KAPPA * math.sqrt(Ws), 0.0, -C.KAPPA * math.sqrt(Ws), -2 * mu]
    en_sorted = sorted(stated_en, reverse=True)
    it.numbers["energy_law"] = {**_lyap_nums(en), "stated": en_sorted, "W_star": Ws, "mu": mu}
    groups.append((f"(16), μ = {mu:g}", en_sorted, list(en["exponents"]), list(en["stderr"])))
    it.rows += [
        Row("κ = λ1/√W of the geodesic flow", "0.70", fmt(kap, kap_err),
            f"λ = {fmt(geo['exponents'][0], geo['stderr'][0])} at W = 0.3; T = {r.stated_lyap_T:g}"),
        Row("geodesic: the two middle exponents", "0, 0",
            ", ".join(fmt(x) for x in geo["exponents"][1:3]), "flow direction and energy shift"),
        Row("geodesic: λ1 + λ4", "0 (conservative)", fmt(geo["exponents"][0] + geo["exponents"][-1])),
        Row(f"(16) at μ = {mu:g}", ", ".join(fmt(x) for x in en_sorted),
            ", ".join(fmt(x, e) for x, e in zip(en["exponents"], en["stderr"])),
            f"W = μ/(2ν) = {fmt(Ws)}, κ = 0.70"),
    ]
    try:
        tw = T.lyapunov(ctx, "lyap_twin_geodesic", "twin", {"torque": "none", "W": C.W_GEODESIC},
                        T=r.twin_lyap_T, transient=0.0, ortho_time=r.ortho_time, dt=TWIN_DT)
        kt = tw["exponents"][0] / math.sqrt(C.W_GEODESIC)
        # the zero exponents' finite-T bias: a perturbation of the energy grows linearly (the
        # shear of a conservative flow), |v| ~ t, so over [t0, t0 + T] it reads ln(1 + T/t0)/T
        t0 = tw.get("tangent_transient", math.nan)  # (absent from a cache of an older version)
        bias = math.log1p(tw["T"] / t0) / tw["T"] if t0 > 0 else math.nan  # (NaN: not drawn)
        z = [(tw["exponents"][i] - sg * bias) / tw["stderr"][i] for i, sg in ((1, 1), (2, -1))]
        it.numbers["twin_geodesic"] = {**_lyap_nums(tw), "kappa": kt,
                                       "kappa_err": tw["stderr"][0] / math.sqrt(C.W_GEODESIC),
                                       "shear_bias": bias, "tangent_transient": t0,
                                       "zero_z_after_bias": z}
        groups.insert(1, ("twin, no torque, W = 0.3", [lw, 0, 0, -lw], list(tw["exponents"]),
                          list(tw["stderr"]), bias))
        it.rows.append(Row("twin: κ = λ1/√W (no torque, r = 0.1)", "0.70 (r → 0, massless rods)",
                           fmt(kt, it.numbers["twin_geodesic"]["kappa_err"]),
                           f"exponents {', '.join(fmt(x) for x in tw['exponents'])}; T = {r.twin_lyap_T:g}"))
        it.rows.append(Row("twin: Λ2, Λ3 minus the finite-T shear bias ±ln(1 + T/t0)/T",
                           "0, 0", ", ".join(fmt(x) for x in z) + " σ",
                           f"bias {fmt(bias)} (T = {tw['T']:g}, tangent transient t0 = {t0:g}); "
                           f"raw {', '.join(fmt(tw['exponents'][i], tw['stderr'][i]) for i in (1, 2))}"))
    except Exception as exc:
        twin_failed(it, "Lyapunov spectrum", exc)
    it.figures.append(ctx.fig(F.bars_figure(groups, ctx.fig_dir, "lyap_stated",
                                            "Exponents stated in the text (grey) and measured")))
    sec.items.append(it)

    # ---- Fig. 8: hinge, law (18)
    it = Item("fig08", "Fig. 8 — Lyapunov exponents of the self-rotators with hinge constraint (19), ν = 1.5",
              "Four exponents (two non-physical ones excluded) depend smoothly on μ; 'the same "
              "reasoning is valid as for the previous model' (16): one positive (≈ κ√W), one zero, "
              "two negative.")
    ds = T.sweep(ctx, "fig08_hinge_lyapunov", "hinge", "lyapunov", r.lyap_mu_hinge, HINGE_SELF,
                 _lyap_settings(ctx, "hinge", {**HINGE_SELF, "mu": 0.06}))
    curves = _lyap_curves(ds, "(19)")
    it.numbers["hinge"] = _ds_numbers(ds, ("lyapunov", "lyapunov_sum"))
    # kappa sqrt<W> from the energy sweep of Fig. 7 (same system), where available
    try:
        en = T.sweep(ctx, "fig07_hinge_energy", "hinge", "energy", r.energy_mu_hinge, HINGE_SELF,
                     _energy_settings(ctx))
        mus = ds["mu"].values
        Wi = np.interp(mus, en["mu"].values, en["W_mean"].values)
        curves.append({"x": mus, "y": C.KAPPA * np.sqrt(Wi), "label": r"$\pm 0.70\sqrt{\langle W\rangle}$",
                       "style": {"marker": "", "ls": ":", "color": "black"}})
        curves.append({"x": mus, "y": -C.KAPPA * np.sqrt(Wi), "label": "_", "style":
                       {"marker": "", "ls": ":", "color": "black"}})
        lam1 = ds["lyapunov"].sel(exponent=1).values
        kap_mu = lam1 / np.sqrt(Wi)
        it.numbers["kappa_eff"] = kap_mu.tolist()
        it.rows.append(Row("λ1/√⟨W⟩ over μ", "κ = 0.70 (as for (16))",
                           f"{fmt(np.nanmin(kap_mu))} … {fmt(np.nanmax(kap_mu))}",
                           f"mean {fmt(np.nanmean(kap_mu))} over {len(mus)} values of μ"))
    except Exception as exc:
        if isinstance(exc, KeyboardInterrupt):
            raise
        it.text += f" κ√⟨W⟩ reference not drawn ({type(exc).__name__}: {exc})."
    it.figures.append(ctx.fig(F.sweep_figure(curves, ctx.fig_dir, "fig08_lyapunov",
                                             "Fig. 8: hinge constraint, law (18), ν = 1.5",
                                             F.LABEL["lyap"], hline=0.0)))
    L = ds["lyapunov"].values
    it.rows.append(_signature_row(L, ds["lyapunov_err"].values, ds["mu"].values, "one +, one 0, two −",
                                  (1, 1, 2)))
    sec.items.append(it)

    # ---- Fig. 13: potential
    it = Item("fig13", "Fig. 13 — Lyapunov exponents of the potential model (21), ν = 1.5",
              "All six exponents count. At small μ: one positive, one zero, the rest negative, smooth "
              "in μ; chaos up to μ ≈ 0.54, then a limit cycle (largest exponent zero, others negative).")
    ds = T.sweep(ctx, "fig13_potential_lyapunov", "potential", "lyapunov", r.lyap_mu_potential, POT,
                 _lyap_settings(ctx, "potential", {**POT, "mu": 0.06}))
    it.numbers["potential"] = _ds_numbers(ds, ("lyapunov", "lyapunov_sum"))
    lam1 = ds["lyapunov"].sel(exponent=1).values
    thresh = 0.015
    mt = transition_mu(ds["mu"].values, lam1, thresh)
    it.numbers["transition_mu"] = mt
    it.numbers["transition_threshold"] = thresh
    it.figures.append(ctx.fig(F.sweep_figure(_lyap_curves(ds, "(21)"), ctx.fig_dir, "fig13_lyapunov",
                                             "Fig. 13: potential interaction (21), ν = 1.5",
                                             F.LABEL["lyap"], hline=0.0, vline=_transition_marks(ctx, it))))
    step = float(np.min(np.diff(ds["mu"].values))) if ds.sizes["mu"] > 1 else float("nan")
    it.rows += [
        Row("end of chaos (λ1 falls to 0)", "μ ≈ 0.54",
            "not within the grid" if mt is None else f"λ1 < {thresh:g} from μ = {mt:g} on",
            f"grid step {fmt(step)}"),
    ]
    mus = ds["mu"].values
    L, E = ds["lyapunov"].values, ds["lyapunov_err"].values
    small = mus <= 0.3
    if small.any():
        row = _signature_row(L[small], E[small], mus[small], "one +, one 0, four − (small μ)", (1, 1, 4))
        row.quantity += " for μ ≤ 0.3"
        it.rows.append(row)
    if mt is not None:
        cyc = mus >= mt
        row = _signature_row(L[cyc], E[cyc], mus[cyc], "largest 0, the others − (limit cycle)", (0, 1, 5))
        row.quantity += f" for μ ≥ {mt:g}"
        it.rows.append(row)
    sec.items.append(it)
    sec.items.append(floquet_item(ctx, {"mu": mus.tolist(), "lambda1": lam1.tolist()}))

    # ---- Fig. 23: circuit (27)
    it = Item("fig23", "Fig. 23 — Lyapunov exponents of the circuit model (27) versus μ",
              "Seven exponents: in the whole range of μ one positive, two close to zero, the others "
              "negative, depending smoothly on μ (ν = 1.73156, γ = 0.05, Ω = 20.1062).")
    cfix = {"nu": C.CIRCUIT["nu"], "gamma": C.CIRCUIT["gamma"], "Omega": C.CIRCUIT["Omega"]}
    ds = T.sweep(ctx, "fig23_circuit_lyapunov", "circuit", "lyapunov", r.lyap_mu_circuit, cfix,
                 _lyap_settings(ctx, "circuit", {**cfix, "mu": C.CIRCUIT["mu"]}))
    it.numbers["circuit"] = _ds_numbers(ds, ("lyapunov", "lyapunov_sum"))
    it.figures.append(ctx.fig(F.sweep_figure(_lyap_curves(ds, "(27)"), ctx.fig_dir, "fig23_lyapunov",
                                             "Fig. 23: circuit model (27), parameters (30) but μ",
                                             F.LABEL["lyap"], hline=0.0)))
    it.rows.append(_signature_row(ds["lyapunov"].values, ds["lyapunov_err"].values, ds["mu"].values,
                                  "one +, two ≈ 0, four −", (1, 2, 4)))
    sec.items.append(it)
    return sec


def _lyap_nums(res: dict) -> dict[str, Any]:
    return {"exponents": np.asarray(res["exponents"]).tolist(), "stderr": np.asarray(res["stderr"]).tolist(),
            "T": res["T"], "dt": res["dt"], "ortho_every": res["ortho_every"], "sum": res["sum"]}


def _lyap_curves(ds, eq: str) -> list[dict]:
    marks = "os^vDx+*"
    out = []
    for i, e in enumerate(ds["exponent"].values):
        sub = ds.sel(exponent=int(e))
        out.append(_curve(sub, "lyapunov", f"{eq}: $\\Lambda_{{{int(e)}}}$", marker=marks[i % 8]))
    return out


def _signature_row(L: np.ndarray, err: np.ndarray, mus, paper: str, want: tuple[int, int, int]) -> Row:
    """The row comparing the signatures (+, ~0, -) of the spectra L (n_mu, k) with ``want``."""
    sigs = [classify(L[i], err[i]) for i in range(L.shape[0])]
    good = sum(s == want for s in sigs)
    groups: dict[tuple[int, int, int], list[float]] = {}
    for s_, mu in zip(sigs, mus):
        groups.setdefault(s_, []).append(float(mu))
    text = "; ".join(f"({a} +, {b} ≈ 0, {c} −) at μ = {', '.join(f'{m:g}' for m in ms)}"
                     if len(ms) < len(sigs) else f"({a} +, {b} ≈ 0, {c} −) at every μ"
                     for (a, b, c), ms in groups.items())
    return Row("signature of the spectrum (+, ≈0, −)", paper, f"{good} of {len(sigs)} values of μ match",
               text)


# =================================================================== Figs. 5, 9, 14, 24


def _quantile_errors(phi) -> dict[str, float]:
    """Block-bootstrap standard errors (degrees) of the 0.1 % and 1 % quantiles of the angles ``phi`` (rad)."""
    out = {}
    for key, q in (("phi_q001_err_deg", 0.001), ("phi_q01_err_deg", 0.01)):
        out[key] = math.degrees(quantile_error(phi, q)[1])
    return out


def angle_histograms(ctx: Context) -> Section:
    """Histograms of the angles between stable and unstable subspaces (Figs. 5, 9, 14, 24)."""
    r = ctx.res
    sec = Section("angles", "Angle criterion of hyperbolicity (Figs. 5, 9, 14, 24)",
                  f"Angles φ between the unstable direction (forward vector) and the stable + neutral "
                  f"subspace (adjoint vector backwards), one every {r.ortho_time:g} time units over "
                  f"T = {r.angle_T:g} after a transient of {r.angle_transient:g}. Our reading: "
                  "'separated from zero' if min φ > 5°, 'reaches zero' if the 0.1 % quantile < 2°.")
    groups = [
        ("fig05", "Fig. 5 — angles for the oscillator with invariant energy surface (16), ν = 1.5",
         "At μ = 0.12 and 0.75 the distributions are clearly away from zero: hyperbolic.",
         [(f"(16), μ = {m:g}", "hinge", {**HINGE_ENERGY, "mu": m}, "away from zero")
          for m in C.MU_ANGLES_ENERGY]),
        ("fig09", "Fig. 9 — angles for the self-rotators with hinge constraint (19), ν = 1.5",
         "At μ = 0.06 and 0.39 the distributions are clearly away from zero: hyperbolic.",
         [(f"(19), μ = {m:g}", "hinge", {**HINGE_SELF, "mu": m}, "away from zero")
          for m in C.MU_ANGLES_SELF]),
        ("fig14", "Fig. 14 — angles for the potential model (21), ν = 1.5",
         "At μ = 0.06 the distribution is separated from zero (hyperbolic); at μ = 0.39 angles "
         "near zero have positive probability (tangencies: not hyperbolic).",
         [("(21), μ = 0.06", "potential", {**POT, "mu": 0.06}, "away from zero"),
          ("(21), μ = 0.39", "potential", {**POT, "mu": 0.39}, "reaches zero")]),
        ("fig24", "Fig. 24 — angles for the circuit models (27), (29) and (21)",
         "At μ = 0.07497 (R1 = 2.53 kΩ) all three are away from zero (hyperbolic); at μ = 0.4544 "
         "(R1 = 2.5 kΩ) all three show angles around zero (not hyperbolic).",
         [(f"({k}) {name}, μ = {m:g}", name, {**p, "mu": m}, want)
          for m, want in ((C.CIRCUIT["mu"], "away from zero"), (C.MU_CIRCUIT_NONHYPERBOLIC, "reaches zero"))
          for k, name, p in (("27", "circuit", {**CIRC, "Omega": C.CIRCUIT["Omega"]}),
                             ("29", "circuit-averaged", CIRC),
                             ("21", "potential", {"torque": "self", "nu": CIRC["nu"]}))]),
    ]
    for key, title, paper, runs, in groups:
        it = Item(key, title, paper)
        panels = []
        for label, name, params, want in runs:
            a = T.angles(ctx, f"{key}_{name}_mu{params['mu']:g}", name, params, T=r.angle_T,
                         transient=r.angle_transient, interval=r.ortho_time)
            panels.append((label, a["phi"]))
            dmin, dq = math.degrees(a["phi_min"]), math.degrees(a["phi_q001"])
            it.numbers[label] = {"phi_min_deg": dmin, "phi_q001_deg": dq,
                                 **_quantile_errors(a["phi"]),
                                 "phi_q01_deg": math.degrees(a["phi_q01"]),
                                 "phi_median_deg": math.degrees(a["phi_median"]), "n": int(a["n"]),
                                 "lambda1_forward": a["lambda1_forward"],
                                 "lambda1_adjoint": a["lambda1_adjoint"], "verdict": angle_verdict(dmin, dq)}
            num = it.numbers[label]
            it.rows.append(Row(label, want, f"min {dmin:.1f}°, 0.1 % quantile {dq:.2f} ± "
                               f"{num['phi_q001_err_deg']:.2f}°, 1 % quantile "
                               f"{math.degrees(a['phi_q01']):.2f} ± {num['phi_q01_err_deg']:.2f}°, "
                               f"median {math.degrees(a['phi_median']):.1f}°",
                               f"{angle_verdict(dmin, dq)} ({int(a['n'])} angles)"))
        if key == "fig09" and r.twin_angle_T > 0:
            label = "MuJoCo twin, μ = 0.06"
            try:
                a = T.angles(ctx, "fig09_twin_mu0.06", "twin", {**HINGE_SELF, "mu": 0.06}, T=r.twin_angle_T,
                             transient=r.angle_transient, interval=r.twin_angle_interval or r.ortho_time,
                             dt=TWIN_DT, align=r.twin_angle_align)
                panels.append((label, a["phi"]))
                dmin, dq = math.degrees(a["phi_min"]), math.degrees(a["phi_q001"])
                it.numbers[label] = {"phi_min_deg": dmin, "phi_q001_deg": dq, "n": int(a["n"]),
                                     **_quantile_errors(a["phi"]),
                                     "phi_median_deg": math.degrees(a["phi_median"]),
                                     "verdict": angle_verdict(dmin, dq)}
                it.rows.append(Row(label, "(the paper has no twin)",
                                   f"min {dmin:.1f}°, median {math.degrees(a['phi_median']):.1f}°",
                                   f"{angle_verdict(dmin, dq)} ({int(a['n'])} angles over T = "
                                   f"{r.twin_angle_T:g}, one every {r.twin_angle_interval or r.ortho_time:g}, "
                                   f"{r.twin_angle_align:g} of alignment at each end)"))
            except Exception as exc:
                twin_failed(it, "angles", exc)
        elif key == "fig09":
            it.text = (f"The twin's histogram is not computed at resolution {r.name} (its tangent maps "
                       "are finite differences of the engine).")
        ncols = 3 if len(panels) == 6 else len(panels)
        it.figures.append(ctx.fig(F.angle_figure(panels, ctx.fig_dir, f"{key}_angles",
                                                 title.split(" — ")[0] + ": angles φ between the "
                                                 "unstable and the stable + neutral subspaces",
                                                 ncols=ncols)))
        sec.items.append(it)
    return sec
