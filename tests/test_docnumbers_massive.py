"""The generated numbers of docs/massive.md, docs/systems.md and the model's README follow their results files."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"


@pytest.fixture(scope="module")
def dm(script):
    return script("docnumbers_massive")


@pytest.fixture(scope="module")
def dr(script):
    return script("docresults_massive")


@pytest.fixture
def results(tmp_path):
    """A copy of the results files this plugin reads."""
    out = tmp_path / "results"
    out.mkdir()
    for name in ("massive_checks.json", "huntmackay_full.json", "huntmackay_quick.json", "twin_checks.json"):
        shutil.copy(RESULTS / name, out / name)
    return out


def _edit(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


@pytest.mark.parametrize("file, block, change", [
    ("massive_checks.json", "massive-rod-share", lambda d: d["parts"]["massive"]["rod_share_r0.1"].update(median=5e-5)),
    ("massive_checks.json", "massive-mlimit", lambda d: d["parts"]["massive"]["mlimit_self"]["dist"].__setitem__(1, 1e-9)),
    ("massive_checks.json", "systems-dop853", lambda d: d["parts"]["systems"]["dop853_geodesic"].update(accepted=9999)),
    ("massive_checks.json", "model-viewer", lambda d: d["parts"]["model"].update(W_start=0.02)),
    ("massive_checks.json", "massive-fidelity", lambda d: d["parts"]["fidelity"]["shipped"].update(theta=3e-7)),
    ("massive_checks.json", "massive-fidelity", lambda d: d["parts"]["fidelity"]["case_light"].update(calibrated=5e-11)),
    ("massive_checks.json", "massive-fidelity-tau",
     lambda d: d["parts"]["fidelity"]["tau_fixed"].update({"dt=0.0001,tau=0.001": 1e-13})),
    ("massive_checks.json", "massive-cost", lambda d: d["parts"]["cost"]["massive"].update(plain_us=99.0)),
    ("massive_checks.json", "model-study", lambda d: d["parts"]["study"]["rows"][0].update(gap_max=9e-8)),
    ("massive_checks.json", "model-study", lambda d: d["parts"]["model"]["gap_energy_mu0.75"].update(gap_max=2e-7)),
    ("massive_checks.json", "model-mechanism", lambda d: d["parts"]["study"]["rows"][7].update(int_err_T10=3e-4)),
    ("twin_checks.json", "model-mechanism", lambda d: d["parts"]["closure"].update(d_eff=[0.3, 0.9])),
    ("huntmackay_full.json", "huntmackay-full", lambda d: d["numbers"]["kappa"][0].__setitem__(0, 0.9)),
    ("huntmackay_full.json", "huntmackay-edge", lambda d: d["numbers"]["phi_min"][-1].__setitem__(0, 0.5)),
    ("huntmackay_full.json", "huntmackay-resolutions", lambda d: d.update(wall_s=1234.0)),
    ("huntmackay_quick.json", "huntmackay-quick", lambda d: d["numbers"]["kappa"][0].__setitem__(0, 0.5)),
])
def test_a_changed_result_changes_its_block(dm, results, file, block, change):
    before = dm.GENERATORS[block](results)
    _edit(results / file, change)
    assert dm.GENERATORS[block](results) != before


@pytest.mark.parametrize("block, command", [
    ("massive-checks", "docresults_massive.py"),
    ("huntmackay-full", "linkage report --full --only huntmackay"),
    ("huntmackay-quick", "linkage report --only huntmackay"),
])
def test_a_missing_results_file_names_the_command_that_writes_it(dm, tmp_path, block, command):
    with pytest.raises(FileNotFoundError, match=command):
        dm.GENERATORS[block](tmp_path)


@pytest.mark.parametrize("part, block", [("systems", "systems-dop853"), ("fidelity", "massive-fidelity"),
                                         ("fidelity", "massive-fidelity-tau"), ("cost", "massive-cost"),
                                         ("study", "model-study"), ("study", "model-mechanism")])
def test_a_missing_part_names_the_option_that_computes_it(dm, results, part, block):
    _edit(results / "massive_checks.json", lambda d: d["parts"].pop(part))
    with pytest.raises(KeyError, match=f"--only {part}"):
        dm.GENERATORS[block](results)


def test_the_model_readme_names_the_twin_part_it_reads(dm, results):
    _edit(results / "twin_checks.json", lambda d: d["parts"].pop("closure"))
    with pytest.raises(KeyError, match=r"docresults_twin\.py --only closure"):
        dm.GENERATORS["model-mechanism"](results)


def test_the_study_says_whether_its_targets_are_met(dm, results):
    def miss(d):
        rows = {r["label"]: r for r in d["parts"]["study"]["rows"]}
        rows["dt 2e-3"]["gap_max"] = 5e-7
    _edit(results / "massive_checks.json", miss)
    assert "misses the target" in dm.GENERATORS["model-study"](results)


def test_the_map_is_copied_from_a_complete_report_only(dr, tmp_path):
    full = json.loads((RESULTS / "huntmackay_full.json").read_text())
    res = {"complete": True, "started": "2026-01-01T00:00:00", "cpu_count": 2, "load_avg": [1.0, 1.0, 1.0],
           "versions": {}, "host": "h", "resolution": {"name": "tiny"},
           "sections": [{"key": "huntmackay", "status": "ok", "wall_s": 3.0}],
           "numbers": {"huntmackay_map": {**full["numbers"], "extra": [1, 2]}}}
    (tmp_path / "results.json").write_text(json.dumps(res))
    path = dr.from_report(tmp_path, "a note", out_dir=tmp_path)
    out = json.loads(path.read_text())
    assert path.name == "huntmackay_tiny.json"
    assert out["numbers"]["kappa"] == full["numbers"]["kappa"] and "extra" not in out["numbers"]
    assert (out["wall_s"], out["note"], out["resolution"]) == (3.0, "a note", "tiny")
    res["complete"] = False
    (tmp_path / "results.json").write_text(json.dumps(res))
    with pytest.raises(SystemExit, match="incomplete"):
        dr.from_report(tmp_path, out_dir=tmp_path)


def test_an_unknown_part_is_refused_before_any_work(dr, tmp_path):
    with pytest.raises(SystemExit, match="unknown part"):
        dr.run_parts(["nope"], tmp_path / "checks.json")
    assert not (tmp_path / "checks.json").exists()
