"""The electronic twin in the report: Figs. 17, 18, 19/22 (d) from ngspice beside (27), and the Monte Carlo over tolerances.

One ngspice orbit of the nominal generator (30) and one orbit of (27) at the same (26) parameters
start from the same state at the same time (a point of (27)'s attractor, ``initial_state(0)`` of
the electronic twin, at tau = 300 where its transient of (27) ends), sampled every 0.05 tau for
``Resolution.spice_T``. Units: tau of (25) (t0 = 160 us), u and w of (25); Fig. 17 and 18 also in
volts, milliseconds and kilohertz. Without ngspice the section is skipped with the install line.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from linkage.report import config as C
from linkage.report import figures as F
from linkage.report.page import Item, Row, Section
from linkage.report.tasks import Context, cached, fmt

#: Sampling interval of both orbits (tau), the time they start at (the twin's start transient) and
#: the time Fig. 17 shows (tau).
SAMPLE_DT, START_TAU, FIG17_TAU = 0.05, 300.0, 50.0
#: A u-difference above this (normalised units, ~1/3 of the rms of u) marks the orbits' divergence.
DIVERGED = 0.05
#: Draws per configuration of the (26) mapping alone (no ngspice: microseconds each).
MAPPING_DRAWS = 400
#: The figure's band of mu: above 0 (below it a subsystem decays alone) and below the paper's
#: non-hyperbolic case 0.4544 (Fig. 24 d-f: the angles of (27) reach zero there, while at (30) they
#: stay above 9 degrees). Where in between (27) stops being hyperbolic is not mapped here.
MU_BAND = (0.0, C.MU_CIRCUIT_NONHYPERBOLIC)


def electronic_twin(ctx: Context) -> Section:
    """The electronic twin's figures and the Monte Carlo (skipped, with the reason, without ngspice)."""
    from linkage.electronic import INSTALL_HINT, have_ngspice

    sec = Section("electronic", "The electronic twin: the chaos generator in ngspice (Figs. 17–19, 22 d)",
                  "The paper's generator (Fig. 15) as a component-level ngspice netlist "
                  "(models/chaos_generator, docs/electronic.md) against its equations (27) at the "
                  "parameters (26) of its elements, (30). Both start from the same state at the same "
                  "time; ngspice with its defaults (ideal op-amps, the diode pair, tmax = 1 µs).")
    if not have_ngspice():
        sec.status = "skipped"
        sec.items.append(Item("electronic", "The electronic twin", status="skipped",
                              text=f"Skipped: {INSTALL_HINT}."))
        return sec
    o = _orbits(ctx)
    sec.items += [_fig17(ctx, o), _fig18(ctx, o), _fig19(ctx, o), _montecarlo(ctx)]
    return sec


# =================================================================== the orbits


def _orbits(ctx: Context) -> dict[str, Any]:
    """The two orbits (cached): ``t`` (m,), ``X_spice`` (m, 13), ``X_27`` (m, 7), ``params``, ``t0_s``."""
    T = float(ctx.res.spice_T)
    spec = {"kind": "electronic-orbits", "T": T, "sample_dt": SAMPLE_DT, "start": START_TAU, "seed": 0}

    def fn() -> dict[str, Any]:
        from analysis.orbit import sample_orbit
        from linkage.registry import make_system

        spice = make_system("circuit-spice")
        p = {k: spice.params[k] for k in ("mu", "nu", "gamma", "Omega")}
        ref = make_system("circuit", **p)
        x = spice.initial_state(0)
        t_wall = time.perf_counter()
        a = sample_orbit(spice, x, dt=SAMPLE_DT, T=T, every=1, t0=START_TAU)
        wall_spice = time.perf_counter() - t_wall
        every = max(1, round(SAMPLE_DT / ref.default_dt))
        b = sample_orbit(ref, x[:7], dt=SAMPLE_DT / every, T=T, every=every, t0=START_TAU)
        if not (a.complete and b.complete):
            raise KeyboardInterrupt("the electronic twin's orbits were interrupted")
        n = min(len(a), len(b))
        return {"t": a.t[:n], "X_spice": a.X[:n], "X_27": b.X[:n], "params": p,
                "t0_s": spice.generator.norm.t0, "u_per_volt": spice.generator.norm.u_per_volt(),
                "wall_spice_s": wall_spice}

    return cached(ctx, "electronic_orbits", spec, fn)


def _observables(o: dict[str, Any]) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """The pooled observables of :func:`linkage.electronic.statistics.jackknife` for both orbits."""
    Xs, X7 = o["X_spice"], o["X_27"]
    th_d = np.arctan2(Xs[:, 10:13], Xs[:, 7:10])
    spice = {"U": Xs[:, 3:6], "W": 0.5 * (Xs[:, 3:6] ** 2).sum(axis=1), "G": np.cos(Xs[:, :3]).sum(axis=1),
             "G_demod": np.cos(th_d).sum(axis=1)}
    ref = {"U": X7[:, 3:6], "W": 0.5 * (X7[:, 3:6] ** 2).sum(axis=1), "G": np.cos(X7[:, :3]).sum(axis=1)}
    return spice, ref


def _stats(ctx: Context, o: dict[str, Any]):
    """Jackknife statistics of both orbits over ``blocks`` consecutive segments."""
    from linkage.electronic.statistics import jackknife

    spice, ref = _observables(o)
    labels = np.minimum((np.arange(len(o["t"])) * ctx.res.blocks) // len(o["t"]), ctx.res.blocks - 1)
    return jackknife(spice, labels), jackknife(ref, labels)


# =================================================================== Figs. 17, 18, 19


def _fig17(ctx: Context, o: dict[str, Any]) -> Item:
    """Fig. 17: U_k(t) of ngspice and of (27) from the same state."""
    it = Item("fig17", "Fig. 17 — the voltages U_k(t) of the generator: ngspice beside (27)",
              "Multisim's U_1..U_3 on the attractor (transient excluded): chaotic, without any apparent "
              "repetition of forms, the three statistically equivalent by the circuit's symmetry, and "
              "comparable with u1 of (27) (Fig. 20).")
    t, Xs, X7 = o["t"], o["X_spice"], o["X_27"]
    m = t - t[0] <= FIG17_TAU
    dev = np.abs(Xs[:, 3:6] - X7[:, 3:6]).max(axis=1)
    over = np.nonzero(dev > DIVERGED)[0]
    t_div = float(t[over[0]] - t[0]) if over.size else float("nan")
    volts = 1e3 / o["u_per_volt"]  # mV per unit of u
    pyplot = F.plt()
    fig, axes = pyplot.subplots(3, 1, figsize=(8.0, 5.6), sharex=True)
    ms = (t[m] - t[0]) * o["t0_s"] * 1e3
    for k, ax in enumerate(axes):
        ax.plot(ms, Xs[m, 3 + k] * volts, lw=0.8, color=F.COLORS[0], label="ngspice")
        ax.plot(ms, X7[m, 3 + k] * volts, lw=0.8, ls="--", color=F.COLORS[1], label="(27)")
        ax.set_ylabel(f"$U_{k + 1}$ (mV)")
        if np.isfinite(t_div) and t_div <= FIG17_TAU:
            ax.axvline(t_div * o["t0_s"] * 1e3, color="0.5", lw=0.6, ls=":")
    axes[0].legend(loc="upper right", ncol=2)
    axes[-1].set_xlabel(f"time t (ms; {FIG17_TAU:g} τ, t0 = {o['t0_s'] * 1e6:.0f} µs)")
    fig.suptitle("Fig. 17: $U_k$ of the generator, ngspice (solid) and (27) (dashed), same start", fontsize=10)
    fig.tight_layout()
    it.figures.append(ctx.fig(F.save(fig, ctx.fig_dir, "electronic_fig17_waveforms")))
    rms_s = np.sqrt(np.mean(Xs[:, 3:6] ** 2, axis=0)) * volts
    rms_7 = np.sqrt(np.mean(X7[:, 3:6] ** 2, axis=0)) * volts
    it.numbers.update({"rms_U_mV_spice": rms_s.tolist(), "rms_U_mV_27": rms_7.tolist(),
                       "diverged_after_tau": t_div, "T": float(t[-1] - t[0])})
    it.rows.append(Row("rms U_k (mV), k = 1, 2, 3: ngspice / (27)", "statistically equivalent",
                       ", ".join(f"{a:.2f} / {b:.2f}" for a, b in zip(rms_s, rms_7)),
                       f"over {t[-1] - t[0]:g} τ"))
    it.rows.append(Row(f"time until |Δu| > {DIVERGED:g}", "no exact coincidence (chaos, Fig. 20)",
                       f"{t_div:.1f} τ" if np.isfinite(t_div) else f"> {t[-1] - t[0]:g} τ",
                       "the same start: the orbits agree, then chaos (λ1 ≈ 0.14) separates them"))
    return it


def _fig18(ctx: Context, o: dict[str, Any]) -> Item:
    """Fig. 18: the power spectrum of U_1, ngspice beside (27)."""
    from analysis.spectra import welch_spectrum

    it = Item("fig18", "Fig. 18 — the spectrum of U_1: ngspice beside (27)",
              "Multisim's spectrum of U_1 (Fig. 18): continuous, a slow decrease of the spectral "
              "density with frequency, no pronounced peaks and dips; (27)'s (Fig. 21) in reasonable "
              "agreement with it.")
    t, Xs, X7 = o["t"], o["X_spice"], o["X_27"]
    n = len(t)
    nper = min(n, max(256, 2 ** int(np.log2(max(n // 8, 2)))))
    a = welch_spectrum(Xs[:, 3], SAMPLE_DT, nperseg=nper, key="u1")
    b = welch_spectrum(X7[:, 3], SAMPLE_DT, nperseg=nper, key="u1")
    khz = 1e-3 / o["t0_s"]  # kHz per cycle per tau
    pyplot = F.plt()
    fig, ax = pyplot.subplots(figsize=(7.0, 3.8))
    keep = a.f * khz <= 6.0
    for s, lab, c in ((a, "ngspice", F.COLORS[0]), (b, "(27)", F.COLORS[1])):
        ax.semilogy(s.f[keep] * khz, s.P[keep], lw=0.9, color=c, label=lab)
    ax.set_xlabel("frequency (kHz)")
    ax.set_ylabel("power spectral density of $u_1$")
    ax.legend()
    ax.set_title(f"Fig. 18: spectrum of $U_1$ (Welch, {(n - 1) * SAMPLE_DT:g} τ each)")
    fig.tight_layout()
    it.figures.append(ctx.fig(F.save(fig, ctx.fig_dir, "electronic_fig18_spectrum")))

    def below(s, f_khz: float) -> float:
        return float(s.P[s.f * khz <= f_khz].sum() / s.P.sum())

    it.numbers.update({"peak_kHz": [a.peak * khz, b.peak * khz],
                       "power_below_1kHz": [below(a, 1.0), below(b, 1.0)], "nperseg": nper})
    it.rows.append(Row("largest peak (kHz), ngspice / (27)", "a broad band, no sharp line",
                       f"{a.peak * khz:.3f} / {b.peak * khz:.3f}", f"resolution {khz / (nper * SAMPLE_DT):.3f} kHz"))
    it.rows.append(Row("fraction of the power below 1 kHz, ngspice / (27)", "slow decrease with frequency",
                       f"{below(a, 1.0):.3f} / {below(b, 1.0):.3f}", ""))
    return it


def _fig19(ctx: Context, o: dict[str, Any]) -> Item:
    """Figs. 19, 22 (d): the theta trajectory from the demodulator, and the distribution of G."""
    from linkage.electronic.statistics import G_EDGES, draw_histograms, draw_theta_space

    it = Item("fig22d", "Figs. 19, 22 (d) — the θ trajectory from the demodulated signals, and G = Σ cos θ_k",
              "The modules of Fig. 19 give θ_k = arg(x_k + i y_k); the circuit's trajectory in θ space "
              "(Fig. 22 d) is close to the Schwarz surface, not exactly on it: slightly fluffy in the "
              "transverse direction, more so as μ grows.")
    Xs, X7 = o["X_spice"], o["X_27"]
    th_d = np.arctan2(Xs[:, 10:13], Xs[:, 7:10])
    idx = F.thin(len(Xs), 6000)
    pyplot = F.plt()
    fig = pyplot.figure(figsize=(13.5, 4.8))
    draw_theta_space(fig, Xs[idx], X7[idx], th_d[idx])
    it.figures.append(ctx.fig(F.save(fig, ctx.fig_dir, "electronic_fig22d_theta")))
    js, j7 = _stats(ctx, o)
    hist = {"(27)": (G_EDGES, *map(np.asarray, j7["hist_G"])),
            "ngspice, VCO phases": (G_EDGES, *map(np.asarray, js["hist_G"])),
            "ngspice, demodulated": (G_EDGES, *map(np.asarray, js["hist_G_demod"]))}
    fig, ax = pyplot.subplots(figsize=(6.2, 4.2))
    draw_histograms(ax, hist, title=f"G on one orbit of {(len(Xs) - 1) * SAMPLE_DT:g} τ each (jackknife over "
                                    f"{ctx.res.blocks} segments)")
    fig.tight_layout()
    it.figures.append(ctx.fig(F.save(fig, ctx.fig_dir, "electronic_G_histogram")))
    for key, label in (("G_std", "std G"), ("W_mean", "mean W"), ("u1_sq", "⟨u1²⟩")):
        (va, ea), (vb, eb) = js[key], j7[key]
        z = (va - vb) / np.hypot(ea, eb) if ea or eb else float("nan")
        it.numbers[key] = {"spice": [va, ea], "27": [vb, eb], "z": z}
        it.rows.append(Row(f"{label}: ngspice / (27)", "near the surface (G small)" if key == "G_std" else "(27)",
                           f"{fmt(va, ea)} / {fmt(vb, eb)}", f"z = {z:+.2f}"))
    it.numbers["G_demod_std"] = list(js["G_demod_std"])
    it.rows.append(Row("std G from the demodulator", "close to the surface", fmt(*js["G_demod_std"]),
                       "uniform angles would give 1.22"))
    it.text = ("One orbit each: G's correlation time is hundreds of τ, so these error bars are rough; "
               "the ensemble comparison (8 × 5000 τ) is in docs/electronic.md.")
    return it


# =================================================================== the Monte Carlo


def _montecarlo(ctx: Context) -> Item:
    """The Monte Carlo over tolerances: (26) for many draws, the attractor's fate for ``spice_mc_n``."""
    from linkage.electronic.elements import element_values, equation_parameters
    from linkage.electronic.montecarlo import (
        FATES,
        STUDY,
        draw_montecarlo,
        monte_carlo,
        sample_circuits,
    )

    r = ctx.res
    unknown = [k for k in r.spice_mc_configs if k not in STUDY]
    if unknown:
        raise ValueError(f"Resolution.spice_mc_configs: unknown configuration(s) {', '.join(unknown)}; "
                         f"choose from {', '.join(STUDY)}")
    it = Item("montecarlo", "Is the chaos rough in silicon? Component tolerances, diodes, temperature",
              "Beyond the paper: the text calls the attractor rough (structurally stable); here real "
              "components spread (μ_k, ν_k, γ) through (26), and ngspice says whether each circuit stays "
              "chaotic near the Schwarz surface.")
    mus: dict[str, np.ndarray] = {}
    fates: dict[str, dict[str, Any]] = {}
    for key in r.spice_mc_configs:
        kw = STUDY[key][1]
        draws = sample_circuits(MAPPING_DRAWS, seed=1, **kw)
        mus[key] = np.concatenate([equation_parameters(element_values(**d))["mu_k"] for d in draws])
        if r.spice_mc_n > 0:
            spec = {"kind": "electronic-montecarlo", "config": key, "kw": kw, "n": r.spice_mc_n, "T": r.spice_mc_T}
            fates[key] = cached(ctx, f"electronic_mc_{key}", spec, lambda kw=kw: monte_carlo(
                r.spice_mc_n, T=r.spice_mc_T, **kw)["summary"])
    pyplot = F.plt()
    fig, axes = pyplot.subplots(1, 2 if fates else 1, figsize=(11.0 if fates else 6.5, 4.0), squeeze=False)
    draw_montecarlo(axes[0], {STUDY[k][0]: v for k, v in mus.items()}, {STUDY[k][0]: v for k, v in fates.items()},
                    band=MU_BAND, colors=F.COLORS)
    axes[0, 0].set_title(rf"$\mu_k$ of {MAPPING_DRAWS} drawn circuits per configuration (distribution)")
    if fates:
        axes[0, 1].set_title(f"fates of {r.spice_mc_n} circuits per configuration (ngspice, {r.spice_mc_T:g} τ)")
    fig.tight_layout()
    it.figures.append(ctx.fig(F.save(fig, ctx.fig_dir, "electronic_montecarlo")))
    for key in r.spice_mc_configs:
        q = np.quantile(mus[key], (0.05, 0.5, 0.95))
        in_band = float(np.mean(np.all((mus[key].reshape(-1, 3) > MU_BAND[0]) & (mus[key].reshape(-1, 3) < MU_BAND[1]),
                                       axis=1)))
        it.numbers[key] = {"mu_quantiles": q.tolist(), "all_mu_in_band": in_band, **({"fates": fates[key]}
                                                                                       if key in fates else {})}
        measured = f"μ_k 5/50/95 %: {q[0]:.2f} / {q[1]:.2f} / {q[2]:.2f}"
        note = f"all three μ_k in (0, {MU_BAND[1]:g}): {in_band:.0%}"
        if key in fates:
            s = fates[key]
            lo, hi = s["wilson95"][FATES[0]]
            measured += f"; chaotic near the surface {s['counts'][FATES[0]]}/{s['n']} [{lo:.2f}, {hi:.2f}]"
        it.rows.append(Row(STUDY[key][0], "rough: chaos survives small changes", measured, note))
    it.text = ("The fractions' intervals are 95 % Wilson intervals; the full study (40 circuits per "
               "configuration) and the designer's conclusions are in docs/electronic.md. The angle "
               "criterion is not applied per circuit: a drawn circuit has three different μ_k, which "
               "(27) with one μ does not describe.")
    if r.spice_mc_n == 0:
        it.text += " At this resolution only the mapping through (26) is drawn (no ngspice runs)."
    return it
