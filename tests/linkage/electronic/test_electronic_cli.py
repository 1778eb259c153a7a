"""The electronic twin as a system of the project: the registry, ``linkage simulate``, ``lyapunov``, the refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest
from spice_helpers import requires_ngspice

from linkage import catalog
from linkage.cli.main import main
from linkage.electronic import INSTALL_HINT, CircuitSpiceSystem
from linkage.registry import make_system
from linkage.sweep.tasks import check_point_settings


def _run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_it_is_in_the_catalog_not_among_the_reduced_systems():
    assert "circuit-spice" in catalog.SYSTEMS and "circuit-spice" not in catalog.REDUCED_SYSTEMS
    assert "circuit-spice" in catalog.NO_TANGENT_SYSTEMS


@requires_ngspice
def test_the_registry_builds_it():
    s = make_system("circuit-spice", mu=0.3)
    assert isinstance(s, CircuitSpiceSystem) and s.state_names == catalog.SYSTEM_INFO["circuit-spice"].state
    assert s.params["mu"] == pytest.approx(0.3, rel=1e-9)
    with pytest.raises(TypeError, match="does not take torque"):
        make_system("circuit-spice", torque="self")


@pytest.mark.parametrize("argv", [
    ("angles", "--system", "circuit-spice"),
    ("lyapunov", "--system", "circuit-spice", "--full-space"),
    ("lyapunov", "--system", "circuit-spice", "--k", "3"),
])
def test_the_tangent_tools_refuse_it_in_one_line_before_any_run(capsys, argv, monkeypatch):
    monkeypatch.setenv("NGSPICE", "/nonexistent/ngspice")  # a run would fail differently
    rc, out, err = _run(capsys, *argv)
    assert rc == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "tangent" in err and "nearby runs" in err


def test_without_ngspice_simulate_says_how_to_install_it(capsys, monkeypatch, tmp_path):
    monkeypatch.setenv("NGSPICE", str(tmp_path / "no-ngspice"))
    rc, out, err = _run(capsys, "simulate", "--system", "circuit-spice", "--T", "1", "--out",
                        str(tmp_path / "x.npz"))
    assert rc == 2 and out == "" and "apt-get install ngspice" in err and len(err.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())  # nothing written


class _NoTangent:
    name = "circuit-spice"
    has_tangent = False


def test_a_sweep_of_a_tangent_quantity_is_refused():
    settings = {"dt": 0.05, "T": 100.0, "transient": 0.0, "blocks": 2, "ortho_every": 10, "every": 1, "bins": 10}
    for q in ("lyapunov", "angles"):
        with pytest.raises(ValueError, match="tangent map"):
            check_point_settings(q, settings, _NoTangent())
    check_point_settings("energy", settings, _NoTangent())


@requires_ngspice
def test_simulate_reports_the_circuits_statistics(capsys, tmp_path):
    out_file = tmp_path / "run.npz"
    rc, out, _ = _run(capsys, "simulate", "--system", "circuit-spice", "--T", "20", "--json", "--quiet",
                      "--out", str(out_file))
    assert rc == 0
    d = json.loads(out)
    assert d["system"] == "circuit-spice" and d["samples"] == 401 and d["complete"]
    # on the attractor of (27) at (30): mean W = 0.042 +- its fluctuation (std W ~ 0.007, but 20
    # tau are two correlation times, so a window mean lies anywhere in the attractor's range)
    assert 0.02 < d["W_mean"] < 0.07 and abs(d["G_mean"]) < 0.4
    with np.load(out_file) as z:
        assert z["X"].shape == (401, 13) and list(z["state_names"]) == list(catalog.SYSTEM_INFO["circuit-spice"].state)


@requires_ngspice
def test_lyapunov_routes_to_the_nearby_runs(capsys):
    rc, out, _ = _run(capsys, "lyapunov", "--system", "circuit-spice", "--T", "60", "--transient", "10",
                      "--nseg", "4", "--json", "--quiet")
    assert rc == 0
    d = json.loads(out)
    assert d["method"].startswith("divergence") and len(d["exponents"]) == 1 and d["interval"] == 5.0
    # lambda_1 = 0.1426 +- 0.0016 (docs/electronic.md); 60 tau give an error bar of ~0.02
    assert d["exponents"][0] == pytest.approx(0.14, abs=max(0.08, 4 * d["stderr"][0]))


def test_the_install_hint_is_one_line():
    assert "\n" not in INSTALL_HINT and "apt-get install ngspice" in INSTALL_HINT
