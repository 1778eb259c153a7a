"""Figures of the comparison: trajectory divergence, convergence, histograms and spectra overlaid, r-dependence, softness."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats as sps

from linkage.compare import softness as soft
from linkage.compare import statistics as stat

_COLORS = {"hinge": "k", "exact": "tab:blue", "massive": "tab:orange", "twin": "tab:red", "potential": "tab:green"}
#: The pairs of the trajectory comparison by kind, what each measures, and its colour.
PAIR_KINDS = {"twin vs massive": ("the engine (closure, stepping)", "tab:red"),
              "massive vs exact": ("the rods' inertia", "tab:orange"),
              "exact vs hinge": ("the pin radius", "tab:blue")}
#: The swept parameter of each convergence study, as the axis says it.
CONVERGENCE_AXES = {
    "solref": "solref time constant τ (MuJoCo's regulariser)",
    "solref_calibrated": "solref time constant τ (calibrated)",
    "rod_mass": "rod mass m",
    "timestep": "engine timestep Δt (solref fixed at (0.02, 1))",
    "timestep_tied": "engine timestep Δt (solref = (2Δt, 1))",
    "timestep_tied_calibrated": "engine timestep Δt (solref = (2Δt, 1), calibrated)",
    "r": "pin radius r",
}
#: Panel titles of the convergence studies.
CONVERGENCE_TITLES = {
    "solref": "regulariser leak: twin → massive",
    "solref_calibrated": "closure compliance: calibrated twin → massive",
    "rod_mass": "rods' inertia: twin → exact (massless rods)",
    "timestep": "integration: twin → finest twin",
    "timestep_tied": "timestep, solref tied to it: twin → massive",
    "timestep_tied_calibrated": "the same, calibrated: twin → massive",
    "r": "pin radius: exact → hinge",
}
#: The y-axis label of each error metric of linkage.compare.convergence.
METRIC_AXES = {"theta": "max |Δθ| (rad), 0 ≤ t ≤ {T:g}", "state_late": "max distance in (θ, θ̇),\n{half:g} ≤ t ≤ {T:g}"}
#: The file of each figure, in the order :func:`study_figures` writes them.
FIGURES = ("compare_trajectory.png", "compare_convergence.png", "compare_histograms.png",
           "compare_spectra.png", "compare_rdependence.png", "compare_softness.png")


#: How the figures write the observables' names.
_SYMBOL = {"cos_theta1": "cos θ1", "theta_dot1": "θ̇1", "phi": "φ"}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, path: Path, dpi: int) -> Path:
    """Lay out, write and close figure ``fig``; returns ``path``."""
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _case_title(res: dict[str, Any]) -> str:
    from linkage.figures import params_text

    c = res["case"]
    return params_text({"torque": c["torque"], "mu": c["mu"], "nu": c["nu"]})


def _style(lab: str, rs: list[float]) -> dict[str, Any]:
    model = lab.split()[0]
    st: dict[str, Any] = {"color": _COLORS.get(model, "0.5")}
    if model in ("twin", "massive", "exact") and " r=" in lab:
        r = float(lab.split("r=")[1].split()[0])
        st["linestyle"] = ["-", "--", ":", "-."][sorted(rs, reverse=True).index(r) % 4] if r in rs else "-"
    return st


def _shown_models(res: dict[str, Any]) -> list[str]:
    """Hinge, exact at the twin's default r, and every twin (the histograms and spectra shown)."""
    labs = list(res["models"])
    out = ["hinge"]
    out += [lab for lab in labs if lab == "exact r=0.1"]
    out += [lab for lab in labs if lab.startswith("twin")]
    return [lab for lab in out if lab in labs]


def _rs(res: dict[str, Any]) -> list[float]:
    return sorted({m["spec"]["r"] for m in res["models"].values() if "r" in m["spec"]}, reverse=True)


def fig_trajectory(raws: list[dict[str, Any]], path: Path) -> Path:
    """Distance in (θ, θ̇) against time from the same point, one panel per case.

    The twin and the exact model at the same r nearly coincide, so their distances to the hinge
    model do too: "exact vs hinge" is drawn first, wide and pale, "twin vs hinge" over it, thin
    and dashed, then "twin vs exact", "massive vs exact" (the rods' inertia) and "twin vs
    massive" (the engine's own error) last; the line style of each r differs. Colours: twin vs
    massive red, massive vs exact orange, twin vs exact brown, twin vs hinge purple, exact vs hinge blue.
    """
    plt = _plt()
    raws = [r for r in raws if "trajectory" in r]
    ncol = min(2, len(raws))
    nrow = math.ceil(len(raws) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.4 * ncol, 4.4 * nrow), squeeze=False)
    order = {"exact vs hinge": 0, "twin vs hinge": 1, "twin vs exact": 2, "massive vs exact": 3,
             "twin vs massive": 4}
    for ax, res in zip(axes.ravel(), raws):
        tr = res["trajectory"]
        t = tr["t"]
        rs = sorted(tr["r_values"], reverse=True)
        lo = np.inf

        def kind(k: str) -> str:
            a, b = k.split(" vs ")
            return f"{a.split()[0]} vs {b.split()[0]}"

        for k in sorted(tr["distance"], key=lambda k: (order.get(kind(k), 3), k)):
            d = tr["distance"][k]
            a = k.split(" vs ")[0]
            r = float(a.split("r=")[1])
            i = rs.index(r) if r in rs else 0
            pos = d > 0
            st = {"exact vs hinge": {"color": "tab:blue", "lw": 4.5 - 1.5 * min(i, 2), "alpha": 0.35,
                                     "ls": "-", "zorder": 2},
                  "twin vs hinge": {"color": "tab:purple", "lw": 1.3, "alpha": 1.0,
                                    "ls": ["--", ":", "-."][i % 3], "zorder": 3},
                  "twin vs exact": {"color": "tab:brown", "lw": 2.2, "alpha": 0.5,
                                    "ls": ["-", "--", ":"][i % 3], "zorder": 4},
                  "massive vs exact": {"color": "tab:orange", "lw": 1.2, "alpha": 1.0,
                                       "ls": ["-", "--", ":"][i % 3], "zorder": 5},
                  "twin vs massive": {"color": "tab:red", "lw": 1.4, "alpha": 1.0,
                                      "ls": ["-", "--", ":"][i % 3], "zorder": 6}}.get(
                kind(k), {"color": "0.5", "lw": 1.0, "ls": "-", "zorder": 1})
            ax.semilogy(t[pos], d[pos], label=k, **st)
            if pos.any():
                lo = min(lo, float(d[pos].min()))
        for tol in tr["tolerances"]:
            ax.axhline(tol, color="0.7", lw=0.6, zorder=0)
        ax.set_ylim(bottom=max(lo / 2.0, 1e-12))
        ax.set_xlabel("time t (dimensionless)")
        ax.set_ylabel("distance in (θ, θ̇) from the same start")
        ax.set_title(_case_title(res), fontsize=10)
        ax.legend(fontsize=7.5, loc="lower right", ncol=2, framealpha=0.9)
    for ax in axes.ravel()[len(raws):]:
        ax.set_visible(False)
    return _save(plt, fig, path, dpi=110)


def fig_convergence(raws: list[dict[str, Any]], path: Path) -> Path:
    """Log-log error against each convergence parameter, with the fitted observed order.

    One case: its studies three panels a row. Several: one row per study, one column per case.
    """
    plt = _plt()
    from matplotlib.ticker import NullFormatter

    raws = [r for r in raws if "convergence" in r]
    names = list(dict.fromkeys(n for r in raws for n in r["convergence"]))
    if len(raws) == 1:
        ncol = min(3, len(names))
        nrow = math.ceil(len(names) / ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(4.4 * ncol, 3.6 * nrow), squeeze=False)
        slots = {(0, n): axes.ravel()[k] for k, n in enumerate(names)}
        unused = list(axes.ravel()[len(names):])
    else:
        fig, axes = plt.subplots(len(names), len(raws), figsize=(4.2 * len(raws), 3.4 * len(names)),
                                 squeeze=False)
        slots = {(j, n): axes[i, j] for i, n in enumerate(names) for j in range(len(raws))}
        unused = [slots[(j, n)] for j, r in enumerate(raws) for n in names if n not in r["convergence"]]
    for j, res in enumerate(raws):
        for name, c in res["convergence"].items():
            ax = slots[(0 if len(raws) == 1 else j, name)]
            v = np.asarray(c["values"])
            ax.loglog(v, c["error"], "o-", color="tab:red", label=f"to {c['reference']}")
            vv = v
            fit = c["fit"]
            ax.loglog(vv, fit["prefactor"] * vv ** fit["order"], "k:", lw=1.2,
                      label=f"order {fit['order']:.2f} (expected {c['expected']:g})")
            ax.set_xlabel(CONVERGENCE_AXES.get(name, c["parameter"]), fontsize=9)
            ax.set_ylabel(METRIC_AXES[c.get("metric", "state_late")].format(T=c["T"], half=c["T"] / 2), fontsize=9)
            ax.set_title(f"{CONVERGENCE_TITLES.get(name, name)}\n{_case_title(res)}", fontsize=9.5)
            ax.tick_params(labelsize=8.5)
            ax.legend(fontsize=8)
            ax.xaxis.set_minor_formatter(NullFormatter())
    for ax in unused:
        ax.set_visible(False)
    return _save(plt, fig, path, dpi=110)


def fig_histograms(raws: list[dict[str, Any]], path: Path) -> Path:
    """Angle-criterion histograms (top) and cos theta1 histograms (bottom) overlaid, one column per case."""
    plt = _plt()
    raws = [r for r in raws if "models" in r]
    fig, axes = plt.subplots(2, len(raws), figsize=(4.2 * len(raws), 6.0), squeeze=False)
    for j, res in enumerate(raws):
        rs = _rs(res)
        for lab in _shown_models(res):
            m = res["models"][lab]
            st = _style(lab, rs)
            phi = np.degrees(m["angles"]["phi"])
            axes[0, j].hist(phi, bins=40, range=(0, 90), density=True, histtype="step", label=lab, **st)
            axes[1, j].hist(m["orbit"]["cos_theta1"], bins=50, range=(-1, 1), density=True,
                            histtype="step", label=lab, **st)
        axes[0, j].set_xlabel("angle φ (degrees)")
        axes[0, j].set_title(_case_title(res), fontsize=9)
        axes[1, j].set_xlabel("cos θ1")
        axes[0, j].legend(fontsize=6)
        for name, ax in (("phi", axes[0, j]), ("cos_theta1", axes[1, j])):
            ks = [(k, c["tests"].get(f"hist_{name}")) for k, c in res["comparisons"].items()
                  if k.startswith("twin r=0.1 vs hinge")]
            if ks and ks[0][1] is not None:
                ax.text(0.02, 0.97, f"twin r=0.1 vs hinge: p = {ks[0][1]['p_value']:.2g}",
                        transform=ax.transAxes, fontsize=7, va="top")
    return _save(plt, fig, path, dpi=120)


def fig_spectra(raws: list[dict[str, Any]], path: Path) -> Path:
    """Power spectra of cos theta1 (top) and theta_dot1 (bottom) with batch error bands, one column per case."""
    plt = _plt()
    raws = [r for r in raws if "models" in r]
    fig, axes = plt.subplots(2, len(raws), figsize=(4.2 * len(raws), 6.0), squeeze=False)
    for j, res in enumerate(raws):
        p = res["preset"]
        rs = _rs(res)
        lims = {key: [0.05, np.inf, 0.0] for key in stat.SPECTRA}  # f_max, y_min, y_max
        for lab in _shown_models(res):
            m = res["models"][lab]
            st = _style(lab, rs)
            for i, key in enumerate(stat.SPECTRA):
                f, P = stat.batch_spectra(m["orbit"][key], m["orbit"]["h"], batch=p["spec_batch"],
                                          nperseg=p["nperseg"])
                mean = P.mean(axis=0)
                se = P.std(axis=0, ddof=1) / math.sqrt(P.shape[0])
                ax = axes[i, j]
                ax.semilogy(f[1:], mean[1:], lw=1.0, label=lab, **st)
                ax.fill_between(f[1:], np.maximum(mean - se, mean * 0.1)[1:], (mean + se)[1:],
                                color=st["color"], alpha=0.15, lw=0)
                c = np.cumsum(mean[1:]) / max(mean[1:].sum(), 1e-300)
                k = min(int(np.searchsorted(c, 0.999)) + 1, f.size - 1)
                fmax = min(float(f[-1]), 1.5 * float(f[k]))
                inside = (f > 0) & (f <= fmax)
                lims[key][0] = max(lims[key][0], fmax)
                lims[key][1] = min(lims[key][1], float(mean[inside].min()))
                lims[key][2] = max(lims[key][2], float(mean[inside].max()))
        for i, key in enumerate(stat.SPECTRA):
            fmax, ylo, yhi = lims[key]
            axes[i, j].set_xlim(0, fmax)
            if np.isfinite(ylo) and ylo > 0:
                axes[i, j].set_ylim(ylo / 3.0, yhi * 3.0)
            axes[i, j].set_xlabel("frequency (cycles per time unit)")
            axes[i, j].set_ylabel(f"PSD of {_SYMBOL.get(key, key)}")
        axes[0, j].set_title(_case_title(res), fontsize=9)
        axes[0, j].legend(fontsize=6)
    return _save(plt, fig, path, dpi=120)


def _twin_orbit_length(res: dict[str, Any]) -> int:
    """Number of cos theta1 samples in the twin's orbits (0 when the case has no twin)."""
    ns = [len(m["orbit"]["cos_theta1"]) for m in res["models"].values()
          if m["spec"]["model"] == "twin" and "orbit" in m]
    return min(ns) if ns else 0


def _chunk_floor(series: np.ndarray, n: int, max_chunks: int = 20) -> tuple[float, float, float] | None:
    """(min, median, max) of W1 between each length-n chunk of series and the rest of it.

    The distance a model run for n samples shows from the hinge by sampling alone. None when series
    holds < 2 chunks.
    """
    k = min(max_chunks, series.size // n)
    if k < 2:
        return None
    d = []
    for i in range(k):
        chunk = series[i * n:(i + 1) * n]
        rest = np.concatenate([series[: i * n], series[(i + 1) * n:]])
        d.append(sps.wasserstein_distance(chunk, rest))
    return float(np.min(d)), float(np.median(d)), float(np.max(d))


def fig_rdependence(raws: list[dict[str, Any]], path: Path) -> Path:
    """Distance to the hinge model against r (twin red, massive orange, exact blue); the rods' inertia apart from the pin radius.

    Top: Wasserstein distance W1 between the distributions of cos theta1 (grey: the distance between
    the two halves of the hinge's own series, a noise floor; red band and dashed line: range and
    median of the distance of twin-length chunks of the hinge series from the rest, the twin's
    sampling floor). Middle: |lambda1 - lambda1(hinge)| with its error bar, and the error bar alone
    (grey) for scale. The dotted line is proportional to r. Bottom (with the trajectory part): the
    three parts of the twin's distance from the hinge at t = 10 from the same start, against r: the
    pin radius (exact vs hinge, ~ r), the rods' inertia (massive vs exact, ~ m r^2) and the engine
    (twin vs massive), with guides proportional to r and r^2.
    """
    plt = _plt()
    from matplotlib.ticker import NullFormatter

    raws = [r for r in raws if "r_dependence" in r]
    rows = 3 if any("trajectory" in r for r in raws) else 2
    fig, axes = plt.subplots(rows, len(raws), figsize=(4.4 * len(raws), 3.1 * rows), squeeze=False)
    for j, res in enumerate(raws):
        for fam in ("exact", "massive", "twin"):
            rows_f = sorted((m["spec"]["r"], lab) for lab, m in res["models"].items()
                            if m["spec"]["model"] == fam and set(m["spec"]) <= {"model", "r"}
                            and f"{lab} vs hinge" in res["comparisons"])
            if not rows_f:
                continue
            r = np.array([x[0] for x in rows_f])
            tests = [res["comparisons"][f"{lab} vs hinge"]["tests"] for _r, lab in rows_f]
            w1 = [t["hist_cos_theta1"]["wasserstein"] for t in tests]
            fmt = {"twin": "o-", "massive": "d--", "exact": "s:"}[fam]
            axes[0, j].loglog(r, w1, fmt, color=_COLORS[fam], label=fam)
            d = np.abs([t["lambda1"]["diff"] for t in tests])
            e = np.array([t["lambda1"]["err"] for t in tests])
            axes[1, j].errorbar(r, d, yerr=e, fmt=fmt, color=_COLORS[fam], capsize=2, label=fam)
            if fam == "exact":
                axes[1, j].plot(r, e, color="0.6", lw=0.8, label="error bar (exact)")
                axes[0, j].loglog(r, w1[-1] * r / r[-1], "k:", lw=0.8, label="∝ r")
        hc = np.asarray(res["models"]["hinge"]["orbit"]["cos_theta1"], float)
        floor = float(sps.wasserstein_distance(hc[: hc.size // 2], hc[hc.size // 2:]))
        axes[0, j].axhline(floor, color="0.6", lw=0.8, label="hinge: first vs second half")
        n_twin = _twin_orbit_length(res)
        if n_twin:
            band = _chunk_floor(hc, n_twin)
            if band is not None:
                axes[0, j].axhspan(band[0], band[2], color=_COLORS["twin"], alpha=0.12, lw=0,
                                   label="hinge chunks of the twin's length: range")
                axes[0, j].axhline(band[1], color=_COLORS["twin"], lw=0.8, ls="--",
                                   label="... median (twin's sampling floor)")
        axes[0, j].set_title(_case_title(res), fontsize=9)
        axes[0, j].set_ylabel("W1(cos θ1 of the model, of hinge)")
        axes[1, j].set_xscale("log")
        axes[1, j].set_ylabel("|λ1 − λ1(hinge)| (1 / time unit)")
        if rows == 3:
            _rdependence_parts(axes[2, j], res)
        for ax in axes[:, j]:
            ax.set_xlabel("pin radius r")
            ax.legend(fontsize=6)
            ax.xaxis.set_minor_formatter(NullFormatter())
    return _save(plt, fig, path, dpi=120)


def _rdependence_parts(ax, res: dict[str, Any], t_at: float = 10.0) -> None:
    """The pin radius, the rods' inertia and the engine apart: pair distances at t = ``t_at`` against r."""
    tr = res.get("trajectory")
    if tr is None:
        ax.set_visible(False)
        return
    i = min(len(tr["t"]) - 1, round(t_at / tr["h"]))
    rs = np.array(sorted(tr["r_values"]))
    for kind, (what, color) in PAIR_KINDS.items():
        a, b = kind.split(" vs ")
        d = []
        for r in rs:
            key = f"{a} r={r:g} vs " + ("hinge" if b == "hinge" else f"{b} r={r:g}")
            d.append(float(tr["distance"][key][i]) if key in tr["distance"] else np.nan)
        d = np.array(d)
        if np.all(~np.isfinite(d) | (d <= 0)):
            continue
        ax.loglog(rs, d, "o-", color=color, label=f"{kind}: {what}")
        k = int(np.nanargmax(rs * np.isfinite(d)))
        p = 1 if kind == "exact vs hinge" else 2 if kind == "massive vs exact" else None
        if p is not None:
            ax.loglog(rs, d[k] * (rs / rs[k]) ** p, ":", color=color, lw=0.8, label=f"∝ r{'²' if p == 2 else ''}")
    ax.set_ylabel(f"distance in (θ, θ̇) at t = {tr['t'][i]:g}")
    ax.set_title("the parts of the twin's distance from hinge", fontsize=8.5)


def fig_softness(raws: list[dict[str, Any]], path: Path) -> Path:
    """Softness sweeps: closure residual, leading exponents and smallest angle against tau, next to the potential model.

    Circles: solref (tau, 1) (critically damped closure); triangles: solref (tau, 1/tau) (closure of
    natural frequency 1, weakly damped), both with MuJoCo's regulariser; blue squares: solref
    (tau, 1) with the calibrated regulariser. Green: the potential model (21) at the same mu.
    """
    plt = _plt()
    raws = [r for r in raws if "softness" in r]
    fig, axes = plt.subplots(len(raws), 3, figsize=(13.0, 3.5 * len(raws)), squeeze=False)
    for i, res in enumerate(raws):
        sf = res["softness"]
        pot = sf["potential"]
        ok = [p for p in sf["points"] if "failed" not in p]
        labels = {"damped": "solref (τ, 1)", "spring": "solref (τ, 1/τ)",
                  "calibrated": "solref (τ, 1), calibrated R"}
        marks = {"damped": "o", "spring": "^", "calibrated": "s"}
        styles = {"damped": "-", "spring": ":", "calibrated": "-."}
        colors = {"damped": ("tab:red", "tab:orange"), "spring": ("tab:red", "tab:orange"),
                  "calibrated": ("tab:blue", "tab:cyan")}
        for name in ("damped", "spring", "calibrated"):
            pts = [p for p in ok if soft.series_of(p["spec"]) == name]
            if not pts:
                continue
            mk, lab, c1, c2 = marks[name], labels[name], *colors[name]
            pts = sorted(pts, key=lambda p: p["spec"]["solref"][0])
            tau = np.array([p["spec"]["solref"][0] for p in pts])
            axes[i, 0].loglog(tau, [p["residual_G_rms"] for p in pts], marker=mk, ls="-", color=c1,
                              label=f"twin {lab}: rms 3|F|/r")
            axes[i, 0].loglog(tau, [p["gap_max"] for p in pts], marker=mk, ls="--", color=c2,
                              label=f"twin {lab}: max gap / R")
            E = np.array([p["exponents"][:6] for p in pts])
            S = np.array([p["stderr"][:6] for p in pts])
            for k in range(E.shape[1]):
                axes[i, 1].errorbar(tau, E[:, k], yerr=S[:, k], marker=mk, ms=3, lw=0.8, capsize=2,
                                    ls=styles[name], color=c1 if k < 4 else c2,
                                    label=f"twin {lab}" if k == 0 else None)
            axes[i, 2].semilogx(tau, np.degrees([p["angle_stats"]["phi_min"] for p in pts]), marker=mk,
                                ls=styles[name], color=c1, label=f"twin {lab}: smallest angle")
        axes[i, 0].axhline(pot["residual_G_rms"], color="tab:green", label="potential (21): rms |G|")
        for k, lam in enumerate(pot["exponents"]):
            axes[i, 1].axhline(lam, color="tab:green", lw=0.6, ls="--", label="potential (21)" if k == 0 else None)
        axes[i, 2].axhline(np.degrees(pot["angle_stats"]["phi_min"]), color="tab:green",
                           label="potential (21): smallest angle")
        axes[i, 0].set_ylabel("closure residual")
        axes[i, 0].set_title(_case_title(res), fontsize=9)
        E_all = [float(p["exponents"][0]) for p in ok] or [0.5]
        axes[i, 1].set_xscale("log")
        axes[i, 1].set_ylim(-1.0, max(0.5, max(E_all) * 1.3))
        axes[i, 1].set_ylabel("Lyapunov exponents (6 largest)")
        axes[i, 2].set_ylim(bottom=0)
        axes[i, 2].set_ylabel("angle φ (degrees)")
        for ax in axes[i]:
            ax.set_xlabel("solref time constant τ")
            ax.legend(fontsize=5)
    return _save(plt, fig, path, dpi=120)


def case_figures(res: dict[str, Any], folder: Path) -> list[Path]:
    """The figures of one case in ``folder``: compare_trajectory/convergence/histograms/spectra/rdependence/softness.png."""
    return study_figures([res], folder)


def planned(raws: list[dict[str, Any]]) -> list[str]:
    """The file names of the figures :func:`study_figures` writes for ``raws`` (in :data:`FIGURES` order)."""
    out = []
    if any("trajectory" in r for r in raws):
        out.append("compare_trajectory.png")
    if any("convergence" in r for r in raws):
        out.append("compare_convergence.png")
    if any("models" in r for r in raws):
        out += ["compare_histograms.png", "compare_spectra.png", "compare_rdependence.png"]
    if any("softness" in r for r in raws):
        out.append("compare_softness.png")
    return out


def study_figures(raws: list[dict[str, Any]], folder: Path) -> list[Path]:
    """The figures of several cases (one panel or column per case) in ``folder``; returns the paths written."""
    folder = Path(folder)
    draw = {"compare_trajectory.png": fig_trajectory, "compare_convergence.png": fig_convergence,
            "compare_histograms.png": fig_histograms, "compare_spectra.png": fig_spectra,
            "compare_rdependence.png": fig_rdependence, "compare_softness.png": fig_softness}
    return [draw[name](raws, folder / name) for name in planned(raws)]
