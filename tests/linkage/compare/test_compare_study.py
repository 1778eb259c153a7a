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
    assert res["comparisons"]["twin r=0.1 vs massive r=0.1"]["agree"]   # the fourth model (measured: all agree)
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



def test_the_massive_column_explains_the_twin_exact_gap_and_enters_every_pair():
    """The fourth model: massive (the twin's rods) beside twin, exact and hinge.

    From the same start the twin follows massive far more closely than either follows exact: over
    5 time units twin-massive (the engine) is below 5 % of massive-exact (the rods' inertia, which
    is then the whole twin-exact gap to 5 %). The statistics compare every model with the hinge and,
    at each r of the twin, twin-massive, massive-exact and twin-exact (the quick study runs them:
    tests marked slow, docs/compare.md).
    """
    import numpy as np

    from linkage.compare.common import label, spec
    from linkage.compare.study import PRESETS, _pairs, _specs, run_case

    res = run_case("self", 0.06, 1.5, preset="smoke", parts=("trajectory",))
    d = res["trajectory"]["distance"]
    engine, rods, gap = (d["twin r=0.1 vs massive r=0.1"], d["massive r=0.1 vs exact r=0.1"],
                         d["twin r=0.1 vs exact r=0.1"])
    late = slice(len(engine) // 2, None)
    assert np.all(engine[late] < 0.05 * rods[late])
    np.testing.assert_allclose(gap[late], rods[late], rtol=0.05)
    p = PRESETS["quick"]
    labels = [label(s) for s in _specs(p)]
    assert {"massive r=0.1", "massive r=0.05"} <= set(labels)
    pairs = _pairs(p, labels)
    for r in p.twin_r:
        tw, ms, ex = (label(spec(m, r=r)) for m in ("twin", "massive", "exact"))
        assert {(tw, ms), (ms, ex), (tw, ex), (ms, "hinge"), (tw, "hinge"), (ex, "hinge")} <= set(pairs)
    assert len(pairs) == len(set(pairs)) == (len(labels) - 1) + 3 * len(p.twin_r)
