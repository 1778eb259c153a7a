"""The stationarity check: a straight-line trend of W's batch means tells a slow decay from an attractor."""

from __future__ import annotations

import numpy as np
import pytest

from linkage.robustness import stationarity as st
from linkage.robustness.measure import Settings
from linkage.robustness.tolerances import CASES

CASE = next(c for c in CASES if c.key == "self-mu0.06")


def test_trend_of_a_line_and_of_noise():
    slope, se = st.trend(2.0 - 0.5 * np.arange(10) * 3.0, 3.0)
    assert slope == pytest.approx(-0.5) and se == pytest.approx(0.0, abs=1e-12)
    rng = np.random.default_rng(1)
    slopes = [st.trend(1.0 + 0.05 * rng.standard_normal(10), 20.0) for _ in range(2000)]
    t = np.array([s / e for s, e in slopes])
    assert abs(np.mean(t)) < 0.1 and 0.9 < np.std(t) < 1.5  # a t-statistic with 8 degrees of freedom
    assert np.mean(t < -st.DECAY_SIGMAS) < 0.02  # noise alone rarely passes the slope test


def _st(w1, w2, slope, se):
    return {"W1": w1, "W2": w2, "slope": slope, "slope_err": se}


def test_a_decay_needs_a_third_lost_and_a_significant_slope_or_rest_at_the_end():
    assert st.decaying(_st(0.03, 0.015, -1e-4, 1e-5))        # half lost, 10 sigma
    assert not st.decaying(_st(0.03, 0.026, -1e-4, 1e-5))    # 13 % lost: a stationary device's excursions
    assert not st.decaying(_st(0.03, 0.015, -1e-4, 5e-5))    # half lost but 2 sigma
    assert not st.decaying(_st(0.03, 0.045, +1e-4, 1e-5))    # growing
    assert st.decaying(_st(0.005, 0.0, -1e-5, 1e-5), rest_level=4e-4)  # at rest in the second window
    assert not st.decaying(_st(1e-5, 0.0, -1e-8, 1e-8), rest_level=4e-4)  # at rest all along: "rest"


def test_apply_overturns_only_a_decay_and_keeps_the_measured_fate():
    rec = {"fate": "hyperbolic", "W_mean": 0.02, "case": {"mu": 0.06, "nu": 1.5}}
    out = st.apply(rec, {"fate": "checked", **_st(0.03, 0.01, -1e-4, 1e-5), "decaying": False})
    assert out["fate"] == "decays" and out["measured_fate"] == "hyperbolic" and "fate" not in out["stationarity"]
    assert out["stationarity"]["decaying"]  # the verdict of today's thresholds, not the stored flag
    assert st.apply(rec, {"fate": "checked", **_st(0.03, 0.0, -1e-5, 1e-5)})["fate"] == "decays"  # rest
    assert st.apply(rec, {"fate": "checked", **_st(0.03, 0.029, -1e-6, 1e-5)})["fate"] == "hyperbolic"
    assert st.apply(rec, {"fate": "failed", "error": "boom"})["fate"] == "hyperbolic"
    assert st.apply(rec, None) is rec


def test_check_runs_only_on_chaotic_fates_and_resumes(tmp_path):
    calls = []

    def fake(key, decays):
        calls.append(key)
        return {"fate": "checked", **_st(0.03, 0.01 if decays else 0.03, -1e-4 if decays else 0.0, 1e-5)}

    recs = {"a": {"fate": "hyperbolic"}, "b": {"fate": "rest"}, "c": {"fate": "chaotic, not hyperbolic"}}
    tasks = {"a": (fake, ("a", True)), "b": (fake, ("b", True)), "c": (fake, ("c", False))}
    out = st.check(recs, tasks, {"kind": "test"}, store=tmp_path, inline=True, progress=False)
    assert calls == ["a", "c"]
    assert [out[k]["fate"] for k in "abc"] == ["decays", "rest", "chaotic, not hyperbolic"]
    st.check(recs, tasks, {"kind": "test"}, store=tmp_path, inline=True, progress=False)
    assert calls == ["a", "c"]  # read back from the store


def test_friction_at_the_peak_torque_decays_and_the_ideal_twin_does_not():
    """Friction of the law's peak torque on every axle decays; the ideal twin does not.

    Such a friction out-dissipates the motors at every speed: from the attractor the disks stop
    within ~150 time units (measured fate: hyperbolic over a 20-unit run); the ideal twin's energy
    over the same windows has no trend.
    """
    s = Settings(T=20.0, transient=150.0, settle=15.0, tangent_transient=8.0)
    cd, sd = CASE.as_dict(), s.as_dict()
    lost = st.family_task(cd, "axle_friction", 1.0, sd, 0)
    ideal = st.family_task(cd, "axle", 0.0, sd, 0)
    assert lost["decaying"] and lost["W2"] < 0.2 * lost["W1"]
    assert not ideal["decaying"] and abs(ideal["W2"] / ideal["W1"] - 1) < 0.2
