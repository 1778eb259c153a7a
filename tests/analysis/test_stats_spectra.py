"""Batch-means error bars, autocorrelation time, energy statistics and Welch power spectra."""

import math

import numpy as np
import pytest
import testsystems as ts

from analysis import (
    batch_means,
    energy_statistics,
    integrated_autocorrelation_time,
    power_spectrum,
    series_statistics,
    welch_spectrum,
)


def ar1(rho, n, seed):
    rng = np.random.default_rng(seed)
    e = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = e[0] / math.sqrt(1 - rho * rho)
    for i in range(1, n):
        x[i] = rho * x[i - 1] + e[i]
    return x


def test_batch_means_error_matches_the_ar1_variance_of_the_mean():
    rho, n = 0.9, 200_000
    x = ar1(rho, n, 1)
    est = batch_means(x, 20)
    exact = math.sqrt(1.0 / (n * (1 - rho) ** 2))  # var of the mean of AR(1), unit innovations
    assert est.stderr == pytest.approx(exact, rel=0.35)
    assert abs(est.value) < 4 * exact
    value, err = est
    assert (value, err) == (est.value, est.stderr)
    # ignoring correlations would understate the error by a factor sqrt((1+rho)/(1-rho)) ~ 4.4
    naive = x.std() / math.sqrt(n)
    assert est.stderr > 3 * naive


def test_integrated_autocorrelation_time_of_ar1():
    rho = 0.9
    tau = integrated_autocorrelation_time(ar1(rho, 200_000, 2), dt=0.5)
    assert tau == pytest.approx(0.5 * (1 + rho) / (2 * (1 - rho)), rel=0.15)


def test_series_statistics_and_bad_input():
    x = ar1(0.5, 20_000, 3)
    st = series_statistics(x, 10)
    assert st["std"] == pytest.approx(1 / math.sqrt(1 - 0.25), rel=0.05)
    assert 0 < st["mean_err"] < 0.05 and 0 < st["std_err"] < 0.05
    with pytest.raises(ValueError, match="nbatch"):
        batch_means(x, 1)
    with pytest.raises(ValueError, match="fewer than nbatch"):
        batch_means(x[:5], 10)
    with pytest.raises(ValueError, match="non-finite"):
        batch_means(np.array([1.0, np.nan, 2.0, 3.0]), 2)


def test_energy_statistics_on_a_limit_cycle():
    s = ts.stuart_landau(1.0, 2.0, 0.5)
    st = energy_statistics(s, dt=0.01, T=200.0, every=5, nbatch=10)
    assert st["W_mean"] == pytest.approx(0.5, abs=1e-7)  # |z|^2 / 2 on the cycle |z| = 1 (RK4 dt^4)
    assert st["W_std"] < 1e-9 and st["W_mean_err"] < 1e-9
    assert st["n"] == 4001
    with pytest.raises(ValueError, match="observable 'E'"):
        energy_statistics(s, dt=0.01, T=10.0, key="E")


def test_welch_peak_at_the_oscillation_frequency_and_parseval():
    w = 2.0
    A = np.array([[0.0, -w], [w, 0.0]])
    s = ts.linear_flow(A, x0=np.array([1.0, 0.0]))
    ps = power_spectrum(s, "x0", dt=0.01, T=400.0, every=5, nperseg=4000)
    df = ps.f[1] - ps.f[0]
    assert ps.peak == pytest.approx(w / (2 * math.pi), abs=df)
    assert ps.omega[np.argmax(ps.P)] == pytest.approx(w, abs=2 * math.pi * df)
    x = np.cos(w * 0.05 * np.arange(8000))
    sp = welch_spectrum(x, 0.05, nperseg=2000)
    assert np.sum(sp.P) * (sp.f[1] - sp.f[0]) == pytest.approx(x.var(), rel=0.05)
    with pytest.raises(ValueError, match="observable"):
        power_spectrum(s, "cos_theta1", dt=0.01, T=10.0)
    with pytest.raises(ValueError, match="nperseg"):
        welch_spectrum(x, 0.05, nperseg=10**6)
