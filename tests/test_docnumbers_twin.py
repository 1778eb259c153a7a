"""The generated numbers of docs/twin.md (and docs/compare.md's method remarks) follow their results files."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"
FILES = ("twin_checks.json", "bench_twin_lyapunov.txt", "bench_endtoend.json")


@pytest.fixture(scope="module")
def dt(script):
    return script("docnumbers_twin")


@pytest.fixture
def results(tmp_path):
    """A copy of the results files this plugin reads."""
    out = tmp_path / "results"
    out.mkdir()
    for name in FILES:
        shutil.copy(RESULTS / name, out / name)
    return out


def _edit(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def _fd(d: dict) -> dict:
    return d["parts"]["fd"]["twins"]["law (18), defaults"]["intervals"]["0.1"]


@pytest.mark.parametrize("block, change", [
    ("twin-closure-attractor", lambda d: d["parts"]["closure"].update(d_eff=[0.4, 0.9])),
    ("twin-leak-ratio", lambda d: d["parts"]["closure"].update(d_eff=[0.4, 0.9])),
    ("twin-fd-study", lambda d: _fd(d).update({"forward_1e-06": 9e-5})),
    ("twin-fd-study", lambda d: _fd(d).update(b=7e-12)),
    ("twin-large-angles", lambda d: d["parts"]["fd"]["large_angles"]["err"].update({"63": 1e-3})),
    ("twin-full-fd", lambda d: d["parts"]["fd"]["full_state"].update(forward=1e-3)),
    ("twin-lyapunov-fd", lambda d: d["parts"]["lyapunov"]["T100"]["forward"]["exponents"].__setitem__(0, 0.5)),
    ("twin-compiled-cost", lambda d: d["parts"]["cost"]["basis_np"].update(mean_us=999.0)),
    ("compare-method", lambda d: d["parts"]["compare_method"]["welch"].update(z_holm=999)),
    ("compare-method", lambda d: d["parts"]["compare_method"]["ks"].update(naive=3)),
])
def test_a_changed_result_changes_its_block(dt, results, block, change):
    before = dt.GENERATORS[block](results)
    _edit(results / "twin_checks.json", change)
    assert dt.GENERATORS[block](results) != before


def test_a_changed_benchmark_changes_its_blocks(dt, results):
    before = {b: dt.GENERATORS[b](results) for b in ("twin-speed", "twin-idle-bench", "twin-endtoend", "compare-cost")}
    path = results / "bench_twin_lyapunov.txt"
    path.write_text(path.read_text().replace("21.60 us CPU", "31.60 us CPU").replace("5.64x CPU", "6.64x CPU"))
    _edit(results / "bench_endtoend.json", lambda d: [r.update(wall_s=2 * r["wall_s"]) for r in d["results"]])
    after = {b: dt.GENERATORS[b](results) for b in before}
    assert all(after[b] != before[b] for b in before), after
    assert "not met" in after["twin-idle-bench"].split("two threads")[0]


@pytest.mark.parametrize("block, command", [
    ("twin-closure-attractor", "docresults_twin.py"),
    ("twin-speed", "bench/bench_twin_lyapunov.py"),
    ("twin-endtoend", "bench/bench_endtoend.py"),
])
def test_a_missing_results_file_names_the_command_that_writes_it(dt, tmp_path, block, command):
    with pytest.raises(FileNotFoundError, match=command):
        dt.GENERATORS[block](tmp_path)


@pytest.mark.parametrize("part, block", [("closure", "twin-leak-ratio"), ("fd", "twin-fd-study"),
                                         ("lyapunov", "twin-lyapunov-fd"), ("cost", "twin-compiled-cost"),
                                         ("compare_method", "compare-method")])
def test_a_missing_part_names_the_option_that_computes_it(dt, results, part, block):
    _edit(results / "twin_checks.json", lambda d: d["parts"].pop(part))
    with pytest.raises(KeyError, match=f"--only {part}"):
        dt.GENERATORS[block](results)


def test_the_timings_carry_error_bars_and_the_rates_intervals(dt, results):
    assert "±" in dt.GENERATORS["twin-compiled-cost"](results)
    text = dt.GENERATORS["compare-method"](results)
    assert text.count("[") >= 5 and "Wilson" in text
    assert dt._wilson(0, 10)[0] == 0.0 and 0.0 < dt._wilson(5, 10)[0] < 0.5 < dt._wilson(5, 10)[1] < 1.0


def test_an_unknown_part_is_refused_before_any_work(script, tmp_path):
    dr = script("docresults_twin")
    with pytest.raises(SystemExit, match="unknown part"):
        dr.run_parts(["nope"], tmp_path / "x.json")
    assert not (tmp_path / "x.json").exists()
