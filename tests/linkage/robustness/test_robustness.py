"""The robustness study: draws, Wilson intervals, fates, zero imperfection is the ideal twin, resuming, the command line."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from linkage.catalog import TOLERANCE_DEFAULTS, TOLERANCES
from linkage.robustness import montecarlo as mcm
from linkage.robustness.measure import PHI_HYPERBOLIC, Settings, fate, measure
from linkage.robustness.oneatatime import family_device, where_lost
from linkage.robustness.runner import DeviceStore, run_devices
from linkage.robustness.tolerances import CASES, FAMILIES, Case, Tolerances, family_imperfections

#: A device run short enough for the default suite (its numbers mean nothing physically).
TINY = Settings(T=1.0, transient=1.0, settle=0.5, tangent_transient=0.3, angle_align=0.3, blocks=2)
CASE = CASES[0]


def test_wilson_interval_against_the_closed_form_and_scipy():
    lo, hi = mcm.wilson(0, 10)
    assert lo == 0.0
    assert hi == pytest.approx(mcm.Z95 ** 2 / (10 + mcm.Z95 ** 2), rel=1e-12)  # k = 0: z^2 / (n + z^2)
    stats = pytest.importorskip("scipy.stats")
    for k, n in ((3, 10), (19, 20), (50, 100)):
        ci = stats.binomtest(k, n).proportion_ci(method="wilson")
        assert mcm.wilson(k, n) == pytest.approx((ci.low, ci.high), abs=1e-9)


def test_draws_are_deterministic_bounded_and_zero_at_zero_tolerance():
    tol = Tolerances()
    a = tol.draw(CASE, mcm.device_seeds(7, 3)[0])
    b = tol.draw(CASE, mcm.device_seeds(7, 3)[0])
    c = tol.draw(CASE, mcm.device_seeds(7, 4)[0])
    assert a == b and a != c
    assert mcm.device_seeds(7, 3)[1] == mcm.device_seeds(7, 3)[1] != mcm.device_seeds(7, 4)[1]
    assert max(map(abs, a.axle_dx + a.axle_dy)) <= tol.axle
    assert max(map(abs, a.rod_length_dev)) <= tol.rod_length
    assert 0 <= min(a.axle_friction) and max(a.axle_friction + a.pin_friction) <= tol.friction * CASE.peak_torque
    assert max(a.axle_damping) <= tol.damping * CASE.mu
    assert tol.scaled(0.0).draw(CASE, np.random.default_rng(0)).is_ideal
    assert set(Tolerances().as_dict()) == set(TOLERANCES) and Tolerances().as_dict() == TOLERANCE_DEFAULTS


def test_bad_tolerances_and_cases_are_refused():
    with pytest.raises(ValueError, match="tolerance friction"):
        Tolerances(friction=-0.1)
    with pytest.raises(ValueError, match="must be < 1"):
        Tolerances(rod_mass=1.0)
    with pytest.raises(ValueError, match="driving torque law"):
        Case("none", 0.1)
    with pytest.raises(ValueError, match="unknown imperfection family"):
        family_imperfections("bearing", 0.1, CASE)
    with pytest.raises(ValueError, match="samples"):
        mcm.monte_carlo(CASE, samples=0, settings=TINY, inline=True)


def test_family_levels_scale_their_unit():
    imp = family_imperfections("axle_friction", 0.5, CASE)
    assert imp.axle_friction == pytest.approx((0.5 * CASE.peak_torque,) * 3)
    assert family_imperfections("axle_damping", 0.5, CASE).axle_damping == pytest.approx((0.5 * CASE.mu,) * 3)
    assert family_imperfections("rod_length", 0.01, CASE).rod_length_dev == (0.01, -0.01, 0.0)
    for fam in FAMILIES:
        assert family_imperfections(fam, 0.0, CASE).is_ideal


def test_fates_of_synthetic_records():
    base = {"W_mean": 0.03, "lyapunov": [0.15, 0.0, -0.1, -0.12], "lyapunov_err": [0.01] * 4,
            "phi_q001": 2 * PHI_HYPERBOLIC}
    assert fate(base, CASE) == "hyperbolic"
    assert fate({**base, "phi_q001": 0.5 * PHI_HYPERBOLIC}, CASE) == "chaotic, not hyperbolic"
    assert fate({**base, "lyapunov": [0.015, 0, -0.1, -0.12]}, CASE) == "regular"  # below 2 err
    assert fate({**base, "W_mean": 1e-6}, CASE) == "rest"
    assert fate({"error": "x"}, CASE) == "failed"
    rows = [{"level": 0.1, "fate": "hyperbolic"}, {"level": 0.3, "fate": "rest"}]
    assert where_lost({"fate": "hyperbolic"}, rows) == {"last_hyperbolic": 0.1, "first_lost": 0.3, "fate": "rest"}
    assert where_lost({"fate": "hyperbolic"}, rows[:1])["first_lost"] is None


def _numbers(rec):
    return [rec["W_mean"], *rec["lyapunov"], rec["phi_q001"], rec["phi_min"]]


def test_zero_imperfection_is_the_ideal_twin_and_small_ones_are_near_it():
    ideal = measure(CASE, None, TINY, 5)
    zero_family = family_device(CASE.as_dict(), "axle_friction", 0.0, TINY.as_dict(), 5)
    zero_draw = mcm.sample_device(CASE.as_dict(), Tolerances().scaled(0.0).as_dict(), TINY.as_dict(), 5, 0)
    assert zero_family["imperfections"] == zero_draw["imperfections"] == {}
    # the same process and code path: equal to round-off (the twin is deterministic)
    np.testing.assert_allclose(_numbers(zero_family), _numbers(ideal), rtol=1e-12, atol=1e-15)
    # a tiny imperfection moves the orbit continuously: its energy by far less than 1e-6 (the
    # exponents of so short a run are not converged and are compared in the slow test below)
    tiny = family_device(CASE.as_dict(), "mu_spread", 1e-9, TINY.as_dict(), 5)
    assert tiny["W_mean"] == pytest.approx(ideal["W_mean"], rel=1e-6)


@pytest.mark.slow
def test_small_imperfections_keep_the_ideal_twins_numbers_within_error_bars():
    s = Settings(T=40.0, transient=150.0, settle=20.0, tangent_transient=10.0, blocks=5)
    ideal = measure(CASE, None, s, 5)
    small = family_device(CASE.as_dict(), "axle_friction", 1e-4, s.as_dict(), 5)
    for k in range(4):
        err = math.hypot(ideal["lyapunov_err"][k], small["lyapunov_err"][k])
        assert abs(small["lyapunov"][k] - ideal["lyapunov"][k]) < 4 * err + 1e-3
    assert small["W_mean"] == pytest.approx(ideal["W_mean"], abs=4 * math.hypot(ideal["W_err"], small["W_err"]))
    # (not the smallest angles one to one: the orbits part after a few Lyapunov times, and the
    # smallest of 400 angles is an extreme of each orbit)
    assert ideal["fate"] != "regular" and small["fate"] != "regular"


@pytest.mark.slow
def test_the_ideal_twins_angles_are_converged_at_the_default_alignment():
    """Over one recorded span, alignment 40 and 80 give the same angles; 20 does not (law (15), mu = 0.12)."""
    import analysis
    from linkage.robustness.measure import ANGLE_ALIGN, device

    case = Case("energy", 0.12, 1.5)
    seed = mcm.device_seeds(0, 2)[1]
    s = device(case, None)
    x0 = s.advance(s.initial_state(seed), 0.0, 0.01, 16500)

    def phi(align, shift):  # the recorded span starts 80 time units after x0 in every run
        return analysis.hyperbolicity_angles(s, x0, dt=0.01, T=20.0, every=10, seed=seed, transient=shift,
                                             forward_transient=align, backward_transient=align).phi

    ref = phi(80.0, 0.0)
    assert np.max(np.abs(phi(ANGLE_ALIGN, 80.0 - ANGLE_ALIGN) - ref)) < 2e-3
    assert np.max(np.abs(phi(20.0, 60.0) - ref)) > 2e-2       # measured: 0.2 rad at the span's end


@pytest.fixture
def no_check(monkeypatch):
    """Fake devices need no stationarity check (the real one runs the engine; its own tests hold it)."""
    monkeypatch.setattr(mcm.stationarity, "check", lambda recs, *a, **k: recs)


def test_monte_carlo_resumes_from_its_store(tmp_path, monkeypatch, no_check):
    calls = []

    def fake(case, tol, settings, seed, index):
        calls.append(index)
        rng, run_seed = mcm.device_seeds(seed, index)
        imp = Tolerances(**tol).draw(Case(**case), rng)
        return {"fate": "hyperbolic" if index % 2 else "regular", "W_mean": 0.03, "lyapunov": [0.1 + index, 0, 0, 0],
                "lyapunov_err": [0.01] * 4, "phi_q001": 0.2, "seed": run_seed, "index": index,
                "imperfections": imp.nonzero()}

    monkeypatch.setattr(mcm, "sample_device", fake)
    a = mcm.monte_carlo(CASE, samples=4, settings=TINY, seed=1, store=tmp_path, inline=True, ideal_seeds=0,
                        progress=False)
    assert calls == [0, 1, 2, 3]
    assert a["fraction_hyperbolic"] == 0.5 and (a["ci_low"], a["ci_high"]) == pytest.approx(mcm.wilson(2, 4))
    assert a["lambda1_mean"] == pytest.approx(1.6)
    # a damaged record is computed again, the others are reused
    store = next(p for p in tmp_path.iterdir() if (p / "device-00002.json").exists())
    (store / "device-00002.json").write_text("{not json")
    b = mcm.monte_carlo(CASE, samples=5, settings=TINY, seed=1, store=tmp_path, inline=True, ideal_seeds=0,
                        progress=False)
    assert calls == [0, 1, 2, 3, 2, 4]
    assert [d["index"] for d in b["devices"]] == [0, 1, 2, 3, 4]


def test_failed_devices_are_reported_and_not_stored(tmp_path):
    def boom():
        raise RuntimeError("engine exploded")

    store = DeviceStore(tmp_path, {"kind": "test"})
    out = run_devices([("d", boom, ())], store, inline=True, progress=False)
    assert out["d"]["fate"] == "failed" and "engine exploded" in out["d"]["error"]
    assert store.load("d") is None


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "linkage.cli.main", "robustness", *args], capture_output=True,
                          text=True, timeout=300)


def test_command_prints_the_documented_json_fields(tmp_path):
    r = _cli("--system", "twin", "--samples", "1", "--T", "1", "--transient", "1", "--settle", "0.5", "--seed",
             "2", "--ideal-seeds", "1", "--angle-align", "0.3", "--inline", "--json", "--quiet", "--out",
             str(tmp_path / "mc"))
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    for key in ("samples", "fraction_hyperbolic", "ci_low", "ci_high", "fraction_chaotic", "lambda1_mean",
                "lambda1_std", "phi_q001_median", "tolerances"):
        assert key in data
    assert data["samples"] == 1 and data["tolerances"] == TOLERANCE_DEFAULTS
    assert (tmp_path / "mc" / "summary.json").is_file() and (tmp_path / "mc" / "q001_histogram.png").is_file()
    assert 0 <= data["ci_low"] <= data["fraction_hyperbolic"] <= data["ci_high"] <= 1


@pytest.mark.parametrize("args, words", [
    (("--tol-axle", "-1"), "tolerance axle"),
    (("--T", "0"), "--T must be"),
    (("--T", "1e9"), "--max-steps"),
    (("--samples", "0"), "samples"),
    (("--angle-align", "-1"), "--angle-align"),
])
def test_command_refuses_bad_input_in_one_line(args, words):
    r = _cli("--inline", "--quiet", *args)
    assert r.returncode == 2
    assert words in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert r.stdout == ""


def test_results_file_matches_the_readme():
    from linkage.robustness.results import RESULTS, readme_lines

    data = json.loads(RESULTS.read_text())
    readme = (RESULTS.parents[2] / "README.md").read_text()
    for line in readme_lines(data):
        assert line in readme, line
    assert math.isfinite(data["monte_carlo"][CASE.key]["fraction_hyperbolic"])


def test_samples_for_confidence_is_the_fewest_all_pass_devices_that_reach_the_bound():
    n = mcm.samples_for_confidence(0.95)
    assert n == 73
    assert mcm.wilson(n, n)[0] >= 0.95 > mcm.wilson(n - 1, n - 1)[0]
    for f in (0.5, 0.9, 0.99):
        m = mcm.samples_for_confidence(f)
        assert mcm.wilson(m, m)[0] >= f > mcm.wilson(m - 1, m - 1)[0]
    with pytest.raises(ValueError, match="fraction"):
        mcm.samples_for_confidence(1.0)


def test_budget_takes_devices_per_multiple_and_says_where_it_is_bracketed(monkeypatch, no_check):
    from linkage.robustness.results import budget_sentence, budget_table

    def fake(case, tol, settings, seed, index):
        # a device fails once its axle tolerance is past 5 times the default (and device index odd)
        bad = tol["axle"] > 5 * TOLERANCE_DEFAULTS["axle"] and index % 2
        return {"fate": "does not assemble" if bad else "hyperbolic", "W_mean": 0.03,
                "lyapunov": [0.1, 0, 0, -0.2], "lyapunov_err": [0.01] * 4, "phi_q001": 0.2, "index": index}

    monkeypatch.setattr(mcm, "sample_device", fake)
    bud = mcm.budget(CASE, (1.0, 10.0), samples={1.0: 73, 10.0: 4}, settings=TINY, inline=True, progress=False)
    assert [r["samples"] for r in bud["rows"]] == [73, 4]
    assert bud["rows"][1]["fraction_hyperbolic"] == 0.5 and bud["rows"][1]["fates"] == {
        "hyperbolic": 2, "does not assemble": 2}
    assert bud["budget_factor"] == 1.0 and bud["budget_factor_ci"] == 1.0
    text = budget_sentence({"budget": bud})
    assert "×1 (point estimate) and ×1 with 95 % confidence" in text and "at ×10 the fraction falls to 0.50" in text
    table = budget_table({"budget": bud})
    assert len(table) == 4 and "| ×10 | 4 | 0.50" in table[3] and "does not assemble 2" in table[3]
    with pytest.raises(ValueError, match=r"factor 10\.0"):
        mcm.budget(CASE, (1.0, 10.0), samples={1.0: 3}, settings=TINY, inline=True, progress=False)


def test_assembly_limit_is_where_the_closure_check_starts_to_fail():
    from linkage.catalog import R_PIN_DEFAULT, R_ROD_DEFAULT
    from linkage.robustness.oneatatime import assembly_limit

    case = CASES[1]
    # axle offsets (+1, -1, 0) and rod lengths (+1, -1, 0): closure needs R_k + r_k >= rho_k per disk,
    # i.e. rho_1 = 1 + level <= R + r = 1.1 and R_2 = R (1 - level) >= rho - r = 0.9: level 0.1 both
    for fam in ("axle", "rod_length"):
        lim = assembly_limit(fam, case)
        assert lim == pytest.approx(0.1, rel=1e-5)
        family_imperfections(fam, 0.999 * lim, case).check(R_PIN_DEFAULT, R_ROD_DEFAULT)
        with pytest.raises(ValueError, match="do not assemble"):
            family_imperfections(fam, 1.001 * lim, case).check(R_PIN_DEFAULT, R_ROD_DEFAULT)
    assert assembly_limit("axle", case, top=0.05) is None
    with pytest.raises(ValueError, match="does not change the geometry"):
        assembly_limit("axle_friction", case)


def test_a_budget_multiple_that_breaks_a_tolerance_is_refused_before_any_device(monkeypatch):
    from linkage.robustness.study import PRESETS, Preset, run_study

    def boom(*a):
        raise AssertionError("a device ran")

    monkeypatch.setattr(mcm, "sample_device", boom)
    with pytest.raises(ValueError, match="disk_inertia"):
        mcm.budget(CASE, (1.0, 100.0), samples=2, settings=TINY, inline=True, progress=False)
    bad = Preset("bad", 1, TINY, {"axle_friction": (0.3,)}, (1.0, 100.0), 1, cases=CASES[:1], ideal_seeds=0)
    with pytest.raises(ValueError, match="disk_inertia"):
        run_study(bad, inline=True, progress=False)
    for p in PRESETS.values():  # the shipped presets are valid
        for f in p.budget_factors:
            Tolerances().scaled(f)
