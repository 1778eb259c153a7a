"""The Monte Carlo over tolerances: the draws, the mapping through (26), the fates."""

from __future__ import annotations

import pytest
from spice_helpers import requires_ngspice

from linkage.electronic.elements import element_values
from linkage.electronic.montecarlo import RC_ELEMENTS, classify, monte_carlo, sample_circuits


def test_the_draws_are_within_the_tolerances_and_deterministic():
    a = sample_circuits(20, tol_rc=0.01, is_spread=0.05, temp_range=(20.0, 35.0), seed=3)
    assert a == sample_circuits(20, tol_rc=0.01, is_spread=0.05, temp_range=(20.0, 35.0), seed=3)
    base = element_values()
    for o in a:
        assert all(abs(o[k] / base[k] - 1) <= 0.01 for k in RC_ELEMENTS)
        assert all(abs(o[f"IS{k}"] / base[f"IS{k}"] - 1) <= 0.05 for k in (1, 2, 3))
        assert 20.0 <= o["TEMP"] <= 35.0


def test_a_circuit_with_every_mu_negative_decays_without_a_run(start):
    r = classify({"R1": 2600.0, "R4": 2600.0, "R7": 2600.0}, start)
    assert max(r["mu_k"]) < 0 and r["fate"] == "decays" and r["simulated"] is False


@requires_ngspice
def test_the_nominal_circuit_is_chaotic_near_the_surface(start):
    r = classify({}, start, T=150.0)
    assert r["fate"] == "chaotic, near the surface", r
    assert r["rate"] == pytest.approx(0.14, abs=0.07) and r["G_rms"] < 0.2


@requires_ngspice
@pytest.mark.slow
def test_a_small_monte_carlo_sums_up():
    r = monte_carlo(n=6, tol_rc=0.01, T=150.0)
    assert sum(r["summary"]["fractions"].values()) == pytest.approx(1.0)
    assert len(r["circuits"]) == 6


def test_the_wilson_interval():
    """Against the closed form at k = 0 (upper end z^2 / (n + z^2)) and its symmetry k <-> n - k."""
    from linkage.electronic.montecarlo import wilson_interval

    z = 1.959964
    assert wilson_interval(0, 40) == pytest.approx((0.0, z * z / (40 + z * z)))
    lo, hi = wilson_interval(22, 40)
    assert lo < 22 / 40 < hi and (1 - hi, 1 - lo) == pytest.approx(wilson_interval(18, 40))
    with pytest.raises(ValueError, match="k <= n"):
        wilson_interval(41, 40)


def test_trimming_puts_every_mu_at_30s_and_keeps_the_rest():
    from linkage.electronic.elements import equation_parameters

    mu30 = equation_parameters(element_values())["mu"]
    drawn = sample_circuits(5, tol_rc=0.05, is_spread=0.05, temp_range=(20.0, 35.0), seed=2)
    trimmed = sample_circuits(5, tol_rc=0.05, is_spread=0.05, temp_range=(20.0, 35.0), seed=2, trim=True)
    for a, b in zip(drawn, trimmed):
        ea, eb = equation_parameters(element_values(**a)), equation_parameters(element_values(**b))
        assert eb["mu_k"] == pytest.approx([mu30] * 3, abs=1e-9)
        assert eb["nu_k"] == pytest.approx(ea["nu_k"], rel=1e-12) and eb["gamma"] == ea["gamma"]
        assert {k for k in a if a[k] != b[k]} <= {"R1", "R4", "R7"}


def test_the_sensitivities_name_the_nic_and_the_diodes():
    """dmu/dln R1 = -dmu/dln R2 = -0.8 g R (= -31.6 at g R = 39.5), the diodes' IS -0.8 alpha R; TEMP -2.74/K."""
    from linkage.electronic.montecarlo import sensitivities

    s = sensitivities()
    assert s["R1"] == pytest.approx(-s["R2"], rel=1e-6) and s["R1"] == pytest.approx(-31.6, abs=0.1)
    assert s["IS1"] == pytest.approx(-30.7, abs=0.1) and s["TEMP"] == pytest.approx(-2.74, abs=0.05)
    assert max(abs(v) for k, v in s.items() if k not in ("R1", "R2", "R3", "IS1", "N1", "TEMP")) < 1.0


def test_bad_spreads_are_named():
    for kw, name in (({"tol_rc": -0.1}, "tol_rc"), ({"is_spread": 2.0}, "is_spread"),
                     ({"temp_range": (40.0, 20.0)}, "temp_range")):
        with pytest.raises(ValueError, match=name):
            sample_circuits(3, **kw)
    with pytest.raises(ValueError, match="n"):
        sample_circuits(0)
