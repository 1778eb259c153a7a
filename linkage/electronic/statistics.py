"""Statistics of the electronic twin side by side with (27): <u^2>, std, mean W, the distribution of G; figures.

Each system runs ``chains`` independent orbits (different seeds; the electronic ones in parallel
ngspice processes); every orbit is cut into equal consecutive segments. Every statistic is that of
all samples pooled, with the delete-one-segment jackknife's standard error (for means this is the
batch-means error; for a std or a quantile it does not depend on the segment length, unlike the
mean of per-segment values). Valid when a segment is much longer than the correlation time:
~11 tau for W at (30), but 200-1000 tau for G (its slow excursions off the surface): the
distribution of G needs many long independent orbits, one block each.
"""

from __future__ import annotations

import concurrent.futures
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from analysis.orbit import sample_orbit
from analysis.stats import integrated_autocorrelation_time
from linkage.outputs import atomic_path, check_output_file

#: Edges of the histograms of G = sum cos theta (the attractor at (30) has std G ~ 0.1).
G_EDGES = np.linspace(-0.5, 0.5, 21)
#: Quantiles of G reported.
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)


def _statistics(obs: dict[str, np.ndarray], keep: np.ndarray) -> dict[str, Any]:
    """Every statistic of the samples ``keep`` (a boolean mask) of the pooled observables."""
    U, W, G = obs["U"][keep], obs["W"][keep], obs["G"][keep]
    width = np.diff(G_EDGES)
    out: dict[str, Any] = {
        "u1_sq": np.mean(U[:, 0] ** 2), "u_sq": np.mean(U**2), "u1_std": np.std(U[:, 0]),
        "W_mean": np.mean(W), "W_std": np.std(W), "G_mean": np.mean(G), "G_std": np.std(G),
        "hist_G": np.histogram(G, G_EDGES)[0] / (len(G) * width),
    }
    for q in QUANTILES:
        out[f"G_q{q:g}"] = np.quantile(G, q)
    if "G_demod" in obs:
        Gd = obs["G_demod"][keep]
        out["G_demod_std"] = np.std(Gd)
        out["hist_G_demod"] = np.histogram(Gd, G_EDGES)[0] / (len(Gd) * width)
    return out


def jackknife(obs: dict[str, np.ndarray], labels: np.ndarray) -> dict[str, Any]:
    """Each statistic of the pooled samples with its delete-one-segment jackknife standard error.

    ``labels`` (m,): the segment of each sample. Returns {name: (value, stderr)} (histograms as lists).
    """
    full = _statistics(obs, np.ones(len(labels), dtype=bool))
    segs = np.unique(labels)
    loo = [_statistics(obs, labels != k) for k in segs]
    n = len(segs)
    out: dict[str, Any] = {}
    for key, v in full.items():
        vals = np.array([d[key] for d in loo])
        err = np.sqrt((n - 1) / n * np.sum((vals - vals.mean(axis=0)) ** 2, axis=0))
        out[key] = (np.asarray(v).tolist(), err.tolist()) if np.ndim(v) else (float(v), float(err))
    return out


def orbit_observables(system, seed: int, *, T: float, transient: float, dt: float, every: int = 1) -> dict[str, np.ndarray]:
    """Sample one orbit of ``system`` and return ``U`` (m, 3) = u1..3, ``W``, ``G`` (and ``G_demod``)."""
    orb = sample_orbit(system, None, dt=dt, T=T, every=every, transient=transient, seed=seed)
    obs = system.observe(orb.X, orb.t)
    out = {"U": orb.X[:, 3:6].copy(), "W": obs["W"], "G": obs["G"]}
    if "G_demod" in obs:
        out["G_demod"] = obs["G_demod"]
    return out


def ensemble_statistics(system, *, T: float, transient: float = 50.0, chains: int = 2, nseg: int = 10,
                        dt: float | None = None, every: int = 1, seed: int = 0,
                        workers: int | None = None) -> dict[str, Any]:
    """Statistics of ``chains`` orbits of ``T`` tau each (seeds ``seed``, ``seed + 1``, ...), with errors.

    Each orbit is cut into ``nseg // chains`` segments (``nseg = chains``: the orbits themselves are
    the blocks, which G needs: its correlation time is 200-1000 tau at (30)). Returns {statistic: (value, stderr)} for ``u1_sq`` (<u1^2>), ``u_sq`` (<u_k^2> over k),
    ``u1_std``, ``W_mean``, ``W_std``, ``G_mean``, ``G_std``, ``G_q<q>`` (quantiles), ``G_demod_std``
    (electronic only); ``hist_G`` / ``hist_G_demod``: (density (bins,), stderr (bins,)) on
    :data:`G_EDGES`; ``segments``: the number of segments; ``T``, ``chains``; ``tau_int_W``,
    ``tau_int_G``: the integrated autocorrelation times (tau, mean over the orbits).
    """
    dt = float(dt or system.default_dt)
    workers = workers or max(1, min(chains, os.cpu_count() or 1))
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        obs = list(pool.map(lambda i: orbit_observables(system, seed + i, T=T, transient=transient, dt=dt,
                                                        every=every), range(chains)))
    per = max(1, nseg // chains)
    if per * chains < 2:
        raise ValueError(f"need at least 2 segments in all, got chains={chains}, nseg={nseg}")
    pooled = {k: np.concatenate([o[k] for o in obs]) for k in obs[0]}
    labels = np.concatenate([c * per + np.minimum(np.arange(len(o["W"])) * per // len(o["W"]), per - 1)
                             for c, o in enumerate(obs)])
    out: dict[str, Any] = {"segments": per * chains, "T": T, "chains": chains, "dt": dt * every}
    out.update(jackknife(pooled, labels))
    h = dt * every
    out["tau_int_W"] = float(np.mean([integrated_autocorrelation_time(o["W"], h) for o in obs]))
    out["tau_int_G"] = float(np.mean([integrated_autocorrelation_time(o["G"], h) for o in obs]))
    return out


def compare(a: dict[str, Any], b: dict[str, Any]) -> dict[str, Any]:
    """The z-scores (a - b) / sqrt(err_a^2 + err_b^2) of the common scalar statistics, and a chi^2.

    The chi^2 of the G histograms (``hist_G_chi2``, ``hist_G_bins``: the bins where either is nonzero).
    """
    z = {}
    for k, v in a.items():
        if k in b and isinstance(v, tuple) and isinstance(v[0], float):
            (va, ea), (vb, eb) = v, b[k]
            z[k] = (va - vb) / math.hypot(ea, eb) if math.hypot(ea, eb) > 0 else float("nan")
    da, ea = (np.asarray(x) for x in a["hist_G"])
    db, eb = (np.asarray(x) for x in b["hist_G"])
    m = (da > 0) | (db > 0)
    chi2 = float(np.sum((da[m] - db[m]) ** 2 / np.maximum(ea[m] ** 2 + eb[m] ** 2, 1e-30)))
    return {"z": z, "hist_G_chi2": chi2, "hist_G_bins": int(m.sum())}


def statistics_comparison(*, T_spice: float = 5000.0, T_27: float = 20000.0, chains: int = 8, nseg: int = 8,
                          seed: int = 0, spice_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """The electronic twin at (30) against (27) at the same (26) parameters.

    ``spice_params``: for ``make_circuit_spice``. Returns both statistics and their comparison.
    """
    from linkage.electronic.system import make_circuit_spice
    from linkage.reduced import make_reduced

    spice = make_circuit_spice(**(spice_params or {}))
    p = {k: spice.params[k] for k in ("mu", "nu", "gamma", "Omega")}
    ref = make_reduced("circuit", **p)
    a = ensemble_statistics(spice, T=T_spice, chains=chains, nseg=nseg, seed=seed)
    # (27): RK4 at its default step, sampled at the electronic twin's interval
    every = round(spice.default_dt / ref.default_dt)
    b = ensemble_statistics(ref, T=T_27, transient=300.0, chains=chains, nseg=nseg, seed=seed, every=every)
    return {"spice": a, "circuit": b, "comparison": compare(a, b), "params": p,
            "spice_settings": spice.generator.settings()}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_theta_space(path: str | Path, X_spice: np.ndarray, X_27: np.ndarray, theta_demod: np.ndarray) -> Path:
    """Fig. 22 (a)/(d) side by side: trajectories in (theta1, theta2, theta3) mod 2 pi.

    Of (27), of the VCO phases and of the demodulated phases of the ngspice run.
    """
    out = check_output_file(path, "path", suffixes=(".png",))
    assert out is not None
    plt = _plt()
    fig = plt.figure(figsize=(13.5, 4.8))
    draw_theta_space(fig, X_spice, X_27, theta_demod)
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)
    return out


def draw_theta_space(fig, X_spice: np.ndarray, X_27: np.ndarray, theta_demod: np.ndarray) -> None:
    """Draw the three panels of :func:`plot_theta_space` into the matplotlib figure ``fig``.

    ``X_spice`` (m, 13) or (m, 7+), ``X_27`` (m', 7): states; ``theta_demod`` (m, 3): radians.
    """
    panels = ((X_27[:, :3], "(27), project's kernel"), (X_spice[:, :3], "ngspice: VCO phases"),
              (theta_demod, "ngspice: demodulated arg(x + iy)"))
    for i, (th, title) in enumerate(panels):
        ax = fig.add_subplot(1, 3, i + 1, projection="3d")
        w = np.remainder(th + np.pi, 2 * np.pi) - np.pi
        ax.scatter(w[:, 0], w[:, 1], w[:, 2], s=1.2, color=("C0", "C1", "C2")[i], alpha=0.5, linewidths=0)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel(r"$\theta_1$")
        ax.set_ylabel(r"$\theta_2$")
        ax.set_zlabel(r"$\theta_3$")
        ax.set_box_aspect(None, zoom=0.88)
    fig.subplots_adjust(left=0.0, right=0.97, bottom=0.03, top=0.9, wspace=0.05)


def plot_histograms(path: str | Path, hists: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]], *,
                    xlabel: str = r"$G = \sum\cos\theta_k$", title: str = "") -> Path:
    """Histograms (densities with batch-means error bars) of several runs: {label: (edges, density, err)}."""
    out = check_output_file(path, "path", suffixes=(".png",))
    assert out is not None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.2, 4.2))
    draw_histograms(ax, hists, xlabel=xlabel, title=title)
    fig.tight_layout()
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return out


def draw_histograms(ax, hists: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]], *,
                    xlabel: str = r"$G = \sum\cos\theta_k$", title: str = "") -> None:
    """Draw the histograms of :func:`plot_histograms` ({label: (edges, density, err)}) into the axes ``ax``."""
    for label, (edges, dens, err) in hists.items():
        c = 0.5 * (edges[1:] + edges[:-1])
        ax.errorbar(c, dens, yerr=err, fmt="-", lw=1, capsize=1.5, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("density")
    if title:
        ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
