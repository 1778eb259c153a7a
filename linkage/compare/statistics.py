"""Statistical agreement at the paper's parameters: W, exponents, angle histograms, spectra, two-sample tests, r-dependence."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

import analysis
from linkage.compare.common import DT_REDUCED, disk_part, make_model, start_state

#: Bumped when the statistics or tests change (part of the cache key of the comparisons).
STAT_VERSION = 4
#: Series longer than this are thinned (every k-th sample, the same k for both) before the block test.
MAX_TEST_SAMPLES = 6000
#: Significance level of every test and of the family-wise (Holm) verdict.
ALPHA = 0.05
#: Scalar statistics compared with their error bars (z-tests).
SCALARS = ("W_mean", "W_std", "lambda1", "lambda2", "lambda3", "lambda4", "phi_mean")
#: Distributions compared by a block-permutation two-sample test (time series of samples).
DISTRIBUTIONS = ("cos_theta1", "phi")
#: Spectra compared by a batch-permutation test.
SPECTRA = ("cos_theta1", "theta_dot1")


# --------------------------------------------------------------------------- two-sample tests


def _sps():
    """scipy.stats, imported on first use (it costs ~0.5 s; the CLI builds its parser without it)."""
    from scipy import stats

    return stats


def ks_statistic(x: np.ndarray, y: np.ndarray) -> float:
    """Two-sample Kolmogorov-Smirnov statistic sup |F_x - F_y| of samples x (n,), y (m,)."""
    xs = np.sort(np.asarray(x, dtype=float).ravel())
    ys = np.sort(np.asarray(y, dtype=float).ravel())
    if xs.size == 0 or ys.size == 0:
        raise ValueError("both samples must be non-empty")
    grid = np.concatenate([xs, ys])
    fx = np.searchsorted(xs, grid, side="right") / xs.size
    fy = np.searchsorted(ys, grid, side="right") / ys.size
    return float(np.max(np.abs(fx - fy)))


def _permutation_test(statistic, A: np.ndarray, B: np.ndarray, n_perm: int, seed: int) -> tuple[float, float]:
    """(observed statistic(A, B), permutation p-value (1 + count) / (1 + n_perm)).

    Over relabellings of the pooled rows of A (na, ...) and B (nb, ...) (rows: blocks or batches, exchangeable under the null).
    """
    obs = statistic(A, B)
    pool = np.concatenate([A, B], axis=0)
    na = A.shape[0]
    rng = np.random.default_rng(seed)
    count = 0
    for _ in range(int(n_perm)):
        idx = rng.permutation(pool.shape[0])
        if statistic(pool[idx[:na]], pool[idx[na:]]) >= obs - 1e-12:
            count += 1
    return obs, (1 + count) / (1 + int(n_perm))


def block_length(x: np.ndarray, y: np.ndarray, *, factor: float = 10.0, min_blocks: int = 8) -> int:
    """Samples per block of :func:`block_permutation_test` for the series x, y (time-ordered, same step).

    ``factor`` times the larger integrated autocorrelation time (in samples), at least 1, at most
    what leaves ``min_blocks`` blocks in the shorter series.
    """
    tau = max(analysis.integrated_autocorrelation_time(np.asarray(x, float)),
              analysis.integrated_autocorrelation_time(np.asarray(y, float)))
    b = max(1, math.ceil(factor * tau))
    return int(max(1, min(b, min(len(x), len(y)) // min_blocks)))


def block_permutation_test(x: np.ndarray, y: np.ndarray, *, block: int | None = None, n_perm: int = 999,
                           seed: int = 0) -> dict[str, Any]:
    """Two-sample test of "x and y come from the same stationary process", respecting autocorrelation.

    x (n,), y (m,) are time-ordered series sampled at the same interval. Both are cut into blocks of
    ``block`` consecutive samples (default :func:`block_length`: several correlation times, so
    blocks are nearly independent); under the null the blocks are exchangeable, and the p-value is
    the fraction of ``n_perm`` random relabellings of the pooled blocks whose Kolmogorov-Smirnov
    statistic reaches the observed one ((1 + count) / (1 + n_perm)). A naive KS test on correlated
    samples would reject far too often. Returns ``ks``, ``p_value``, ``wasserstein`` (W1 distance
    of the samples, units of x), ``block``, ``n_blocks`` (per sample), ``n_perm``.
    """
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.size < 2 or y.size < 2 or not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError(f"x and y must be finite series of >= 2 samples, got sizes {x.size}, {y.size}")
    if block is None:
        block = block_length(x, y)
    if not (isinstance(block, (int, np.integer)) and block >= 1):
        raise ValueError(f"block must be a positive int (samples per block), got {block!r}")
    nx, ny = x.size // block, y.size // block
    if nx < 2 or ny < 2:
        raise ValueError(f"block = {block} leaves fewer than 2 blocks in a sample (sizes {x.size}, {y.size}); "
                         "use a shorter block or longer series")
    bx = x[: nx * block].reshape(nx, block)
    by = y[: ny * block].reshape(ny, block)
    obs, p_value = _permutation_test(ks_statistic, bx, by, n_perm, seed)
    return {"ks": obs, "p_value": p_value,
            "wasserstein": float(_sps().wasserstein_distance(x, y)), "block": int(block),
            "n_blocks": [int(nx), int(ny)], "n_perm": int(n_perm)}


def z_test(a: float, ea: float, b: float, eb: float, dof_a: float | None = None,
           dof_b: float | None = None) -> dict[str, Any]:
    """Z = (a - b) / sqrt(ea^2 + eb^2) of two estimates with standard errors; two-sided p-value.

    With the degrees of freedom of both error bars (``dof_a``, ``dof_b``: batches or segments - 1),
    the p-value is Welch's: Student's t with the Welch-Satterthwaite degrees of freedom (``dof``),
    which a z-test overstates when the error bars come from few batches: with 10 segments a z-test
    rejects a true equality at "5 %" in 6.6 % of the runs and at "0.5 %" (the Holm threshold of 11
    tests) in 1.2 %; with 5 merged segments in 8.6 % and 2.3 %. Without them, the normal distribution.
    """
    s = math.hypot(ea, eb)
    if not (math.isfinite(a) and math.isfinite(b)) or not (math.isfinite(s) and s > 0):
        return {"diff": a - b, "err": s, "z": None, "p_value": None}
    z = (a - b) / s
    if dof_a is None or dof_b is None:
        return {"diff": a - b, "err": s, "z": z, "p_value": float(2.0 * _sps().norm.sf(abs(z)))}
    if not (dof_a >= 1 and dof_b >= 1):
        raise ValueError(f"degrees of freedom must be >= 1, got {dof_a!r} and {dof_b!r}")
    va, vb = ea * ea, eb * eb
    dof = (va + vb) ** 2 / (va * va / dof_a + vb * vb / dof_b)
    return {"diff": a - b, "err": s, "z": z, "dof": float(dof),
            "p_value": float(2.0 * _sps().t.sf(abs(z), dof))}


def holm(pvalues: dict[str, float | None], alpha: float = ALPHA) -> dict[str, Any]:
    """Holm's step-down family-wise verdict: ``agree`` unless some hypothesis is rejected at ``alpha``.

    Returns ``agree`` (bool), ``rejected`` (names), ``n_tests``, ``alpha``.
    """
    items = sorted(((p, k) for k, p in pvalues.items() if p is not None), key=lambda t: t[0])
    m = len(items)
    rejected = []
    for i, (p, k) in enumerate(items):
        if p <= alpha / (m - i):
            rejected.append(k)
        else:
            break
    return {"agree": not rejected, "rejected": rejected, "n_tests": m, "alpha": alpha}


# --------------------------------------------------------------------------- spectra


def batch_spectra(x: np.ndarray, h: float, *, batch: int, nperseg: int) -> tuple[np.ndarray, np.ndarray]:
    """Welch spectra (cycles per time unit) of consecutive batches of ``batch`` samples of x (m,) at step h.

    Returns ``(f (k,), P (nbatch, k))``; the remainder at the end is dropped.
    """
    x = np.asarray(x, dtype=float).ravel()
    nb = x.size // batch
    if nb < 2 or nperseg > batch:
        raise ValueError(f"{x.size} samples give {nb} batches of {batch} (need >= 2, and nperseg = "
                         f"{nperseg} <= batch): record longer or use a shorter nperseg")
    xb = x[: nb * batch].reshape(nb, batch)
    from scipy.signal import welch

    f, P = welch(xb, fs=1.0 / h, window="hann", nperseg=nperseg, detrend="constant", axis=-1)
    return f, P


def _band(Pa: np.ndarray, Pb: np.ndarray, frac: float = 0.99) -> np.ndarray:
    """Indices 1..k of the frequencies below which ``frac`` of the mean power of both spectra lies."""
    tot = Pa.mean(axis=0) + Pb.mean(axis=0)
    c = np.cumsum(tot[1:]) / max(tot[1:].sum(), 1e-300)
    k = int(np.searchsorted(c, frac)) + 2
    return np.arange(1, min(k, tot.size))


def spectrum_test(Pa: np.ndarray, Pb: np.ndarray, *, n_perm: int = 999, seed: int = 0) -> dict[str, Any]:
    """Batch-permutation test of equal spectra: batch spectra Pa (na, k), Pb (nb, k) of equal-length batches.

    Statistic: the mean over the band (99 % of the power, DC excluded) of
    (mean_a - mean_b)^2 / (se_a^2 + se_b^2); p-value from random relabellings of the pooled batches
    (batches much longer than the correlation time are independent and, under the null,
    exchangeable). Also ``log_ratio``: the power-weighted mean |log10(mean_a / mean_b)| over the band.
    """
    Pa = np.asarray(Pa, float)
    Pb = np.asarray(Pb, float)
    na, nb = Pa.shape[0], Pb.shape[0]
    if na < 2 or nb < 2 or Pa.shape[1] != Pb.shape[1]:
        raise ValueError(f"need >= 2 batch spectra on the same frequencies, got {Pa.shape}, {Pb.shape}")
    band = _band(Pa, Pb)

    def stat(A: np.ndarray, B: np.ndarray) -> float:
        ma, mb = A.mean(axis=0), B.mean(axis=0)
        va = A.var(axis=0, ddof=1) / A.shape[0]
        vb = B.var(axis=0, ddof=1) / B.shape[0]
        return float(np.mean((ma - mb) ** 2 / np.maximum(va + vb, 1e-300)))

    obs, p_value = _permutation_test(stat, Pa[:, band], Pb[:, band], n_perm, seed)
    ma, mb = Pa.mean(axis=0)[band], Pb.mean(axis=0)[band]
    w = ma + mb
    lr = float(np.sum(w * np.abs(np.log10(np.maximum(ma, 1e-300) / np.maximum(mb, 1e-300)))) / np.sum(w))
    return {"statistic": obs, "p_value": p_value, "log_ratio": lr,
            "n_bins": int(band.size), "n_batches": [int(na), int(nb)], "n_perm": int(n_perm)}


# --------------------------------------------------------------------------- the parts of one model


def orbit_part(s: dict[str, Any], torque: str, mu: float, nu: float, x_hinge: np.ndarray, *,
               T: float, transient: float, h: float = 0.2) -> dict[str, Any]:
    """Sample the orbit of model ``s`` from the common point: series of W (the disks' kinetic energy), cos theta1, theta_dot1 (and residuals).

    Step DT_REDUCED, a sample every ``h`` time units after ``transient``. Returns the series, ``h``,
    ``x_final`` (the last state, where the tangent runs start) and, for the twin, ``residual``
    (rod-end gap / R) and ``F`` (closure function of the disk angles).
    """
    system = make_model(s, torque, mu, nu)
    x0 = start_state(s, system, x_hinge)
    every = round(h / DT_REDUCED)
    orb = analysis.sample_orbit(system, x0, dt=DT_REDUCED, T=T, every=every, transient=transient)
    if not orb.complete:
        raise KeyboardInterrupt
    obs = system.observe(orb.X, orb.t)
    # W is the disks' kinetic energy in every model (massive's own W adds the rods': W_total)
    out = {"h": float(h), "x_final": np.array(orb.X[-1]), "W": obs.get("W_disks", obs["W"]),
           "cos_theta1": obs["cos_theta1"], "theta_dot1": obs["theta_dot1"], "G": obs["G"]}
    if "W_disks" in obs:
        out["W_total"] = np.asarray(obs["W"], dtype=float)
    for k in ("residual", "F"):
        if k in obs:
            out[k] = np.asarray(obs[k], dtype=float)
    out["x_disk_final"] = disk_part(orb.X[-1:])[0]
    return out


def lyapunov_part(s: dict[str, Any], torque: str, mu: float, nu: float, x0: np.ndarray, *, T: float,
                  physical: bool = True, nseg: int = 10, ortho_every: int = 10,
                  tangent_transient: float = 20.0) -> dict[str, Any]:
    """Lyapunov spectrum of model ``s`` from x0 (a state on its attractor): exponents and stderr (1/time)."""
    system = make_model(s, torque, mu, nu)
    res = analysis.lyapunov_spectrum(system, np.asarray(x0, float), dt=DT_REDUCED, T=T,
                                     ortho_every=ortho_every, physical=physical, nseg=nseg,
                                     tangent_transient=tangent_transient, seed=0)
    if not res.complete:
        raise KeyboardInterrupt
    return {"exponents": res.exponents, "stderr": res.stderr, "segments": res.segments, "T": res.T,
            "physical": bool(physical)}


def angles_part(s: dict[str, Any], torque: str, mu: float, nu: float, x0: np.ndarray, *, T: float,
                physical: bool = True, every: int = 10, align: float = 40.0) -> dict[str, Any]:
    """Angles of the angle criterion along the orbit from x0: the series ``phi`` (radians, one per ``every`` steps)."""
    system = make_model(s, torque, mu, nu)
    res = analysis.hyperbolicity_angles(system, np.asarray(x0, float), dt=DT_REDUCED, T=T, every=every,
                                        forward_transient=align, backward_transient=align,
                                        physical=physical, seed=0)
    return {"phi": res.phi, "stats": res.stats, "lambda1_forward": res.lambda1_forward,
            "lambda1_adjoint": res.lambda1_adjoint, "h": DT_REDUCED * every, "physical": bool(physical)}


def blocked_estimate(x: np.ndarray, statistic=np.mean, *, counts=(32, 16, 8, 4)) -> list[float]:
    """``[value, stderr, dof]`` of ``statistic`` of the series x (m,), with a conservative batch-means error.

    The error is the largest batch-means standard error over the batch counts ``counts`` (those that
    leave >= 2 samples per batch): the blocking analysis of Flyvbjerg and Petersen, where the error
    grows with the batch length until the batches are longer than the correlations, so it does not
    depend on guessing one batch count that outlasts them (measured on the hinge model's mean angle
    over 400 time units, docs/compare.md: 10 batches give 0.84 +- 0.15 of the scatter of
    independent repeats, the blocked error 0.99 +- 0.18). ``dof``: the chosen batch count - 1.
    """
    x = np.asarray(x, dtype=float).ravel()
    errs = [(analysis.batch_means(x, n, statistic).stderr, n) for n in counts if x.size >= 2 * n]
    if not errs:
        raise ValueError(f"the series has {x.size} samples: too short for batch-means errors")
    err, n = max(errs, key=lambda e: e[0])
    return [float(statistic(x)), float(err), float(n - 1)]


def segment_estimates(segments: np.ndarray, stderr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Conservative standard errors (k,) and degrees of freedom (k,) of exponents from segments (nseg, k).

    The larger of the run's own error (``stderr``, nseg - 1 degrees of freedom) and the error from
    neighbouring segments merged in pairs (nseg/2 longer segments, nseg/2 - 1 degrees of freedom).
    """
    S = np.asarray(segments, dtype=float)
    out = np.asarray(stderr, dtype=float).copy()
    nseg = S.shape[0] if S.ndim == 2 else 0
    dof = np.full(out.shape, float(max(nseg - 1, 1)))
    if S.ndim == 2 and S.shape[0] >= 4:
        m = S.shape[0] // 2
        P = 0.5 * (S[: 2 * m : 2] + S[1 : 2 * m : 2])
        merged = P.std(axis=0, ddof=1) / math.sqrt(m)
        dof = np.where(merged > out, float(m - 1), dof)
        out = np.maximum(out, merged)
    return out, dof


def segment_error(segments: np.ndarray, stderr: np.ndarray) -> np.ndarray:
    """The errors (k,) of :func:`segment_estimates` alone."""
    return segment_estimates(segments, stderr)[0]


def summarize(orbit: dict[str, Any], lyap: dict[str, Any], ang: dict[str, Any]) -> dict[str, Any]:
    """Each statistic of one model with its error bar: ``{name: [value, stderr]}`` plus angle statistics.

    W: mean and standard deviation, phi_mean: mean angle, each with :func:`blocked_estimate` errors;
    exponents: :func:`segment_error` of the Lyapunov run's segments.
    """
    out: dict[str, Any] = {}
    out["W_mean"] = blocked_estimate(orbit["W"], np.mean)
    out["W_std"] = blocked_estimate(orbit["W"], np.std)
    err, dof = segment_estimates(lyap["segments"], lyap["stderr"])
    for i in range(min(4, len(lyap["exponents"]))):
        out[f"lambda{i + 1}"] = [float(lyap["exponents"][i]), float(err[i]), float(dof[i])]
    out["phi_mean"] = blocked_estimate(ang["phi"], np.mean)
    out["phi_min"] = float(ang["stats"]["phi_min"])
    out["phi_q01"] = float(ang["stats"]["phi_q01"])
    out["n_angles"] = int(ang["stats"]["n"])
    if "residual" in orbit:
        out["residual_max"] = float(np.max(orbit["residual"]))
    return out


def _dofs(a: list[float], b: list[float]) -> tuple[float | None, float | None]:
    """The degrees of freedom of two ``[value, stderr, dof]`` entries (None, None if either lacks one)."""
    return (a[2], b[2]) if len(a) > 2 and len(b) > 2 else (None, None)


def compare_models(a: dict[str, Any], b: dict[str, Any], *, spectrum_batch: int, nperseg: int,
                   n_perm: int = 999, seed: int = 0) -> dict[str, Any]:
    """All tests of model a against model b (each the dict of its parts: orbit, lyapunov, angles, summary).

    Scalars (:data:`SCALARS`): z-tests with the batch / segment error bars. Distributions of
    cos theta1 and of the angles phi: :func:`block_permutation_test`. Spectra of cos theta1 and
    theta_dot1: :func:`spectrum_test` on batches of ``spectrum_batch`` samples. Verdict: Holm over
    all p-values at ``ALPHA`` (``verdict.agree``), and each test's own ``agree`` at ``ALPHA``.
    """
    sa, sb = a["summary"], b["summary"]
    tests: dict[str, Any] = {}
    for k in SCALARS:
        if k in sa and k in sb:
            t = z_test(*sa[k][:2], *sb[k][:2], *_dofs(sa[k], sb[k]))
            t["agree"] = None if t["p_value"] is None else bool(t["p_value"] > ALPHA)
            tests[k] = t
    for k in DISTRIBUTIONS:
        xa = np.asarray(a["angles"]["phi"] if k == "phi" else a["orbit"][k], float)
        xb = np.asarray(b["angles"]["phi"] if k == "phi" else b["orbit"][k], float)
        thin = max(1, math.ceil(max(xa.size, xb.size) / MAX_TEST_SAMPLES))
        t = block_permutation_test(xa[::thin], xb[::thin], n_perm=n_perm, seed=seed)
        t["thin"] = thin
        t["agree"] = bool(t["p_value"] > ALPHA)
        tests[f"hist_{k}"] = t
    for k in SPECTRA:
        h = a["orbit"]["h"]
        _f, Pa = batch_spectra(a["orbit"][k], h, batch=spectrum_batch, nperseg=nperseg)
        _f, Pb = batch_spectra(b["orbit"][k], h, batch=spectrum_batch, nperseg=nperseg)
        t = spectrum_test(Pa, Pb, n_perm=n_perm, seed=seed)
        t["agree"] = bool(t["p_value"] > ALPHA)
        tests[f"spectrum_{k}"] = t
    verdict = holm({k: t["p_value"] for k, t in tests.items()})
    return {"tests": tests, "verdict": verdict}


def r_dependence(comparisons: dict[str, Any], models: dict[str, Any], *, family: str) -> dict[str, Any]:
    """Distance to the hinge model of every scalar statistic of ``family`` ("twin" or "exact") against r.

    ``comparisons`` maps ``"<label> vs hinge"`` to :func:`compare_models` results and ``models`` maps
    labels to their specification and summary. Returns ``r`` (increasing), ``distance`` {stat: (k,)},
    ``error`` {stat: (k,)}, ``agree`` (k,) (Holm verdict at each r), ``r_match``: the largest r of the
    sweep at and below which every r agrees with the hinge within the error bars (None if none),
    and ``r_match_by_test``: the same for each test alone (its own p-value above ALPHA).
    """
    rows = []
    for lab, m in models.items():
        if m["spec"]["model"] == family and set(m["spec"]) <= {"model", "r"}:
            key = f"{lab} vs hinge"
            if key in comparisons:
                rows.append((m["spec"]["r"], key))
    rows.sort()
    r = np.array([x[0] for x in rows])
    dist = {k: np.array([comparisons[key]["tests"][k]["diff"] for _r, key in rows]) for k in SCALARS
            if all(k in comparisons[key]["tests"] for _r, key in rows)}
    err = {k: np.array([comparisons[key]["tests"][k]["err"] for _r, key in rows]) for k in dist}
    agree = np.array([bool(comparisons[key]["verdict"]["agree"]) for _r, key in rows])

    def largest(ok: np.ndarray) -> float | None:
        out = None
        for i in range(len(ok)):
            if ok[: i + 1].all():
                out = float(r[i])
        return out

    names = sorted(set.intersection(*(set(comparisons[key]["tests"]) for _r, key in rows))) if rows else []
    by_test = {}
    for k in names:
        ps = [comparisons[key]["tests"][k]["p_value"] for _r, key in rows]
        by_test[k] = largest(np.array([p is None or p > ALPHA for p in ps]))
    return {"family": family, "r": r, "distance": dist, "error": err, "agree": agree,
            "r_match": largest(agree), "r_match_by_test": by_test}
