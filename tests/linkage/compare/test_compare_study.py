"""The whole comparison at the quick preset (slow): orders, agreement of twin and exact, softness answer, files."""

from __future__ import annotations

import pytest


@pytest.mark.slow
def test_quick_study_self_law(tmp_path):
    from linkage.compare import run_comparison

    res = run_comparison("self", 0.06, 1.5, tmp_path, quick=True)
    for name, o in res["verdicts"]["orders"].items():
        assert o["ok"], (name, o)
    assert res["comparisons"]["twin r=0.1 vs exact r=0.1"]["agree"]
    m = res["models"]
    # the twin tracks the exact model at its r far better than the error bars of the statistics
    assert abs(m["twin r=0.1"]["lambda1"]["value"] - m["exact r=0.1"]["lambda1"]["value"]) < \
        3 * m["exact r=0.1"]["lambda1"]["err"]
    assert m["twin r=0.1"]["lambda1"]["value"] > 0.05
    sf = res["softness"]
    assert len(sf["points"]) >= 3 and "breaks" in sf["answer"]
    assert all(p["residual_G_rms"] > 0 for p in sf["points"])
    # the closure residual of the critically damped series grows with the time constant (as tau^2)
    d = sf["answer"]["damped"]
    assert d["residual_G_rms"] == sorted(d["residual_G_rms"])
    # and its closure modes decay at a rate of order 1 / tau
    for tau, lam in zip(d["tau"], d["closure_exponent"]):
        assert -3.0 / tau < lam < -0.2 / tau
    assert (tmp_path / "summary.md").is_file()
    assert len(res["figures"]) == 6
    # MuJoCo's regulariser: the slowest closure mode decays at d_eff / tau (d_eff its impedance) ...
    for tau, lam, imp in zip(d["tau"], d["closure_exponent"], d["impedance"]):
        assert 0.3 < imp < 0.9 and lam == pytest.approx(-imp / tau, rel=0.35)
    # ... and the calibrated regulariser holds the loops closed at any tau (no leak into that mode)
    c = sf["answer"]["calibrated"]
    assert c["tau"] == [1.0, 3.0] and all(i > 0.9999 * 0.99999 for i in c["impedance"])
    for tau, res_c in zip(c["tau"], c["residual_G_rms"]):
        res_d = d["residual_G_rms"][d["tau"].index(tau)]
        assert res_c < 1e-2 * res_d
