"""The generated numbers of docs/benchmarks.md follow their results files, and the benches' ``--record`` checks its folder."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"


@pytest.fixture(scope="module")
def dnb(script):
    return script("docnumbers_bench")


def _row(data, system, cls, method):
    return next(r for r in data["rows"][system] if r["class"] == cls and r["method"] == method)


def _scale_all(data, system, prefix, factor):
    for r in data["rows"][system]:
        if r["method"].startswith(prefix):
            r["ms_per_tu"] *= factor


#: For each generator: its results file and an edit of one number that the block shows.
EDITS = {
    "bench-peers-run": ("bench_peers", lambda d: d["meta"].__setitem__("load_end", d["meta"]["load_end"] + 3)),
    "bench-peers-settings": ("bench_peers", lambda d: _row(d, "potential", 1e-8, "project tangent_qr (k=6)")
                             .__setitem__("err_T10", 3e-9)),
    "bench-peers-cpu": ("bench_peers", lambda d: _row(d, "potential", 1e-8, "scipy solve_ivp DOP853")
                        .__setitem__("ms_per_tu", 3.5)),
    "bench-peers-ratios": ("bench_peers", lambda d: _scale_all(d, "potential", "jitcode_lyap", 1.5)),
    "bench-peers-dop853-step": ("bench_peers", lambda d: _scale_all(d, "potential", "jitcode_lyap", 1.5)),
    "bench-peers-goals": ("bench_peers", lambda d: _scale_all(d, "potential", "jitcode_lyap", 1.5)),
    "bench-peers-why": ("bench_peers", lambda d: _row(d, "potential", 1e-11, "project tangent_qr DOP853 (k=6)")
                        .__setitem__("ms_per_tu", 0.05)),
    "bench-analysis-run": ("bench_analysis", lambda d: d["meta"]["load_start"].__setitem__(0, 9.9)),
    "bench-analysis-table": ("bench_analysis", lambda d: d["hinge-energy"].__setitem__("overhead", 1.9)),
    "bench-analysis-text": ("bench_analysis", lambda d: d["hinge-energy"]["exponents"].__setitem__(0, 0.17)),
    "bench-spice-run": ("bench_spice", lambda d: d["meta"]["load_end"].__setitem__(0, 9.9)),
    "bench-spice-tables": ("bench_spice", lambda d: d["ngspice"][0].__setitem__("cpu", 2 * d["ngspice"][0]["cpu"])),
    "bench-spice-per-point": ("bench_spice", lambda d: d["kernel_27"].__setitem__("cpu", 2 * d["kernel_27"]["cpu"])),
}


def _edited(tmp_path, name, edit):
    shutil.copytree(RESULTS, tmp_path / "results")
    path = tmp_path / "results" / f"{name}.json"
    data = json.loads(path.read_text())
    edit(data)
    path.write_text(json.dumps(data))
    return tmp_path / "results"


def test_every_generator_has_an_edit(dnb):
    assert set(EDITS) == set(dnb.GENERATORS)


@pytest.mark.parametrize("block", sorted(EDITS))
def test_a_changed_result_shows_in_its_block(dnb, tmp_path, block):
    """Edit one number of the results file: the block renders differently, and still ends in a newline."""
    name, edit = EDITS[block]
    fn = dnb.GENERATORS[block]
    before = fn(RESULTS)
    after = fn(_edited(tmp_path, name, edit))
    assert before.endswith("\n") and after.endswith("\n")
    assert after != before


@pytest.mark.parametrize("block", sorted(EDITS))
def test_a_missing_results_file_names_its_command(dnb, tmp_path, block):
    name = EDITS[block][0]
    with pytest.raises(FileNotFoundError) as err:
        dnb.GENERATORS[block](tmp_path)
    assert f"{name}.json is missing" in str(err.value)
    assert dnb.COMMANDS[name] in str(err.value) and f"bench/{name}.py" in str(err.value)


@pytest.mark.parametrize(("factor", "verdict"), [(100.0, "met"), (0.01, "not met")])
def test_the_goal_verdicts_follow_the_ratios(dnb, tmp_path, factor, verdict):
    """A jitcode 100 times slower (faster) everywhere meets (misses) the ≥ 5x goal."""
    def scaled(d):
        for system in d["rows"]:
            _scale_all(d, system, "jitcode_lyap", factor)

    assert f"in both classes: {verdict}," in dnb.peers_goals(_edited(tmp_path, "bench_peers", scaled))


def test_the_kernel_verdict_counts_the_runs(dnb, tmp_path):
    def two_slow(d):
        for r in d["kernel_runs"][:2]:
            r["ratio"] = 2.0

    table = dnb.analysis_table(_edited(tmp_path, "bench_analysis", two_slow))
    n = len(json.loads((RESULTS / "bench_analysis.json").read_text())["kernel_runs"])
    assert f"met in {n - 2} of {n}" in table


@pytest.mark.parametrize("name", ["bench_analysis", "bench_spice"])
def test_record_into_a_missing_folder_is_refused_before_any_work(name, script, tmp_path, capsys):
    mod = script(name, f"{name}_under_test", folder="bench")
    target = tmp_path / "no-such-folder" / "out.json"
    with pytest.raises(SystemExit) as exc:
        mod.main(["--record", str(target)])
    assert exc.value.code == 2
    err = capsys.readouterr()
    assert "--record" in err.err and "does not exist" in err.err and str(target.parent) in err.err
    assert err.out == ""  # refused before the bench printed (or measured) anything
    assert not target.parent.exists()


@pytest.mark.parametrize("name", ["bench_analysis", "bench_spice"])
def test_record_writes_atomically(name, script, tmp_path):
    mod = script(name, f"{name}_under_test", folder="bench")
    target = tmp_path / "out.json"
    target.write_text("old")
    mod.write_atomic(target, {"a": [1.5, 2]})
    assert json.loads(target.read_text()) == {"a": [1.5, 2]}
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]  # no temporary file left
