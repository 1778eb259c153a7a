"""The report's own measures: coverage, spectral lines, eq. (17), regime changes, spectrum signatures, angle verdicts."""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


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


def logistic_W(t: np.ndarray, W0: float, mu: float, nu: float) -> np.ndarray:
    """Solution of eq. (17), dW/dt = 2 (mu - 2 nu W) W, from W(0) = W0."""
    Ws = mu / (2 * nu)
    return Ws / (1.0 + (Ws / W0 - 1.0) * np.exp(-2.0 * mu * (t - t[0])))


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


def quantile_error(phi: np.ndarray, q: float, blocks: int = 20, n_boot: int = 400,
                   seed: int = 0) -> tuple[float, float]:
    """The ``q`` quantile of the series ``phi`` (m,) and its standard error by a block bootstrap.

    The series is cut into ``blocks`` contiguous blocks (consecutive angles along a trajectory are
    correlated; blocks much longer than the correlation time are nearly independent) and the blocks
    are resampled with replacement ``n_boot`` times with a fixed ``seed``; the error is the standard
    deviation of the resampled quantiles. NaN error for fewer than ``2 blocks`` samples.
    """
    x = np.asarray(phi, dtype=float).ravel()
    if x.size == 0 or not 0.0 <= q <= 1.0:
        raise ValueError(f"quantile_error needs a non-empty series and 0 <= q <= 1, got {x.size} "
                         f"samples and q = {q!r}")
    est = float(np.quantile(x, q))
    if x.size < 2 * blocks:
        return est, float("nan")
    parts = np.array_split(x, blocks)
    rng = np.random.default_rng(seed)
    reps = np.empty(n_boot)
    for i in range(n_boot):
        pick = rng.integers(0, blocks, blocks)
        reps[i] = np.quantile(np.concatenate([parts[j] for j in pick]), q)
    return est, float(np.std(reps, ddof=1))
