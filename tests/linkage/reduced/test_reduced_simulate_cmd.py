"""``linkage simulate``: the JSON summary, the saved trajectory and the error paths."""

from __future__ import annotations

import json

import numpy as np
import pytest

from linkage.cli.main import main
from linkage.cli.simulate_cmd import FORMAT, load_trajectory
from linkage.reduced import make_reduced

KEYS = {"system", "params", "dt", "T", "transient", "steps", "wall_s", "W_mean", "W_std", "G_mean",
        "G_std", "constraint_residual_max"}


def _run(capsys, *argv):
    rc = main(["simulate", *argv, "--json", "--quiet"])
    out = capsys.readouterr().out
    return rc, (json.loads(out) if out.strip() else None)


def test_json_summary_of_the_hinge_model(capsys):
    rc, d = _run(capsys, "--system", "hinge", "--torque", "energy", "--mu", "0.2", "--T", "50",
                 "--transient", "100", "--every", "5")
    assert rc == 0 and KEYS <= set(d)
    assert d["params"] == {"torque": "energy", "mu": 0.2, "nu": 1.5}
    assert d["steps"] == 5000 + 2500 and d["samples"] == 501
    assert d["constraint_residual_max"] < 1e-12
    assert abs(d["G_mean"]) < 1e-12
    # the same run by hand
    s = make_reduced("hinge", torque="energy", mu=0.2)
    x = s.advance(s.initial_state(0), 0.0, s.default_dt, 5000)
    X = np.vstack([x, s.trajectory(x, 100.0, s.default_dt, 500, 5)])
    W = s.observe(X)["W"]
    assert d["W_mean"] == pytest.approx(W.mean(), rel=1e-12)
    assert d["W_std"] == pytest.approx(W.std(), rel=1e-10)


def test_json_summary_of_an_unconstrained_system_has_no_residual(capsys):
    rc, d = _run(capsys, "--system", "circuit-averaged", "--T", "10")
    assert rc == 0 and d["constraint_residual_max"] is None and d["dt"] == 0.02


@pytest.mark.parametrize("suffix", [".npz", ".nc"])
def test_out_file_is_self_describing_and_round_trips(capsys, tmp_path, suffix):
    f = tmp_path / f"traj{suffix}"
    rc, d = _run(capsys, "--system", "exact", "--r", "0.2", "--T", "4", "--every", "10", "--out", str(f))
    assert rc == 0 and d["out"] == str(f)
    z = load_trajectory(f)
    assert z["X"].shape == (d["samples"], 6) and z["t"].shape == (d["samples"],)
    np.testing.assert_allclose(np.diff(z["t"]), 10 * d["dt"])
    assert z["state_names"][:2] == ["theta1", "theta2"]
    m = z["meta"]
    assert m["format"] == FORMAT and m["format_version"] == 1
    assert m["params"] == d["params"] and m["system"] == "exact"
    assert {"numpy", "numba", "python", "triple-linkage"} <= set(m["versions"])
    assert m["run"]["dt"] == d["dt"] and len(m["x0"]) == 6
    assert {"W", "G", "residual"} <= set(z["obs"])
    s = make_reduced("exact", r=0.2)
    np.testing.assert_allclose(z["obs"]["W"], s.observe(z["X"])["W"])


def test_unprojected_run_reports_the_drift_as_an_error(capsys):
    rc = main(["simulate", "--system", "hinge", "--no-projection", "--drift-tol", "1e-12", "--T", "2000",
               "--quiet", "--json"])
    cap = capsys.readouterr()
    assert rc == 2 and "drift_tol" in cap.err and cap.out == ""


@pytest.mark.parametrize("argv, match", [
    (["--system", "circuit", "--torque", "self"], "torque"),
    (["--system", "hinge", "--dt", "-0.1"], "dt"),
    (["--system", "hinge", "--drift-tol", "1e-9"], "no-projection"),
    (["--system", "hinge", "--out", "x.txt"], "npz"),
    (["--system", "geodesic", "--W", "-1"], "W"),
    (["--system", "hinge", "--regularizer", "calibrated"], "regularizer"),
])
def test_bad_arguments_give_one_line_errors(capsys, argv, match):
    rc = main(["simulate", *argv, "--T", "1", "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and match in err and err.count("\n") == 1


def test_twin_takes_the_calibrated_regularizer(capsys):
    rc, d = _run(capsys, "--system", "twin", "--regularizer", "calibrated", "--T", "0.5")
    assert rc == 0 and d["params"]["regularizer"] == "calibrated"
    assert d["constraint_residual_max"] < 1e-9
    assert min(d["closure"]["impedance"]) >= 0.9999 * (1 - 1e-6)
    rc, d = _run(capsys, "--system", "twin", "--T", "0.5")       # MuJoCo's own: the slow mode is soft
    assert rc == 0 and 0.3 < d["closure"]["impedance"][0] < 0.9 < d["closure"]["impedance"][1]
