"""bench/bench_endtoend.py: its cases, its refusals, and one measured child process."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def e2e():
    spec = importlib.util.spec_from_file_location("bench_endtoend", ROOT / "bench" / "bench_endtoend.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_cases_are_the_documented_commands(e2e):
    table = e2e.cases(1e5)
    assert set(table) == {"report-full", "report-quick", "compare-paper-full", "compare-paper", "angles-1e5",
                          "compare-paper-full-w2", "compare-paper-w2"}
    for name in ("compare-paper-full-w2", "compare-paper-w2"):
        assert table[name][table[name].index("--workers") + 1] == "2"
        assert [a for a in table[name] if a not in ("--workers", "2")] == table[name.removesuffix("-w2")]
    assert "--full" in table["report-full"] and "--full" not in table["report-quick"]
    assert table["angles-1e5"][table["angles-1e5"].index("--T") + 1] == "100000"


@pytest.mark.parametrize("argv", [["nope"], ["angles-1e5", "--angles-T", "0"],
                                  ["angles-1e5", "--record", "/nonexistent-folder/x.json"]])
def test_bad_input_is_refused_before_any_run(e2e, argv, capsys):
    with pytest.raises(SystemExit) as exc:
        e2e.main(argv)
    assert exc.value.code == 2 and "bench_endtoend" not in capsys.readouterr().out


def test_a_child_is_timed_with_its_peak_memory(e2e, tmp_path):
    """A child that holds ~200 MB: its peak RSS is seen (>= 150 MB), its exit status and times kept."""
    code = "import numpy as np, time; a = np.ones(25_000_000); time.sleep(0.2); print('{}')"
    rec = e2e.run_case("probe", [sys.executable, "-c", code], warm_numba=True, keep=False, verbose=False)
    assert rec["exit_status"] == 0 and rec["wall_s"] >= 0.2 - 0.05
    assert rec["peak_rss_MB"] >= 150.0
    assert rec["cpu_s"] >= 0.0 and rec["summary_keys"] == []
    failing = e2e.run_case("fail", [sys.executable, "-c", "raise SystemExit(3)"], True, False, False)
    assert failing["exit_status"] == 3


def test_a_record_keeps_the_cases_it_does_not_rerun_on_the_same_machine(e2e, tmp_path):
    import json

    info = e2e.machine()
    path = tmp_path / "rec.json"
    path.write_text(json.dumps({"machine": info, "date": "2026-01-01",
                                "results": [{"case": "a", "wall_s": 1.0}, {"case": "b", "wall_s": 2.0}]}))
    e2e.record(path, info, [{"case": "b", "wall_s": 3.0}])
    data = json.loads(path.read_text())
    assert [(r["case"], r["wall_s"]) for r in data["results"]] == [("a", 1.0), ("b", 3.0)]
    assert data["results"][0]["date"] == "2026-01-01" and data["results"][1]["date"] == data["date"]
    e2e.record(path, {**info, "cores": 99}, [{"case": "c", "wall_s": 4.0}])  # another machine: replaced
    assert [r["case"] for r in json.loads(path.read_text())["results"]] == ["c"]
