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


def sample_circuits(n: int, *, tol_rc: float = 0.01, is_spread: float = 0.0, n_spread: float = 0.0,
                    temp_range: tuple[float, float] = (27.0, 27.0), seed: int = 0) -> list[dict[str, float]]:
    """``n`` sets of netlist overrides drawn as the module says (deterministic in ``seed``)."""
    rng = np.random.default_rng(seed)
    base = element_values()
    out = []
    for _ in range(n):
        o = {k: base[k] * (1 + tol_rc * rng.uniform(-1, 1)) for k in RC_ELEMENTS}
        for k in (1, 2, 3):
            o[f"IS{k}"] = base[f"IS{k}"] * (1 + is_spread * rng.uniform(-1, 1))
            o[f"N{k}"] = base[f"N{k}"] * (1 + n_spread * rng.uniform(-1, 1))
        o["TEMP"] = float(rng.uniform(*temp_range))
        out.append(o)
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
                workers: int | None = None) -> dict[str, Any]:
    """``n`` circuits: their (26) and fates, and a summary (fractions, quantiles of mu_k, nu_k, gamma)."""
    from linkage.electronic.convergence import start_state

    x0 = start_state(seed)
    circuits = sample_circuits(n, tol_rc=tol_rc, is_spread=is_spread, n_spread=n_spread, temp_range=temp_range,
                               seed=seed)
    workers = workers or max(1, (os.cpu_count() or 2) // 2)
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        recs = list(pool.map(lambda o: classify(o, x0, T=T), circuits))
    fates = [r["fate"] for r in recs]
    mu = np.concatenate([r["mu_k"] for r in recs])
    nu = np.concatenate([r["nu_k"] for r in recs])
    gam = np.array([r["gamma"] for r in recs])
    q = (0.05, 0.5, 0.95)
    summary = {
        "n": n, "tol_rc": tol_rc, "is_spread": is_spread, "n_spread": n_spread, "temp_range": list(temp_range),
        "fractions": {f: fates.count(f) / n for f in sorted(set(fates))},
        "mu_quantiles": np.quantile(mu, q).tolist(), "nu_quantiles": np.quantile(nu, q).tolist(),
        "gamma_quantiles": np.quantile(gam, q).tolist(),
        "fraction_all_mu_in_0_0.5": float(np.mean([0 < min(r["mu_k"]) and max(r["mu_k"]) < 0.5 for r in recs])),
    }
    return {"summary": summary, "circuits": recs}
