"""One function per group of the paper's figures: compute (cached), plot, and compare with what the paper states."""

from __future__ import annotations

import importlib
import math
import os
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from linkage.report import config as C
from linkage.report import figures as F
from linkage.report import tasks as T
from linkage.report.page import Item, Row, Section
from linkage.report.tasks import Context, fmt, rms

TWO_PI = 2.0 * math.pi
HINGE_SELF = {"torque": "self", "nu": C.NU}
HINGE_ENERGY = {"torque": "energy", "nu": C.NU}
POT = {"torque": "self", "nu": C.NU}
CIRC = {k: C.CIRCUIT[k] for k in ("mu", "nu", "gamma")}
#: Step of the twin's sampling and tangent maps (10 engine steps of 1e-3).
TWIN_DT = 0.01


def _twin_failed(item: Item, what: str, exc: BaseException) -> None:
    """Record a failed twin computation in ``item`` (the reduced-model part of it stays)."""
    if isinstance(exc, KeyboardInterrupt):
        raise exc
    item.status = "partial"
    item.text += f" The twin's {what} failed: {type(exc).__name__}: {exc}."
    item.numbers.setdefault("errors", []).append(f"{what}: {type(exc).__name__}: {exc}")


def coverage(theta: np.ndarray, n: int = 24) -> float:
    """Fraction of the reachable (theta1, theta2) cells (n x n grid, |cos1 + cos2| < 1) that ``theta`` visits."""
    th = np.mod(np.asarray(theta)[:, :2], TWO_PI)
    idx = np.minimum((th / TWO_PI * n).astype(int), n - 1)
    seen = np.zeros((n, n), bool)
    seen[idx[:, 0], idx[:, 1]] = True
    c = (np.arange(n) + 0.5) * TWO_PI / n
    reach = np.abs(np.cos(c)[:, None] + np.cos(c)[None, :]) < 1.0
    return float(seen[reach].mean())


def peak_prominence_db(P: np.ndarray, half_width: int = 8, floor_db: float = 40.0) -> float:
    """Height (dB) of the most prominent spectral line above the running median of the spectrum.

    The running median over ``2 half_width + 1`` bins follows a smooth continuous spectrum, whatever
    its slope, so a continuous spectrum gives a few dB (the scatter of the estimate), a line of a
    periodic signal tens of dB. Only bins within ``floor_db`` of the maximum count (DC excluded).
    """
    from scipy.ndimage import median_filter

    p = np.asarray(P, dtype=float)[1:]
    if not (p.size > 2 * half_width and p.max() > 0):
        return float("nan")
    db = 10.0 * np.log10(np.maximum(p, p.max() * 1e-30))
    med = median_filter(db, size=2 * half_width + 1, mode="nearest")
    live = db >= db.max() - floor_db
    return float(np.max((db - med)[live]))


def band_omega(omega: np.ndarray, P: np.ndarray, band: float = 0.99) -> float:
    """The angular frequency below which ``band`` of the power (DC excluded) lies."""
    p = np.asarray(P, dtype=float)[1:]
    c = np.cumsum(p) / p.sum()
    return float(np.asarray(omega)[1:][min(int(np.searchsorted(c, band)), p.size - 1)])


def spectrum_of(x: np.ndarray, h: float, nperseg: int) -> tuple[np.ndarray, np.ndarray]:
    """Welch spectrum of the series x sampled every h: (omega (rad per time unit), P)."""
    from analysis.spectra import welch_spectrum

    ps = welch_spectrum(x, h, nperseg=min(nperseg, len(x)))
    return ps.omega, ps.P


def is_uniform_rotation(X: np.ndarray, W: np.ndarray, tol: float = 1e-6) -> bool:
    """True if the orbit X (m, 6) is the uniform rotation: W constant and all |theta_dot_k| equal."""
    W = np.asarray(W, dtype=float)
    if not (W.size and W.mean() > 0):
        return False
    speeds = np.abs(np.asarray(X)[:, 3:6])
    return bool(W.std() / W.mean() < tol and np.max(np.ptp(speeds, axis=1)) < tol * (1 + speeds.max()))


def angle_verdict(phi_min_deg: float, q001_deg: float) -> str:
    """Our reading of a histogram (the paper's is by eye): separated from zero or not.

    ``separated from zero`` if the smallest angle exceeds 5 degrees, ``reaches zero`` if the
    0.1 % quantile is below 2 degrees, else ``close to zero``.
    """
    if phi_min_deg > 5.0:
        return "separated from zero"
    if q001_deg < 2.0:
        return "reaches zero"
    return "close to zero"


# =================================================================== Figs. 1, 11, 22


def schwarz_trajectories(ctx: Context) -> Section:
    """Trajectories in (theta1, theta2, theta3) on or near the Schwarz surface (Figs. 1, 11, 22)."""
    r = ctx.res
    sec = Section("trajectories", "Trajectories on the Schwarz surface (Figs. 1, 11, 22)",
                  "Angles reduced to the cube [0, 2π)³; the Schwarz P-surface is Σ cos θ = 0. "
                  "G = Σ cos θ measures the distance from it; 'coverage' is the fraction of the "
                  "reachable cells of a 24 × 24 grid in (θ1, θ2) that the orbit visits.")
    # ---- Fig. 1: geodesic flow and the twin without torque
    it = Item("fig01", "Fig. 1 — a trajectory of the geodesic flow (8), (9)",
              "A typical trajectory of (8), (9) lies on Σ cos θ = 0 and covers the surface "
              "ergodically (a pretzel with three holes once opposite faces are identified).")
    geo = T.orbit(ctx, "fig01_geodesic", "geodesic", {"W": C.W_GEODESIC}, T=r.orbit_T,
                  transient=0.0, sample_dt=0.1)
    W = geo["obs_W"]
    panels = [(f"(8), (9): geodesic flow, W = {C.W_GEODESIC}", geo["X"][:, :3])]
    it.numbers["geodesic"] = {"rms_G": rms(geo["obs_G"]), "coverage": coverage(geo["X"]),
                              "W_rel_drift": float(np.max(np.abs(W - W[0])) / W[0]),
                              "T": r.orbit_T, "samples": len(W)}
    try:
        tw = T.orbit(ctx, "fig01_twin", "twin", {"torque": "none", "W": C.W_GEODESIC},
                     T=r.twin_orbit_T, transient=0.0, sample_dt=0.1, dt=TWIN_DT)
        Wt = tw["obs_W"]
        panels.append((f"MuJoCo twin, no torque, W = {C.W_GEODESIC} (r = 0.1)", tw["X"][:, :3]))
        it.numbers["twin"] = {"rms_G": rms(tw["obs_G"]), "coverage": coverage(tw["X"]),
                              "rms_F": rms(tw.get("obs_F", np.zeros(1))),
                              "max_residual": float(np.max(tw.get("obs_residual", np.zeros(1)))),
                              "W_rel_drift": float(np.max(np.abs(Wt - Wt[0])) / Wt[0]),
                              "T": r.twin_orbit_T, "samples": len(Wt)}
    except Exception as exc:
        _twin_failed(it, "orbit", exc)
    it.figures.append(ctx.fig(F.trajectory_figure(panels, ctx.fig_dir, "fig01_trajectory",
                                                  "Fig. 1: trajectory in configuration space")))
    g = it.numbers["geodesic"]
    it.rows += [
        Row("distance from Σ cos θ = 0 (rms G)", "0 (on the surface)", f"(8): {fmt(g['rms_G'])}",
            "the projection keeps the orbit on the surface"),
        Row("coverage of the surface", "ergodic", f"(8): {fmt(g['coverage'])} in T = {r.orbit_T:g}",
            "1 = every reachable cell visited"),
        Row("energy drift max|W − W0| / W0", "0 (W conserved)", f"(8): {fmt(g['W_rel_drift'])}"),
    ]
    if "twin" in it.numbers:
        t = it.numbers["twin"]
        it.rows += [
            Row("twin: rms G, rms F", "Σ cos θ = 0 at r → 0", f"{fmt(t['rms_G'])}, {fmt(t['rms_F'])}",
                "G ≠ 0 at finite r = 0.1: the twin's surface is F(θ; r, R) = 0"),
            Row("twin: coverage", "ergodic", f"{fmt(t['coverage'])} in T = {t['T']:g}"),
            Row("twin: energy drift (disks)", "0 for massless rods",
                f"{fmt(t['W_rel_drift'])}", "rod kinetic energy O(m_rod r²) is exchanged with the disks"),
        ]
    sec.items.append(it)

    # ---- Fig. 11: potential interaction at mu = 0.06 and 0.75 (and 0.45, below the transition)
    it = Item("fig11", "Fig. 11 — attractor of the potential model (21) at μ = 0.06 and 0.75",
              "At small μ the trajectory stays near Σ cos θ = 0, 'fluffed' transversally; the "
              "effect grows with μ, panel (b) at μ = 0.75 (ν = 1.5).")
    panels = []
    for mu in (C.MU_FIG11[0], C.MU_FIG11_EXTRA, C.MU_FIG11[1]):
        o = T.orbit(ctx, f"fig11_potential_mu{mu:g}", "potential", {**POT, "mu": mu}, T=r.orbit_T,
                    transient=r.orbit_transient, sample_dt=0.1)
        W = o["obs_W"]
        cycle = is_uniform_rotation(o["X"], W)
        extra = " (added)" if mu == C.MU_FIG11_EXTRA else ""
        panels.append((f"(21), μ = {mu:g}{extra}" + (": uniform rotation" if cycle else ""), o["X"][:, :3]))
        it.numbers[f"mu={mu:g}"] = {"rms_G": rms(o["obs_G"]), "W_mean": float(np.mean(W)),
                                    "W_std": float(np.std(W)), "coverage": coverage(o["X"]),
                                    "uniform_rotation": cycle}
    it.figures.append(ctx.fig(F.trajectory_figure(panels, ctx.fig_dir, "fig11_potential",
                                                  "Fig. 11: potential interaction (21), ν = 1.5")))
    n = {mu: it.numbers[f"mu={mu:g}"] for mu in (C.MU_FIG11[0], C.MU_FIG11_EXTRA, C.MU_FIG11[1])}
    a, b = n[C.MU_FIG11[0]]["rms_G"], n[C.MU_FIG11_EXTRA]["rms_G"]
    it.rows.append(Row("transverse spread (rms G), chaotic regime", "small at small μ, grows with μ",
                       f"{fmt(a)} at μ = {C.MU_FIG11[0]:g}, {fmt(b)} at μ = {C.MU_FIG11_EXTRA:g}",
                       "grows with μ" if b > a else "does NOT grow with μ"))
    hi = n[C.MU_FIG11[1]]
    seeds = (1, 2, 3, 4)
    cyc = [is_uniform_rotation(o["X"], o["obs_W"]) for o in
           (T.orbit(ctx, f"fig11_potential_mu{C.MU_FIG11[1]:g}_seed{sd}", "potential",
                    {**POT, "mu": C.MU_FIG11[1]}, T=min(r.orbit_T, 200.0), transient=r.orbit_transient,
                    sample_dt=0.1, seed=sd, keep=("X", "obs_W")) for sd in seeds)]
    hi["uniform_rotation_other_seeds"] = f"{sum(cyc)} of {len(seeds)}"
    it.rows.append(Row(f"the attractor at μ = {C.MU_FIG11[1]:g}", "chaotic, fluffier (panel (b))",
                       ("uniform rotation θ_k = φ − 2πk/3 (a limit cycle): "
                        f"rms G = {fmt(hi['rms_G'])}, ⟨W⟩ = {fmt(hi['W_mean'])} = 3μ/(2ν)")
                       if hi["uniform_rotation"] else f"chaotic, rms G = {fmt(hi['rms_G'])}",
                       f"the same from {sum(cyc)} of {len(seeds)} other initial states; the paper's own "
                       "Figs. 12, 13 put μ = 0.75 in the regular regime (μ > 0.54)"
                       if hi["uniform_rotation"] else ""))
    if hi["uniform_rotation"]:
        it.text = (f"Panel (b) is not reproduced: from the report's initial state (and from {sum(cyc)} of "
                   f"{len(seeds)} other seeds) the orbit at μ = {C.MU_FIG11[1]:g} settles on the uniform rotation "
                   f"θ_k = φ − 2πk/3, which lies on Σ cos θ = 0 with all |θ̇_k| = √(μ/ν), the limit "
                   f"cycle that the paper reports itself above μ ≈ 0.54. The added middle panel, "
                   f"μ = {C.MU_FIG11_EXTRA:g}, shows the fluffier chaotic attractor below the transition.")
    sec.items.append(it)

    # ---- Fig. 22: circuit (27), averaged (29), potential (21) at the parameters (30)
    it = Item("fig22", "Fig. 22 — trajectories of the circuit models (27), (29) and of (21) at (30)",
              "With μ = 0.07497, ν = 1.73156, γ = 0.05, Ω = 20.1062 the trajectories of (27), (29) "
              "and (21) lie close to the Schwarz surface, slightly fluffy (panel (d), Multisim, is "
              "not reproduced).")
    panels = []
    for key, name, params in (("27", "circuit", {**CIRC, "Omega": C.CIRCUIT["Omega"]}),
                              ("29", "circuit-averaged", CIRC),
                              ("21", "potential", {"torque": "self", "mu": CIRC["mu"], "nu": CIRC["nu"]})):
        o = T.orbit(ctx, f"fig22_{name}", name, params, T=r.orbit_T, transient=r.orbit_transient,
                    sample_dt=0.1, keep=("X", "obs_G", "obs_W"))
        panels.append((f"({key}) {name}", o["X"][:, :3]))
        it.numbers[f"({key})"] = {"rms_G": rms(o["obs_G"]), "W_mean": float(np.mean(o["obs_W"])),
                                  "coverage": coverage(o["X"])}
    it.figures.append(ctx.fig(F.trajectory_figure(panels, ctx.fig_dir, "fig22_circuit",
                                                  "Fig. 22: circuit models at the nominal parameters (30)")))
    it.rows += [Row(f"rms G of {k}", "close to the surface, slightly fluffy", fmt(v["rms_G"]),
                    f"coverage {fmt(v['coverage'])}") for k, v in it.numbers.items()]
    sec.items.append(it)
    return sec


# =================================================================== Figs. 2, 21


def power_spectra(ctx: Context) -> Section:
    """Power spectra of cos theta1 (Fig. 2) and of u1 of the circuit (Fig. 21)."""
    r = ctx.res
    sec = Section("spectra", "Power spectra (Figs. 2, 21)",
                  "Welch estimates (Hann window, half overlap), in dB below each spectrum's maximum. "
                  "'Strongest line' is the height of the most prominent peak above the running median "
                  "of the spectrum (17 bins, within 40 dB of the maximum): a few dB for a continuous "
                  "spectrum (the scatter of the estimate), tens of dB for the lines of a periodic signal.")
    nper = 4096 if r.name != "tiny" else 256
    it = Item("fig02", "Fig. 2 — power spectrum of cos θ1 of the geodesic flow at W = 0.3",
              "The spectrum of cos θ1 of (8), (9) at W = 0.3 is continuous, as for chaos.")
    o = T.orbit(ctx, "fig02_geodesic", "geodesic", {"W": C.W_GEODESIC}, T=r.spectrum_T, transient=0.0,
                sample_dt=0.1, keep=("obs_cos_theta1",))
    h = float(o["t"][1] - o["t"][0])
    om, P = spectrum_of(o["obs_cos_theta1"], h, nper)
    panels = [("(8), (9) geodesic flow", om, P)]
    it.numbers["geodesic"] = {"peak_db": peak_prominence_db(P), "omega_99": band_omega(om, P),
                              "peak_omega": float(om[1:][np.argmax(P[1:])]), "T": r.spectrum_T,
                              "sample_dt": h}
    try:
        tw = T.orbit(ctx, "fig01_twin", "twin", {"torque": "none", "W": C.W_GEODESIC},
                     T=r.twin_orbit_T, transient=0.0, sample_dt=0.1, dt=TWIN_DT)
        ht = float(tw["t"][1] - tw["t"][0])
        omt, Pt = spectrum_of(tw["obs_cos_theta1"], ht, min(nper, len(tw["t"]) // 2))
        panels.append(("MuJoCo twin, no torque (r = 0.1)", omt, Pt))
        it.numbers["twin"] = {"peak_db": peak_prominence_db(Pt), "omega_99": band_omega(omt, Pt),
                              "peak_omega": float(omt[1:][np.argmax(Pt[1:])]), "T": r.twin_orbit_T}
    except Exception as exc:
        _twin_failed(it, "orbit", exc)
    it.figures.append(ctx.fig(F.spectrum_figure(panels, ctx.fig_dir, "fig02_spectrum",
                                                "Fig. 2: spectrum of cos θ1, W = 0.3", omega_max=6.0)))
    for k, v in it.numbers.items():
        if k != "errors":
            it.rows.append(Row(f"{k}: strongest line above the continuum", "continuous spectrum",
                               f"{v['peak_db']:.1f} dB", f"99 % of the power below ω = "
                               f"{fmt(v['omega_99'])}; maximum at ω = {fmt(v['peak_omega'])}"))
    sec.items.append(it)

    it = Item("fig21", "Fig. 21 — power spectrum of u1 of the circuit model (27)",
              "The spectrum of u1 of (27) at (30) is continuous, smooth, without pronounced peaks "
              "and dips, in reasonable agreement with Fig. 2 and with the Multisim spectrum (Fig. 18).")
    panels = []
    for key, name, params, obs in (("27", "circuit", {**CIRC, "Omega": C.CIRCUIT["Omega"]}, "obs_u1"),
                                   ("29", "circuit-averaged", CIRC, "obs_u1")):
        o = T.orbit(ctx, f"fig21_{name}", name, params, T=r.spectrum_T, transient=r.orbit_transient,
                    sample_dt=0.05, keep=(obs,))
        h = float(o["t"][1] - o["t"][0])
        om, P = spectrum_of(o[obs], h, 2 * nper)
        panels.append((f"({key}) {name}: u1", om, P))
        low = om < 8.0
        it.numbers[f"({key})"] = {"peak_db": peak_prominence_db(P[low]),
                                  "omega_99": band_omega(om[low], P[low]),
                                  "peak_omega": float(om[1:][np.argmax(P[1:])]), "T": r.spectrum_T}
    it.figures.append(ctx.fig(F.spectrum_figure(panels, ctx.fig_dir, "fig21_spectrum",
                                                "Fig. 21: spectrum of u1, parameters (30)",
                                                omega_max=(4.0, 45.0))))
    for k, v in it.numbers.items():
        it.rows.append(Row(f"{k}: strongest line above the continuum (ω < 8)",
                           "continuous, no pronounced peaks", f"{v['peak_db']:.1f} dB",
                           f"99 % of the power below ω = {fmt(v['omega_99'])}; maximum at "
                           f"ω = {fmt(v['peak_omega'])}"))
    it.text = ("The carrier of (27) appears as a narrow line at 2Ω ≈ 40.2 (u1 is driven by "
               "sin(Ωτ + θ) cos Ωτ); the averaged model (29) has none.")
    sec.items.append(it)
    return sec


# =================================================================== Figs. 4, 6, 10


def logistic_W(t: np.ndarray, W0: float, mu: float, nu: float) -> np.ndarray:
    """Solution of eq. (17), dW/dt = 2 (mu - 2 nu W) W, from W(0) = W0."""
    Ws = mu / (2 * nu)
    return Ws / (1.0 + (Ws / W0 - 1.0) * np.exp(-2.0 * mu * (t - t[0])))


def transients(ctx: Context) -> Section:
    """Transients of theta_dot and W from a small initial velocity (Figs. 4, 6, 10)."""
    r = ctx.res
    sec = Section("transients", "Transients of θ̇ and W (Figs. 4, 6, 10)",
                  "From a point on the constraint with small velocity (|θ̇| = 0.01) to chaotic "
                  "self-oscillations. 'Late' statistics are over the last 40 % of the run.")
    specs = [
        ("fig04", "Fig. 4 — transient of the energy-surface oscillator (16), μ = 0.12, ν = 1.5",
         "θ̇_i and W from small velocity: W settles to the constant μ/(2ν) (eq. (17)) while θ̇_i "
         "oscillate irregularly.", "hinge", {**HINGE_ENERGY, "mu": C.MU_ENERGY}, True),
        ("fig06", "Fig. 6 — transient of the self-rotators with hinge constraint (19), μ = 0.06, ν = 1.5",
         "A chaotic regime arises in which W fluctuates irregularly about a mean value.",
         "hinge", {**HINGE_SELF, "mu": C.MU_SELF}, True),
        ("fig10", "Fig. 10 — transient of the potential model (21), μ = 0.06, ν = 1.5",
         "A chaotic regime arises in which W fluctuates irregularly about a mean value.",
         "potential", {**POT, "mu": C.MU_SELF}, False),
    ]
    for key, title, paper, name, params, with_twin in specs:
        it = Item(key, title, paper)
        o = T.orbit(ctx, f"{key}_{name}", name, params, T=r.transient_T, transient=0.0, sample_dt=0.1)
        late = o["t"] >= o["t"][0] + 0.6 * (o["t"][-1] - o["t"][0])
        W = o["obs_W"]
        eq = {"hinge": "(16)" if params["torque"] == "energy" else "(19)", "potential": "(21)"}[name]
        panels = [(f"{eq}, μ = {params['mu']:g}", o["t"], o["X"][:, 3:6], W)]
        refs: list = [None]
        nums: dict[str, Any] = {"W_late_mean": float(W[late].mean()), "W_late_std": float(W[late].std()),
                                "W0": float(W[0]), "T": r.transient_T}
        if params["torque"] == "energy":
            Wl = logistic_W(o["t"], float(W[0]), params["mu"], params["nu"])
            refs = [("eq. (17)", o["t"], Wl)]
            nums["W_star"] = params["mu"] / (2 * params["nu"])
            nums["max_abs_dev_from_eq17"] = float(np.max(np.abs(W - Wl)))
        it.numbers[name] = nums
        if with_twin:
            try:
                tw = T.orbit(ctx, f"{key}_twin", "twin", params, T=r.transient_T, transient=0.0,
                             sample_dt=0.1, dt=TWIN_DT)
                Wt = tw["obs_W"]
                latet = tw["t"] >= tw["t"][0] + 0.6 * (tw["t"][-1] - tw["t"][0])
                panels.append((f"MuJoCo twin, μ = {params['mu']:g}", tw["t"], tw["X"][:, 3:6], Wt))
                tn = {"W_late_mean": float(Wt[latet].mean()), "W_late_std": float(Wt[latet].std()),
                      "W0": float(Wt[0]), "T": r.transient_T}
                if params["torque"] == "energy":
                    Wlt = logistic_W(tw["t"], float(Wt[0]), params["mu"], params["nu"])
                    refs.append(("eq. (17)", tw["t"], Wlt))
                    tn["max_abs_dev_from_eq17"] = float(np.max(np.abs(Wt - Wlt)))
                else:
                    refs.append(None)
                it.numbers["twin"] = tn
            except Exception as exc:
                _twin_failed(it, "transient", exc)
        it.figures.append(ctx.fig(F.transient_figure(panels, ctx.fig_dir, f"{key}_transient",
                                                     title.split(" — ")[0] + ": transient", W_ref=refs)))
        for who, v in it.numbers.items():
            if who == "errors":
                continue
            if "W_star" in nums and who in (name, "twin"):
                it.rows.append(Row(f"{who}: late W", f"μ/(2ν) = {fmt(nums['W_star'])}",
                                   fmt(v["W_late_mean"], v["W_late_std"]),
                                   f"max |W − eq. (17)| = {fmt(v.get('max_abs_dev_from_eq17'))}"))
            else:
                it.rows.append(Row(f"{who}: late W (mean ± std)", "fluctuates about a mean",
                                   fmt(v["W_late_mean"], v["W_late_std"]),
                                   f"relative spread {fmt(v['W_late_std'] / v['W_late_mean'])}"))
        sec.items.append(it)
    return sec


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
        _twin_failed(it, "energy sweep", exc)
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
                                             vline=(C.MU_POTENTIAL_TRANSITION, "paper: μ ≈ 0.54"))))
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


# =================================================================== Figs. 8, 13, 23 (+ stated numbers)


def _lyap_settings(ctx: Context, system: str, params: dict[str, Any]) -> dict[str, Any]:
    r = ctx.res
    h = T.default_dt(system, params)
    return {"dt": h, "T": r.lyap_T, "transient": r.lyap_transient,
            "ortho_every": T.ortho_every(h, r.ortho_time), "blocks": r.blocks}


def cycle_onset(mu, W_mean, W_std, tol: float = 1e-3) -> float | None:
    """The smallest mu from which on sigma_W / <W> < tol (a limit cycle with constant W), or None."""
    mu = np.asarray(mu, float)
    rel = np.asarray(W_std, float) / np.asarray(W_mean, float)
    flat = np.isfinite(rel) & (rel < tol)
    if not flat.size or not flat[-1]:
        return None
    k = len(flat) - 1
    while k > 0 and flat[k - 1]:
        k -= 1
    return float(mu[k])


def transition_mu(mu: np.ndarray, lam1: np.ndarray, thresh: float) -> float | None:
    """The smallest mu beyond which the largest exponent stays below ``thresh`` (after being above it).

    None if lam1 never rises above thresh or never falls back below it at the largest mu.
    """
    mu = np.asarray(mu, float)
    lam1 = np.asarray(lam1, float)
    ok = np.isfinite(lam1)
    mu, lam1 = mu[ok], lam1[ok]
    above = lam1 > thresh
    if not above.any() or above[-1]:
        return None
    last = int(np.nonzero(above)[0][-1])
    return float(mu[last + 1])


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
        it.numbers["twin_geodesic"] = {**_lyap_nums(tw), "kappa": kt,
                                       "kappa_err": tw["stderr"][0] / math.sqrt(C.W_GEODESIC)}
        groups.insert(1, ("twin, no torque, W = 0.3", [lw, 0, 0, -lw], list(tw["exponents"]),
                          list(tw["stderr"])))
        it.rows.append(Row("twin: κ = λ1/√W (no torque, r = 0.1)", "0.70 (r → 0, massless rods)",
                           fmt(kt, it.numbers["twin_geodesic"]["kappa_err"]),
                           f"exponents {', '.join(fmt(x) for x in tw['exponents'])}; T = {r.twin_lyap_T:g}"))
    except Exception as exc:
        _twin_failed(it, "Lyapunov spectrum", exc)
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
                                             F.LABEL["lyap"], hline=0.0,
                                             vline=(C.MU_POTENTIAL_TRANSITION, "paper: μ ≈ 0.54"))))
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


def classify(L: np.ndarray, err: np.ndarray, rel: float = 0.1) -> tuple[int, int, int]:
    """Numbers of positive, near-zero and negative exponents of one spectrum ``L`` (k,).

    Near zero: ``|L| <= max(rel * max|L|_{positive}, 3 err, 0.005)``.
    """
    L = np.asarray(L, float)
    err = np.nan_to_num(np.asarray(err, float), nan=0.0)
    scale = rel * max(float(np.max(L)), 0.0)
    tol = np.maximum(np.maximum(scale, 3 * err), 0.005)
    zero = np.abs(L) <= tol
    return int(np.sum((L > 0) & ~zero)), int(np.sum(zero)), int(np.sum((L < 0) & ~zero))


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
                                 "phi_q01_deg": math.degrees(a["phi_q01"]),
                                 "phi_median_deg": math.degrees(a["phi_median"]), "n": int(a["n"]),
                                 "lambda1_forward": a["lambda1_forward"],
                                 "lambda1_adjoint": a["lambda1_adjoint"], "verdict": angle_verdict(dmin, dq)}
            it.rows.append(Row(label, want, f"min {dmin:.1f}°, 1 % quantile "
                               f"{math.degrees(a['phi_q01']):.1f}°, median {math.degrees(a['phi_median']):.1f}°",
                               f"{angle_verdict(dmin, dq)} ({int(a['n'])} angles)"))
        if key == "fig09" and r.twin_angle_T > 0:
            label = "MuJoCo twin, μ = 0.06"
            try:
                a = T.angles(ctx, "fig09_twin_mu0.06", "twin", {**HINGE_SELF, "mu": 0.06}, T=r.twin_angle_T,
                             transient=r.angle_transient, interval=r.ortho_time, dt=TWIN_DT)
                panels.append((label, a["phi"]))
                dmin, dq = math.degrees(a["phi_min"]), math.degrees(a["phi_q001"])
                it.numbers[label] = {"phi_min_deg": dmin, "phi_q001_deg": dq, "n": int(a["n"]),
                                     "phi_median_deg": math.degrees(a["phi_median"]),
                                     "verdict": angle_verdict(dmin, dq)}
                it.rows.append(Row(label, "(the paper has no twin)",
                                   f"min {dmin:.1f}°, median {math.degrees(a['phi_median']):.1f}°",
                                   f"{angle_verdict(dmin, dq)} ({int(a['n'])} angles)"))
            except Exception as exc:
                _twin_failed(it, "angles", exc)
        elif key == "fig09":
            it.text = (f"The twin's histogram is computed only at full resolution (its tangent maps "
                       f"are finite differences of the engine; resolution {r.name}).")
        ncols = 3 if len(panels) == 6 else len(panels)
        it.figures.append(ctx.fig(F.angle_figure(panels, ctx.fig_dir, f"{key}_angles",
                                                 title.split(" — ")[0] + ": angles φ between the "
                                                 "unstable and the stable + neutral subspaces",
                                                 ncols=ncols)))
        sec.items.append(it)
    return sec


# =================================================================== Fig. 20


def circuit_waveforms(ctx: Context) -> Section:
    """u1(tau) of the models (27), (29) and (21) at the parameters (30) (Fig. 20)."""
    r = ctx.res
    sec = Section("waveforms", "Circuit waveforms (Fig. 20)",
                  "u1 = θ̇1 (dimensionless) after a transient, sampled every 0.02 τ.")
    it = Item("fig20", "Fig. 20 — u1(τ) of the models (27), (29) and (21) at the parameters (30)",
              "No exact coincidence (chaos), but reasonable agreement: general view of the "
              "realizations and the characteristic scales along both axes.")
    panels = []
    for key, name, params, obs in (("27", "circuit", {**CIRC, "Omega": C.CIRCUIT["Omega"]}, "obs_u1"),
                                   ("29", "circuit-averaged", CIRC, "obs_u1"),
                                   ("21", "potential", {"torque": "self", "mu": CIRC["mu"], "nu": CIRC["nu"]},
                                    "obs_theta_dot1")):
        o = T.orbit(ctx, f"fig20_{name}", name, params, T=r.waveform_T, transient=r.orbit_transient,
                    sample_dt=0.02, keep=(obs,))
        u = o[obs]
        panels.append((f"({'abc'[len(panels)]}) model ({key}) {name}", o["t"], u))
        sgn = np.signbit(u)
        crossings = int(np.count_nonzero(sgn[1:] != sgn[:-1]))
        span = float(o["t"][-1] - o["t"][0])
        it.numbers[f"({key})"] = {"rms_u1": rms(u), "max_abs_u1": float(np.max(np.abs(u))),
                                  "zero_crossings_per_time": crossings / span if span > 0 else float("nan"),
                                  "T": r.waveform_T}
    it.figures.append(ctx.fig(F.waveform_figure(panels, ctx.fig_dir, "fig20_waveforms",
                                                "Fig. 20: u1 versus τ, parameters (30)")))
    for k, v in it.numbers.items():
        it.rows.append(Row(f"{k}: rms u1, max |u1|", "similar scales in (a), (b), (c)",
                           f"{fmt(v['rms_u1'])}, {fmt(v['max_abs_u1'])}",
                           f"{fmt(v['zero_crossings_per_time'])} zero crossings per unit τ"))
    sec.items.append(it)
    return sec


# =================================================================== twin versus ODE


def twin_vs_ode(ctx: Context) -> Section:
    """The comparison of the twin with the reduced equations (``linkage.compare.run_comparison``)."""
    sec = Section("compare", "The twin versus the reduced equations",
                  "The MuJoCo twin (finite r, light rods, soft loop closure) against the exact "
                  "reduced model at the same r and the hinge model (8), (13) at r → 0, with the same "
                  "torque law: trajectories, convergence orders, statistics of W, exponents, angles "
                  "and spectra with significance tests (linkage.compare).")
    try:
        mod = importlib.import_module("linkage.compare")
        run = mod.run_comparison
    except (ImportError, AttributeError) as exc:
        sec.status = "missing"
        sec.error = (f"linkage.compare.run_comparison is not available ({type(exc).__name__}: {exc}); "
                     "this section is filled in once the comparison package exists.")
        return sec
    cases = [("compare_self", "self", C.MU_SELF)]
    if ctx.res.name == "full":
        cases.append(("compare_energy", "energy", C.MU_ENERGY))
    for key, torque, mu in cases:
        out_dir = ctx.out / "compare" / key
        out_dir.mkdir(parents=True, exist_ok=True)
        for old in [*out_dir.glob("*.png"), *out_dir.glob("*.svg")]:  # figures of an earlier run
            old.unlink()
        law = "18" if torque == "self" else "15"
        it = Item(key, f"Twin versus ODE, law ({law}), μ = {mu:g}, ν = {C.NU:g}",
                  "The paper has no twin: it assumes massless rods and r → 0, where the linkage's "
                  "equations of motion reduce exactly to (8), (13).")
        ctx.log(f"  run_comparison({torque!r}, {mu:g}, {C.NU:g}) ...")
        kw: dict[str, Any] = {"torque": torque, "mu": mu, "nu": C.NU, "out_dir": out_dir,
                              "quick": ctx.res.compare_quick, "parts": tuple(ctx.res.compare_parts)}
        if ctx.res.name == "tiny":
            kw["preset"] = "smoke"
        try:
            res = run(**kw)
        except Exception as exc:
            if isinstance(exc, KeyboardInterrupt):
                raise
            it.status = "failed"
            it.text = f"run_comparison failed: {type(exc).__name__}: {exc}"
            it.numbers["error"] = traceback.format_exc()
            sec.items.append(it)
            continue
        it.numbers.update(_comparison_numbers(res))
        figs = [Path(f) for f in res.get("figures", [])] if isinstance(res, dict) else []
        if not figs:
            figs = sorted(out_dir.rglob("*.png"))
        for p in figs:
            p = p if p.is_absolute() else Path.cwd() / p
            if p.suffix != ".png" or not p.exists():
                continue
            svg = p.with_suffix(".svg")
            if not svg.exists():
                _png_to_svg(p, svg)
            it.figures.append(os.path.relpath(p, ctx.out))
        it.rows += _comparison_rows(res if isinstance(res, dict) else {})
        summ = res.get("summary") if isinstance(res, dict) else None
        if summ and Path(summ).exists():
            it.text = f"Details: [{os.path.relpath(summ, ctx.out)}]({os.path.relpath(summ, ctx.out)})."
        left = [p for p in ("trajectory", "convergence", "statistics", "softness")
                if p not in ctx.res.compare_parts]
        if left:
            it.text += (f" Parts {', '.join(left)} are left out at resolution {ctx.res.name} (minutes "
                        "of twin time each); --full runs them.")
        sec.items.append(it)
    if any(it.status == "failed" for it in sec.items):
        sec.status = "partial"
    return sec


def _comparison_rows(res: dict[str, Any]) -> list[Row]:
    rows: list[Row] = []
    nt = "(the paper has no twin)"
    for lab, m in (res.get("models") or {}).items():
        parts = []
        for k, name in (("W_mean", "⟨W⟩"), ("lambda1", "λ1"), ("phi_mean", "⟨φ⟩")):
            v = m.get(k)
            if isinstance(v, dict):
                parts.append(f"{name} = {fmt(v.get('value'), v.get('err'))}")
        if m.get("phi_min") is not None:
            parts.append(f"min φ = {fmt(m['phi_min'])} rad")
        rows.append(Row(f"model {lab}", nt, "; ".join(parts)))
    v = res.get("verdicts") or {}
    for pair, text in (v.get("agreement") or {}).items():
        rows.append(Row(f"statistics agree: {pair}", nt, str(text), "Holm-corrected tests"))
    for study, o in (v.get("orders") or {}).items():
        rows.append(Row(f"convergence order: {study}", nt, f"{o.get('observed')} (expected {o.get('expected')})",
                        "ok" if o.get("ok") else "differs"))
    for fam, ok in (v.get("r_match") or {}).items():
        rows.append(Row(f"r-dependence matches: {fam}", nt, str(ok)))
    if v.get("softness"):
        rows.append(Row("softness of the loop closure", nt, str(v["softness"])))
    return rows


def _comparison_numbers(res: Any) -> dict[str, Any]:
    from linkage.cli.common import jsonable

    if not isinstance(res, dict):
        return {"result": str(res)}
    return jsonable(res)


def _png_to_svg(png: Path, svg: Path) -> None:
    """An SVG that embeds the PNG (so every figure of the page has both formats)."""
    import base64

    from PIL import Image

    with Image.open(png) as im:
        w, h = im.size
    data = base64.b64encode(png.read_bytes()).decode()
    svg.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}">'
                   f'<image href="data:image/png;base64,{data}" width="{w}" height="{h}"/></svg>\n')


# =================================================================== the video


def video(ctx: Context) -> Section:
    """The rendered video of the twin (``linkage.mp4``) and a still frame of it."""
    r = ctx.res
    sec = Section("video", "Video of the MuJoCo twin",
                  "The twin with law (18), μ = 0.06, ν = 1.5, after the transient, rendered off-screen.")
    it = Item("video_mp4", "linkage.mp4 — the triple linkage in motion")
    if not ctx.video:
        sec.status = it.status = "skipped"
        it.text = "Not rendered (--no-video)."
        sec.items.append(it)
        return sec
    try:
        from linkage.render.pipeline import VideoSettings, render_video
    except ImportError as exc:
        sec.status = "missing"
        sec.error = f"linkage.render is not available ({exc})"
        return sec
    path = ctx.out / "linkage.mp4"
    w, h = r.video_size
    settings = VideoSettings(width=w, height=h, fps=r.video_fps, seconds=r.video_seconds, speed=10.0,
                             seed=0, workers=1 if r.name != "full" else None)
    spec = {"kind": "video", "settings": settings.__dict__, "system": {**HINGE_SELF, "mu": C.MU_SELF}}
    hit = ctx.cache.get("video", spec)
    if hit is not None and path.exists():
        summary = hit
    else:
        ctx.log("  rendering linkage.mp4 ...")
        system = T.make("twin", {**HINGE_SELF, "mu": C.MU_SELF})
        summary = render_video(system, path, settings, progress=ctx.progress)
        from linkage.cli.common import jsonable

        summary = jsonable(summary)
        ctx.cache.put("video", spec, summary)
    it.numbers.update({k: summary.get(k) for k in ("frames", "width", "height", "fps", "t_first", "t_last",
                                                   "backend", "wall_s", "frames_per_s")})
    it.text = (f"[linkage.mp4](linkage.mp4): {summary.get('frames')} frames, "
               f"{summary.get('width')}×{summary.get('height')} at {summary.get('fps')} fps, model time "
               f"{fmt(summary.get('t_first'))} to {fmt(summary.get('t_last'))}, rendered with "
               f"{summary.get('backend')} at {fmt(summary.get('frames_per_s'))} frames/s.")
    try:
        from linkage.render.video import read_video

        frames = read_video(path)
        frame = frames[len(frames) // 2]
        pyplot = F.plt()
        fig, ax = pyplot.subplots(figsize=(frame.shape[1] / 110, frame.shape[0] / 110))
        ax.imshow(frame)
        ax.axis("off")
        fig.subplots_adjust(0, 0, 1, 1)
        it.figures.append(ctx.fig(F.save(fig, ctx.fig_dir, "video_frame")))
    except Exception as exc:
        if isinstance(exc, KeyboardInterrupt):
            raise
        it.text += f" (No still frame: {type(exc).__name__}: {exc}.)"
    sec.items.append(it)
    return sec


#: The sections in page order: (key, function).
SECTIONS: tuple[tuple[str, Callable[[Context], Section]], ...] = (
    ("trajectories", schwarz_trajectories),
    ("spectra", power_spectra),
    ("transients", transients),
    ("energy", energy_vs_mu),
    ("lyapunov", lyapunov_vs_mu),
    ("angles", angle_histograms),
    ("waveforms", circuit_waveforms),
    ("compare", twin_vs_ode),
    ("video", video),
)
