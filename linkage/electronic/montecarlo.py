"""Monte Carlo over component tolerances, the diodes' spread and temperature: (26) per circuit, and its attractor.

Each circuit draws every resistor and capacitor of the generator uniformly within +-``tol_rc``
(relative), each diode pair's IS within +-``is_spread`` and N within +-``n_spread``, and one
temperature uniformly in ``temp_range`` (Celsius). (26) maps it to (mu_k, nu_k) per subsystem and
gamma, Omega. Its fate: if every mu_k < 0 the trivial equilibrium is globally stable, "decays",
without simulation (the energy E = sum a_k u_k^2 / 2 + w^2 / 2, with a_k > 0 the ratio of the two
coupling coefficients of subsystem k, has dE/dt = sum a_k (mu_k u_k^2 - nu_k u_k^4) - gamma w^2 < 0);
otherwise ngspice runs it from a point of the nominal attractor with a copy displaced by ``d0``: "decays" if W falls below 1e-4, else chaotic if the separation grows at a rate above 0.02
per tau, and "near the surface" if the rms of G = sum cos theta stays below 0.3 (0.1 at (30),
1.22 for uniform angles).

With ``trim=True`` each circuit's NIC resistors R1, R4, R7 are then set, subsystem by subsystem,
so that every mu_k equals (30)'s mu at that circuit's own elements, diodes and temperature (what a
trimmed, temperature-compensated g would do); nu_k, gamma and the couplings keep their spread.

Public API (stable; ``linkage robustness`` builds on it): :func:`sample_circuits`,
:func:`trim_circuit`, :func:`classify`, :func:`monte_carlo` (returns ``{"summary", "circuits"}``),
:func:`wilson_interval`, :data:`STUDY` (the configurations of docs/electronic.md),
:func:`run_study`, :func:`sensitivities` and :func:`draw_montecarlo` (the figure); the fates are
:data:`FATES`.
"""

from __future__ import annotations

import concurrent.futures
import math
import os
from typing import Any

import numpy as np

from linkage.electronic.elements import element_values, equation_parameters
from linkage.electronic.generator import Generator

#: The generator's resistors and capacitors (the demodulator's and CTH are instruments, left exact).
RC_ELEMENTS = tuple([f"R{i}" for i in range(1, 17)] + ["C1", "C2", "C3", "C4"])
#: Thresholds of the classification.
W_DEAD, RATE_CHAOS, G_RMS_SURFACE = 1e-4, 0.02, 0.3
#: Every fate a circuit can have, in the order of the tables.
FATES = ("chaotic, near the surface", "chaotic, off the surface", "regular", "decays", "failed")
#: The study of docs/electronic.md: name -> (label, keywords of :func:`monte_carlo`).
STUDY: dict[str, tuple[str, dict[str, Any]]] = {
    "rc1": ("R, C ±1 %, 27 °C", {"tol_rc": 0.01}),
    "rc5": ("R, C ±5 %, 27 °C", {"tol_rc": 0.05}),
    "rc1_temp1": ("R, C ±1 %, 26.5–27.5 °C", {"tol_rc": 0.01, "temp_range": (26.5, 27.5)}),
    "temp": ("nominal R, C, 20–35 °C", {"tol_rc": 0.0, "temp_range": (20.0, 35.0)}),
    "diodes": ("diodes IS ±5 %, N ±0.5 %, 27 °C", {"tol_rc": 0.0, "is_spread": 0.05, "n_spread": 0.005}),
    "rc5_trim": ("R, C ±5 %, 27 °C, R1, R4, R7 trimmed", {"tol_rc": 0.05, "trim": True}),
    "all_trim": ("R, C ±5 %, diodes, 20–35 °C, g compensated",
                 {"tol_rc": 0.05, "is_spread": 0.05, "n_spread": 0.005, "temp_range": (20.0, 35.0),
                  "trim": True}),
}


def sample_circuits(n: int, *, tol_rc: float = 0.01, is_spread: float = 0.0, n_spread: float = 0.0,
                    temp_range: tuple[float, float] = (27.0, 27.0), seed: int = 0,
                    trim: bool = False) -> list[dict[str, float]]:
    """``n`` sets of netlist overrides drawn as the module says (deterministic in ``seed``).

    ``trim``: each then passed through :func:`trim_circuit`.
    """
    _check_spreads(n, tol_rc, is_spread, n_spread, temp_range)
    rng = np.random.default_rng(seed)
    base = element_values()
    out = []
    for _ in range(n):
        o = {k: base[k] * (1 + tol_rc * rng.uniform(-1, 1)) for k in RC_ELEMENTS}
        for k in (1, 2, 3):
            o[f"IS{k}"] = base[f"IS{k}"] * (1 + is_spread * rng.uniform(-1, 1))
            o[f"N{k}"] = base[f"N{k}"] * (1 + n_spread * rng.uniform(-1, 1))
        o["TEMP"] = float(rng.uniform(*temp_range))
        out.append(trim_circuit(o) if trim else o)
    return out


def _check_spreads(n, tol_rc, is_spread, n_spread, temp_range) -> None:
    """ValueError naming the first bad argument of :func:`sample_circuits`."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n (circuits) must be an integer >= 1, got {n!r}")
    for name, v in (("tol_rc", tol_rc), ("is_spread", is_spread), ("n_spread", n_spread)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and 0 <= v < 0.5):
            raise ValueError(f"{name} must be a relative spread in [0, 0.5), got {v!r}")
    try:
        lo, hi = (float(x) for x in temp_range)
    except (TypeError, ValueError):
        raise ValueError(f"temp_range must be (low, high) in Celsius, got {temp_range!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and -50 <= lo <= hi <= 150):
        raise ValueError(f"temp_range must be (low, high) with -50 <= low <= high <= 150 Celsius, got {temp_range!r}")


def trim_circuit(overrides: dict[str, float], mu: float | None = None) -> dict[str, float]:
    """``overrides`` with R1, R4, R7 set so that every mu_k of (26) equals ``mu`` (default (30)'s)."""
    from linkage.electronic.elements import elements_for

    target = equation_parameters(element_values())["mu"] if mu is None else float(mu)
    return {**overrides, **elements_for(element_values(**overrides), mu=target)}


def wilson_interval(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval (lo, hi) of a binomial fraction k/n (95 % for the default z)."""
    if not (isinstance(n, (int, np.integer)) and n >= 1 and 0 <= k <= n):
        raise ValueError(f"need integers 0 <= k <= n, n >= 1; got k={k!r}, n={n!r}")
    p = k / n
    c = z * z / n
    mid = (p + c / 2) / (1 + c)
    half = z * math.sqrt(p * (1 - p) / n + c / (4 * n)) / (1 + c)
    return max(0.0, mid - half), min(1.0, mid + half)


def sensitivities(elements: tuple[str, ...] = (*RC_ELEMENTS, "IS1", "N1", "TEMP"), h: float = 1e-4) -> dict[str, float]:
    """Sensitivities d mu_1 / d ln(value) of (26) at the nominal elements for each of ``elements`` (TEMP: per kelvin).

    Central differences of :func:`linkage.electronic.elements.equation_parameters`; the spread of
    mu_1 that a uniform relative tolerance t of element e gives is ``|S_e| t / sqrt(3)`` (std).
    """
    base = element_values()
    out = {}
    for e in elements:
        if e == "TEMP":
            lo, hi = base[e] - 0.5, base[e] + 0.5
            den = 1.0
        else:
            lo, hi = base[e] * (1 - h), base[e] * (1 + h)
            den = 2 * h
        mu = [equation_parameters(element_values(**{e: v}))["mu_k"][0] for v in (lo, hi)]
        out[e] = (mu[1] - mu[0]) / den
    return out


def divergence_rate(gen: Generator, x, *, T: float, d0: float = 1e-6, dt: float = 0.5, seed: int = 0):
    """(rate per tau, the reference run) of a run of ``gen`` and a copy displaced by ``d0`` (theta, u, w).

    The rate is the slope of log d(t) over the samples with 10 d0 < d < 1e-2 (at least 5), else
    log(d(T)/d0)/T.
    """
    from linkage.electronic.generator import run_many

    x = gen.full_state(x)
    v = np.zeros(13)
    v[:7] = np.random.default_rng(seed).normal(size=7)
    y = x + v * (d0 / np.linalg.norm(v[:7]))
    a, b = run_many(gen, [x, y], 0.0, dt, round(T / dt), workers=2)
    d = np.linalg.norm(a.X[:, :7] - b.X[:, :7], axis=1)
    m = (d > 10 * d0) & (d < 1e-2)
    if m.sum() >= 5:
        rate = float(np.polyfit(a.t[m], np.log(d[m]), 1)[0])
    else:
        rate = math.log(max(d[-1], 1e-300) / d0) / T
    return rate, a


def classify(overrides: dict[str, float], x0, *, T: float = 300.0, d0: float = 1e-6) -> dict[str, Any]:
    """(26) of one circuit and the fate of its attractor (see the module)."""
    eq = equation_parameters(element_values(**overrides))
    rec: dict[str, Any] = {"mu_k": eq["mu_k"], "nu_k": eq["nu_k"], "gamma": eq["gamma"], "Omega": eq["Omega"],
                           "temp": overrides.get("TEMP", 27.0)}
    if max(eq["mu_k"]) < 0:
        return {**rec, "fate": "decays", "simulated": False}
    gen = Generator(overrides=overrides)
    try:
        rate, run = divergence_rate(gen, x0, T=T, d0=d0)
    except (RuntimeError, TimeoutError, ValueError) as exc:
        return {**rec, "fate": "failed", "simulated": True, "error": str(exc).splitlines()[0][:200]}
    half = run.X[len(run.X) // 2:]
    W = 0.5 * (half[:, 3:6] ** 2).sum(axis=1).mean()
    G_rms = float(np.sqrt(np.mean(np.cos(half[:, :3]).sum(axis=1) ** 2)))
    if W < W_DEAD:
        fate = "decays"
    elif rate > RATE_CHAOS:
        fate = "chaotic, near the surface" if G_rms < G_RMS_SURFACE else "chaotic, off the surface"
    else:
        fate = "regular"
    return {**rec, "fate": fate, "simulated": True, "rate": rate, "W_mean": float(W), "G_rms": G_rms}


def monte_carlo(n: int = 40, *, tol_rc: float = 0.01, is_spread: float = 0.0, n_spread: float = 0.0,
                temp_range: tuple[float, float] = (27.0, 27.0), T: float = 300.0, seed: int = 0,
                workers: int | None = None, trim: bool = False, progress=None) -> dict[str, Any]:
    """``n`` circuits: their (26) and fates, and a summary.

    ``summary``: the arguments, ``counts`` and ``fractions`` per fate, ``wilson95`` (the 95 % Wilson
    interval of each fraction), quantiles 5/50/95 % of mu_k, nu_k (all subsystems) and gamma.
    ``circuits``: one record per circuit (:func:`classify`). ``workers``: circuits classified at once
    (each runs two ngspice processes; default half the cores); ``progress(done, n)``: called after
    each circuit. Ctrl-C stops the pool and propagates.
    """
    from linkage.electronic.convergence import start_state

    if not (isinstance(T, (int, float)) and math.isfinite(T) and T >= 20):
        raise ValueError(f"T (tau per circuit) must be a finite number >= 20, got {T!r}")
    circuits = sample_circuits(n, tol_rc=tol_rc, is_spread=is_spread, n_spread=n_spread, temp_range=temp_range,
                               seed=seed, trim=trim)
    x0 = start_state(seed)
    workers = workers or max(1, (os.cpu_count() or 2) // 2)
    recs: list[dict[str, Any]] = [{}] * n
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        jobs = {pool.submit(classify, o, x0, T=T): i for i, o in enumerate(circuits)}
        try:
            for done, job in enumerate(concurrent.futures.as_completed(jobs), 1):
                recs[jobs[job]] = job.result()
                if progress is not None:
                    progress(done, n)
        except BaseException:
            for j in jobs:
                j.cancel()
            raise
    fates = [r["fate"] for r in recs]
    mu = np.concatenate([r["mu_k"] for r in recs])
    nu = np.concatenate([r["nu_k"] for r in recs])
    gam = np.array([r["gamma"] for r in recs])
    q = (0.05, 0.5, 0.95)
    summary = {
        "n": n, "tol_rc": tol_rc, "is_spread": is_spread, "n_spread": n_spread, "temp_range": list(temp_range),
        "trim": bool(trim), "T": float(T), "seed": seed,
        "counts": {f: fates.count(f) for f in FATES},
        "fractions": {f: fates.count(f) / n for f in FATES},
        "wilson95": {f: list(wilson_interval(fates.count(f), n)) for f in FATES},
        "mu_quantiles": np.quantile(mu, q).tolist(), "nu_quantiles": np.quantile(nu, q).tolist(),
        "gamma_quantiles": np.quantile(gam, q).tolist(),
        "fraction_all_mu_in_0_0.5": float(np.mean([0 < min(r["mu_k"]) and max(r["mu_k"]) < 0.5 for r in recs])),
    }
    return {"summary": summary, "circuits": recs}


def run_study(names: tuple[str, ...] | None = None, *, n: int = 40, T: float = 300.0, seed: int = 0,
              workers: int | None = None, progress=None) -> dict[str, Any]:
    """The study: :func:`monte_carlo` for each configuration of :data:`STUDY`, and the sensitivities.

    ``names``: a subset of :data:`STUDY`. Returns ``{"configs": {name: {"label", "summary",
    "circuits"}}, "sensitivities", "n", "T", "seed"}``; ``progress(name, done, n)``: after each circuit.
    """
    names = tuple(STUDY) if names is None else tuple(names)
    unknown = [k for k in names if k not in STUDY]
    if unknown:
        raise ValueError(f"unknown Monte Carlo configuration(s) {', '.join(unknown)}; choose from {', '.join(STUDY)}")
    out: dict[str, Any] = {"n": n, "T": T, "seed": seed, "configs": {}, "sensitivities": sensitivities()}
    for k in names:
        label, kw = STUDY[k]
        cb = None if progress is None else (lambda d, m, k=k: progress(k, d, m))
        r = monte_carlo(n, T=T, seed=seed, workers=workers, progress=cb, **kw)
        out["configs"][k] = {"label": label, "summary": r["summary"],
                             "circuits": [{key: c.get(key) for key in ("mu_k", "nu_k", "temp", "fate", "rate",
                                                                        "G_rms", "W_mean")} for c in r["circuits"]]}
    return out


def draw_montecarlo(axes, mus: dict[str, np.ndarray], summaries: dict[str, dict[str, Any]], *,
                    band: tuple[float, float] | None = None, colors=None) -> None:
    """Draw the Monte Carlo's figure into ``axes`` (one matplotlib axes, or two with ``summaries``).

    Left: the distribution (ECDF) of mu_k of each configuration, ``mus`` {label: (m,) array}, with
    the band of mu ``band`` shaded (default: 0 to the paper's non-hyperbolic 0.4544). Right, when
    ``summaries`` {label: :func:`monte_carlo`'s summary} is not empty: the fraction of each fate
    with its 95 % Wilson interval.
    """
    from linkage.catalog import PAPER

    band = (0.0, PAPER["circuit_mu_nonhyperbolic"].value) if band is None else band
    ax = axes[0]
    for i, (label, mu) in enumerate(mus.items()):
        xs = np.sort(np.asarray(mu, dtype=float).ravel())
        ax.step(xs, np.arange(1, xs.size + 1) / xs.size, where="post", lw=1.0, label=label,
                color=None if colors is None else colors[i % len(colors)])
    ax.axvspan(*band, color="0.85", zorder=0, label=f"0 < μ < {band[1]:g} (at {band[1]:g}: tangencies, Fig. 24 d)")
    ax.set_xlim(-3, 3)
    ax.set_xlabel(r"$\mu_k$ of (26)")
    ax.set_ylabel(r"fraction of the subsystems with $\mu_k$ below")
    ax.legend(fontsize=6.5, loc="upper left")
    if not summaries:
        return
    ax = axes[1]
    names = list(summaries)
    for j, fate in enumerate(FATES[:4]):
        k = np.array([summaries[c]["counts"][fate] for c in names])
        n = np.array([summaries[c]["n"] for c in names])
        lo, hi = np.array([wilson_interval(int(a), int(b)) for a, b in zip(k, n)]).T
        xs = np.arange(len(names)) + (j - 1.5) * 0.2
        ax.errorbar(xs, k / n, yerr=[k / n - lo, hi - k / n], fmt="o", ms=4, capsize=2, label=fate)
    ax.set_xticks(np.arange(len(names)), names, rotation=20, ha="right", fontsize=6.5)
    ax.set_ylabel("fraction of circuits (95 % Wilson)")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=6.5)
