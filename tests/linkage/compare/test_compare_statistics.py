"""Two-sample tests that respect autocorrelation, z-tests, Holm, spectra, distances and tolerance times."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from linkage.compare.common import state_distance
from linkage.compare.statistics import (
    batch_spectra,
    block_permutation_test,
    holm,
    ks_statistic,
    spectrum_test,
    z_test,
)
from linkage.compare.trajectory import time_to_tolerance


def ar1(n, phi, rng, mean=0.0):
    e = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = e[0] / math.sqrt(1 - phi * phi)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    return x + mean


def test_ks_statistic_matches_scipy():
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=300), rng.normal(0.2, 1.0, size=500)
    assert ks_statistic(a, b) == pytest.approx(sps.ks_2samp(a, b).statistic, abs=1e-12)


def test_block_test_holds_its_level_on_correlated_series_where_naive_ks_does_not():
    rng = np.random.default_rng(2)
    naive = block = 0
    trials = 20
    for k in range(trials):
        a, b = ar1(2000, 0.97, rng), ar1(2000, 0.97, rng)
        naive += sps.ks_2samp(a, b).pvalue < 0.05
        block += block_permutation_test(a, b, n_perm=199, seed=k)["p_value"] < 0.05
    assert naive > trials // 2  # correlated samples: the naive test rejects a true null most times
    assert block <= 4  # about 5 % expected


def test_block_test_detects_a_shift():
    rng = np.random.default_rng(3)
    a, b = ar1(4000, 0.9, rng), ar1(4000, 0.9, rng, mean=1.5)
    r = block_permutation_test(a, b, n_perm=199)
    assert r["p_value"] < 0.01 and r["wasserstein"] == pytest.approx(1.5, abs=0.5)


def test_z_test_and_holm():
    t = z_test(1.0, 0.3, 0.0, 0.4)
    assert t["z"] == pytest.approx(2.0) and t["p_value"] == pytest.approx(2 * sps.norm.sf(2.0))
    assert z_test(1.0, 0.0, 1.0, 0.0)["z"] is None
    assert holm({"a": 0.01, "b": 0.04})["rejected"] == ["a", "b"]
    assert holm({"a": 0.03, "b": 0.04})["agree"]
    assert holm({"a": 0.001, "b": 0.5, "c": None}) == {"agree": False, "rejected": ["a"], "n_tests": 2,
                                                       "alpha": 0.05}


def test_spectrum_test_same_and_different_processes():
    rng = np.random.default_rng(4)
    x, y, z = ar1(8000, 0.8, rng), ar1(8000, 0.8, rng), ar1(8000, 0.3, rng)
    _f, Px = batch_spectra(x, 0.2, batch=500, nperseg=128)
    _f, Py = batch_spectra(y, 0.2, batch=500, nperseg=128)
    _f, Pz = batch_spectra(z, 0.2, batch=500, nperseg=128)
    assert spectrum_test(Px, Py, n_perm=199)["p_value"] > 0.05
    assert spectrum_test(Px, Pz, n_perm=199)["p_value"] < 0.01


def test_time_to_tolerance_and_distance():
    t = np.linspace(0.0, 20.0, 41)
    d = 1e-6 * np.exp(t)
    assert time_to_tolerance(t, d, 1e-3) == pytest.approx(math.log(1e3), abs=1e-9)
    assert time_to_tolerance(t, d, 1e-7) == 0.0
    assert time_to_tolerance(t, d, 1e9) is None
    A = np.array([[2 * math.pi, 0.0, -math.pi, 0.1, 0.0, 0.0]])
    B = np.array([[0.0, 2 * math.pi, math.pi, 0.0, 0.0, 0.0]])
    assert state_distance(A, B)[0] == pytest.approx(0.1, abs=1e-12)


def test_r_match_is_the_largest_r_below_which_everything_agrees():
    from linkage.compare.statistics import r_dependence

    models = {"hinge": {"spec": {"model": "hinge"}}}
    comps = {}
    # r = 0.2 differs in W_std only, r = 0.1 and 0.05 agree everywhere, r = 0.025 differs in lambda1
    for r, p_w, p_l in ((0.2, 0.001, 0.5), (0.1, 0.4, 0.6), (0.05, 0.7, 0.3), (0.025, 0.5, 0.001)):
        lab = f"exact r={r:g}"
        models[lab] = {"spec": {"model": "exact", "r": r}}
        tests = {"W_std": {"p_value": p_w, "diff": 1.0, "err": 1.0},
                 "lambda1": {"p_value": p_l, "diff": 0.1, "err": 0.1}}
        comps[f"{lab} vs hinge"] = {"tests": tests, "verdict": holm({k: t["p_value"] for k, t in tests.items()})}
    d = r_dependence(comps, models, family="exact")
    np.testing.assert_array_equal(d["r"], [0.025, 0.05, 0.1, 0.2])
    assert d["r_match"] is None  # the smallest r already differs
    assert d["r_match_by_test"] == {"W_std": 0.1, "lambda1": None}
    assert list(d["agree"]) == [False, True, True, False]


def test_blocked_error_is_not_smaller_than_the_true_error_of_a_correlated_mean():
    from linkage.compare.statistics import blocked_estimate, segment_error

    phi, n = 0.95, 20000
    true = math.sqrt(1.0 / (1 - phi * phi) * (1 + phi) / (1 - phi) / n)  # AR(1): var of the mean
    ratios = [blocked_estimate(ar1(n, phi, np.random.default_rng(s)))[1] / true for s in range(6)]
    assert 0.8 < np.median(ratios) < 1.6 and min(ratios) > 0.6
    seg = np.array([[1.0], [1.2], [0.8], [1.1], [0.9], [1.0]])
    assert segment_error(seg, np.array([0.01]))[0] > 0.01


def test_welch_t_holds_its_level_with_few_segments_where_the_z_test_does_not():
    rng = np.random.default_rng(11)
    n, runs = 10, 4000
    pz, pt = [], []
    for _ in range(runs):
        a, b = rng.standard_normal(n), 3.0 * rng.standard_normal(n)   # equal means, unequal spreads
        ea, eb = a.std(ddof=1) / math.sqrt(n), b.std(ddof=1) / math.sqrt(n)
        pz.append(z_test(a.mean(), ea, b.mean(), eb)["p_value"])
        pt.append(z_test(a.mean(), ea, b.mean(), eb, n - 1, n - 1)["p_value"])
    pz, pt = np.array(pz), np.array(pt)
    assert 0.035 < np.mean(pt < 0.05) < 0.065          # Welch: its nominal level
    assert np.mean(pz < 0.05) > 0.065                  # z: too many false rejections
    assert np.mean(pz < 0.005) > 2 * np.mean(pt < 0.005)
    t = z_test(1.0, 0.3, 0.0, 0.4, 9, 9)
    assert t["dof"] == pytest.approx((0.09 + 0.16) ** 2 / (0.09 ** 2 / 9 + 0.16 ** 2 / 9))
    assert t["p_value"] == pytest.approx(2 * sps.t.sf(2.0, t["dof"]))
    with pytest.raises(ValueError, match="degrees of freedom"):
        z_test(1.0, 0.3, 0.0, 0.4, 0, 9)


def test_estimates_carry_their_degrees_of_freedom():
    from linkage.compare.statistics import blocked_estimate, segment_estimates

    v, e, dof = blocked_estimate(np.random.default_rng(1).standard_normal(4000))
    assert abs(v) < 0.1
    assert dof in (31.0, 15.0, 7.0, 3.0) and e > 0
    steady = np.array([[1.0], [1.01], [0.99], [1.0], [1.01], [0.99], [1.0], [1.01]])
    err, d = segment_estimates(steady, np.array([0.5]))            # own error larger: nseg - 1
    assert err[0] == 0.5 and d[0] == 7.0
    err, d = segment_estimates(steady, np.array([1e-6]))           # merged pairs larger: nseg/2 - 1
    assert err[0] > 1e-6 and d[0] == 3.0


def test_massive_orbits_observe_the_disks_energy_like_the_other_models():
    """W of every model is the disks' kinetic energy: massive's total (rods included) is kept apart."""
    from linkage.compare.common import attractor_point, make_model, spec, start_state
    from linkage.compare.statistics import orbit_part

    x_h = attractor_point("energy", 0.12, 1.5, seed=0, transient=50.0)
    s = spec("massive", r=0.2)
    out = orbit_part(s, "energy", 0.12, 1.5, x_h, T=4.0, transient=0.0, h=0.2)
    system = make_model(s, "energy", 0.12, 1.5)
    x0 = start_state(s, system, x_h)
    obs = system.observe(x0[None, :])
    assert out["W"][0] == pytest.approx(obs["W_disks"][0], rel=1e-12)
    # the rods carry kinetic energy too, O(m r^2): total above the disks' share, by less than 1 %
    assert np.all(out["W_total"] > out["W"]) and np.all(out["W_total"] < 1.01 * out["W"])
