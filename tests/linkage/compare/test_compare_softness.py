"""The softness sweep's settings and its verdict logic (the sweep itself runs in the slow study)."""

from __future__ import annotations

import numpy as np
import pytest

from linkage.compare.softness import PHI_HYPERBOLIC, soft_spec, softness_answer, timestep_for


def test_timestep_divides_the_sample_step_and_resolves_tau():
    for tau in (0.002, 0.01, 0.03, 0.1, 1.0, 30.0):
        ts = timestep_for(tau)
        assert ts <= max(tau / 2.0, 1e-3) + 1e-15
        assert abs(round(0.02 / ts) * ts - 0.02) < 1e-12
    assert timestep_for(0.002) == 1e-3 and timestep_for(0.01) == 5e-3 and timestep_for(1.0) == 1e-2
    s = soft_spec(10.0, 0.1)
    assert s["solref"] == [10.0, 0.1] and s["full_state"] and s["model"] == "twin"


def _pt(tau, zeta, phi_min, lam1=0.14):
    return {"spec": {"solref": [tau, zeta]}, "angle_stats": {"phi_min": phi_min, "phi_q01": phi_min + 0.01},
            "exponents": np.array([lam1, 0.0, -0.1, -0.15, -1.0 / tau]), "residual_G_rms": tau ** 2}


def test_answer_breaks_only_when_a_softer_point_loses_the_angle():
    pot = _pt(1.0, 1.0, 0.01)
    pot["residual_G_rms"] = 0.3
    keep = softness_answer([_pt(0.01, 1.0, 0.15), _pt(1.0, 1.0, 0.12), _pt(10.0, 0.1, 0.2)], pot)
    assert not keep["breaks"] and keep["tau_break"] is None and not keep["potential_hyperbolic"]
    assert keep["damped"]["tau"] == [0.01, 1.0] and keep["spring"]["tau"] == [10.0]
    lose = softness_answer([_pt(3.0, 1.0, PHI_HYPERBOLIC / 2), _pt(0.01, 1.0, 0.15), _pt(1.0, 1.0, 0.12)], pot)
    assert lose["breaks"] and lose["tau_break"] == pytest.approx(3.0)
    assert lose["damped"]["closure_exponent"] == pytest.approx([-100.0, -1.0, -1.0 / 3.0])
    failed = softness_answer([_pt(0.01, 1.0, 0.15), {"spec": {"solref": [5.0, 1.0]}, "failed": "apart"}], pot)
    assert failed["failed"] == [[5.0, 1.0]] and failed["damped"]["tau"] == [0.01]


def test_verdict_line_names_the_stiffest_and_softest_points_and_an_interior_minimum():
    from linkage.compare.study import verdicts

    pot = _pt(1.0, 1.0, 0.18)
    pot["residual_G_rms"] = 0.03
    keep = verdicts({"softness": {"answer": softness_answer(
        [_pt(0.01, 1.0, 0.133, 0.139), _pt(1.0, 1.0, 0.140), _pt(3.0, 1.0, 0.15, 0.134)], pot)}})["softness"]
    assert keep.startswith(f"no angle below {PHI_HYPERBOLIC:g} rad up to tau = 3")
    assert "0.133 rad at tau = 0.01 -> 0.150 rad at tau = 3" in keep and "lowest" not in keep
    assert "leading exponent 0.139 -> 0.134" in keep and "potential model at this mu: hyperbolic" in keep
    dip = verdicts({"softness": {"answer": softness_answer(
        [_pt(0.01, 1.0, 0.133), _pt(1.0, 1.0, 0.1), _pt(3.0, 1.0, 0.15)], pot)}})["softness"]
    assert "(lowest 0.100 rad at tau = 1)" in dip
    lose = verdicts({"softness": {"answer": softness_answer(
        [_pt(0.01, 1.0, 0.15), _pt(10.0, 1.0, 0.008)], pot)}})["softness"]
    assert lose.startswith("hyperbolicity breaks as the closure softens") and "tau = 10" in lose


def _cal(tau, phi_min, lam1=0.14):
    p = _pt(tau, 1.0, phi_min, lam1)
    p["spec"]["regularizer"] = "calibrated"
    p["slow_mode"] = {"impedance": 0.9999}
    return p


def test_calibrated_series_is_kept_apart_and_answered_on_its_own():
    from linkage.compare.softness import series_of, soft_spec
    from linkage.compare.study import verdicts

    assert "regularizer" not in soft_spec(1.0) and soft_spec(1.0, 1.0, "calibrated")["regularizer"] == "calibrated"
    assert [series_of(soft_spec(1.0)), series_of(soft_spec(1.0, 0.5)),
            series_of(soft_spec(1.0, 1.0, "calibrated"))] == ["damped", "spring", "calibrated"]
    pot = _pt(1.0, 1.0, 0.004)
    pot["residual_G_rms"] = 0.3
    mj = [_pt(0.01, 1.0, 0.3), _pt(3.0, 1.0, 0.002)]
    for p in mj:
        p["slow_mode"] = {"impedance": 0.7}
    a = softness_answer([*mj, _cal(3.0, 0.17), _cal(10.0, 0.1)], pot)
    assert a["breaks"] and a["tau_break"] == 3.0 and not a["breaks_calibrated"]
    assert a["damped"]["tau"] == [0.01, 3.0] and a["calibrated"]["tau"] == [3.0, 10.0]
    v = verdicts({"softness": {"answer": a}})
    assert v["softness"].startswith("hyperbolicity breaks")
    assert v["softness_calibrated"].startswith("with the calibrated regulariser hyperbolicity survives up to tau = 10")
    assert "impedance 0.70" in v["softness_calibrated"]
    b = softness_answer([*mj, _cal(1.0, 0.2), _cal(10.0, 0.01)], pot)
    assert b["breaks_calibrated"] and b["tau_break_calibrated"] == 10.0
    assert "at tau = 10" in verdicts({"softness": {"answer": b}})["softness_calibrated"]
