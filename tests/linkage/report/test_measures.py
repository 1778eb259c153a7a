"""The report's own measures have the properties they claim (coverage, power share, eq. (17), transitions)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from linkage.report.measures import (
    angle_verdict,
    band_omega,
    classify,
    coverage,
    cycle_onset,
    is_uniform_rotation,
    logistic_W,
    peak_prominence_db,
    transition_mu,
)


def test_coverage_of_a_dense_sample_of_the_surface_is_one_and_of_a_point_is_small():
    rng = np.random.default_rng(1)
    th = rng.uniform(0, 2 * math.pi, size=(200_000, 3))
    assert coverage(th) == 1.0
    assert coverage(np.full((100, 3), 1.0)) < 0.01


def test_peak_prominence_separates_a_line_from_a_continuous_spectrum():
    from scipy.signal import lfilter, welch

    rng = np.random.default_rng(2)
    t = np.arange(2**16) * 0.1
    noise = rng.normal(size=t.size)
    red = lfilter([1.0], [1.0, -0.95], noise)            # AR(1): a steep, smooth continuous spectrum
    _f, P_red = welch(red, fs=10.0, nperseg=2048)
    _f, P_line = welch(red + 3.0 * np.sin(2.1 * t), fs=10.0, nperseg=2048)
    assert peak_prominence_db(P_red) < 6.0
    assert peak_prominence_db(P_line) > 15.0
    assert math.isnan(peak_prominence_db(np.zeros(100)))


def test_band_omega_of_a_step_spectrum():
    om = np.linspace(0, 10, 1001)
    P = np.where(om < 2.0, 1.0, 0.0)
    assert abs(band_omega(om, P) - 2.0) < 0.05


def test_uniform_rotation_and_cycle_onset():
    t = np.linspace(0, 50, 501)[:, None]
    w = math.sqrt(0.75 / 1.5)
    th = w * t - 2 * math.pi * np.arange(3) / 3
    X = np.hstack([th, np.full((501, 3), w)])
    W = 0.5 * (X[:, 3:] ** 2).sum(axis=1)
    assert abs(W[0] - 3 * 0.75 / (2 * 1.5)) < 1e-12      # W = 3 mu / (2 nu) on the uniform rotation
    assert np.allclose(np.cos(th).sum(axis=1), 0.0)       # and it lies on the Schwarz surface
    assert is_uniform_rotation(X, W)
    Y = X.copy()
    Y[:, 3] *= 1 + 0.1 * np.sin(t[:, 0])
    assert not is_uniform_rotation(Y, 0.5 * (Y[:, 3:] ** 2).sum(axis=1))
    mu = [0.4, 0.5, 0.6, 0.7]
    assert cycle_onset(mu, [0.3, 0.4, 0.6, 0.7], [0.1, 0.1, 0.0, 1e-6]) == 0.6
    assert cycle_onset(mu, [0.3, 0.4, 0.6, 0.7], [0.1, 0.0, 0.1, 0.0]) == 0.7
    assert cycle_onset(mu, [0.3, 0.4, 0.6, 0.7], [0.1, 0.1, 0.1, 0.1]) is None


def test_logistic_solves_eq17():
    mu, nu, W0 = 0.12, 1.5, 5e-5
    t = np.linspace(0.0, 200.0, 20001)
    W = logistic_W(t, W0, mu, nu)
    dW = np.gradient(W, t)
    assert W[0] == W0
    assert np.allclose(dW, 2 * (mu - 2 * nu * W) * W, atol=1e-7)
    assert abs(W[-1] - mu / (2 * nu)) < 1e-9


def test_transition_mu():
    mu = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    assert transition_mu(mu, np.array([0.2, 0.3, 0.2, 0.001, -0.002]), 0.015) == 0.4
    # chaos to the end of the grid, or never chaotic: no transition
    assert transition_mu(mu, np.full(5, 0.2), 0.015) is None
    assert transition_mu(mu, np.zeros(5), 0.015) is None
    # a window inside the chaotic range is not the end of chaos
    assert transition_mu(mu, np.array([0.2, 0.0, 0.2, 0.0, 0.0]), 0.015) == 0.4


def test_classify_counts_signs_with_a_tolerance():
    assert classify(np.array([0.3, 0.01, -0.004, -0.5]), np.zeros(4)) == (1, 2, 1)
    assert classify(np.array([0.3, 0.05, -0.5]), np.array([0.0, 0.02, 0.0])) == (1, 1, 1)
    assert classify(np.array([-0.1, -0.2]), np.zeros(2)) == (0, 0, 2)


def test_angle_verdict():
    assert angle_verdict(10.0, 12.0) == "separated from zero"
    assert angle_verdict(0.1, 0.5) == "reaches zero"
    assert angle_verdict(3.0, 4.0) == "close to zero"


def test_quantile_error_matches_the_spread_of_independent_samples():
    """Block bootstrap on iid uniforms: the error of the 1 % quantile is the sampling spread.

    Analytic ground truth: for n iid U(0, 1) samples the q quantile has standard deviation
    sqrt(q (1 - q) / n) (0.00157 at q = 0.01, n = 4000); the bootstrap estimate of one series is
    itself noisy, so the mean over 20 series must lie within 25 % of it.
    """
    import numpy as np

    from linkage.report.measures import quantile_error

    rng = np.random.default_rng(3)
    n, q = 4000, 0.01
    errs = [quantile_error(rng.uniform(0, 1, n), q)[1] for _ in range(20)]
    exact = (q * (1 - q) / n) ** 0.5
    assert abs(np.mean(errs) / exact - 1) < 0.25
    est, err = quantile_error(np.linspace(0, 1, 10), 0.5)
    assert est == 0.5 and np.isnan(err)  # too short for 20 blocks
    with pytest.raises(ValueError, match="non-empty"):
        quantile_error(np.array([]), 0.1)


def test_quantile_error_grows_with_correlation():
    """A series repeated in runs of 50 (strongly correlated) has a larger error than the iid one."""
    import numpy as np

    from linkage.report.measures import quantile_error

    rng = np.random.default_rng(4)
    iid = rng.uniform(0, 1, 4000)
    runs = np.repeat(rng.uniform(0, 1, 80), 50)
    assert quantile_error(runs, 0.05)[1] > 2 * quantile_error(iid, 0.05)[1]
