"""The generated numbers of docs/analysis.md and docs/twin.md follow their results files; the script refuses bad rows."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"


@pytest.fixture(scope="module")
def dna(script):
    return script("docnumbers_analysis")


@pytest.fixture(scope="module")
def dra(script):
    return script("docresults_analysis")


def _set(path: tuple, value):
    """An edit setting ``data[path[0]][path[1]]... = value``."""
    def edit(d):
        for k in path[:-1]:
            d = d[k]
        d[path[-1]] = value
    return edit


def _scale(path: tuple, factor: float):
    """An edit multiplying ``data[path...]`` by ``factor``."""
    def edit(d):
        for k in path[:-1]:
            d = d[k]
        d[path[-1]] *= factor
    return edit


#: For each generator: its results file and an edit of one number that the block shows.
EDITS = {
    "analysis-validation-run": ("analysis_validation", _set(("rows", "lorenz", "meta", "load_start", 0), 42.0)),
    "analysis-validation-table": ("analysis_validation", _set(("rows", "lorenz", "exponents", 0), 0.8123)),
    "analysis-full-projected": ("analysis_validation", _scale(("rows", "hinge_energy", "full_projected",
                                                               "exponents", 5), 1.7)),
    "analysis-bench": ("bench_analysis", _set(("hinge-energy", "clv"), 9.7)),
    "analysis-cycle": ("analysis_validation", _scale(("rows", "cycle", "above", "0.56", "mean"), 1.5)),
    "twin-zero-bias": ("analysis_validation", _set(("rows", "twin_bias_300", "bias"), 0.0234)),
    "twin-closure-modes": ("analysis_validation", _set(("rows", "twin_closure", "modes",
                                                        "defaults (r 0.1, rod mass 0.01)", "impedance", 0), 0.5)),
    "twin-closure-residuals": ("analysis_validation", _scale(("rows", "twin_closure", "residuals",
                                                              "defaults, MuJoCo's R", "max_residual"), 3.0)),
    "twin-report-zero": ("report_quick", _set(("numbers", "lyap_stated", "twin_geodesic", "shear_bias"), 0.0345)),
}


def _edited(tmp_path: Path, name: str, edit) -> Path:
    folder = tmp_path / "results"
    folder.mkdir()
    path = folder / f"{name}.json"
    data = json.loads((RESULTS / f"{name}.json").read_text())
    edit(data)
    path.write_text(json.dumps(data))
    return folder


def test_every_generator_has_an_edit(dna):
    assert set(EDITS) == set(dna.GENERATORS)
    assert all(k.startswith(("analysis-", "twin-")) for k in dna.GENERATORS)


@pytest.mark.parametrize("gen", sorted(EDITS))
def test_editing_one_number_of_the_results_changes_the_block(dna, gen, tmp_path):
    name, edit = EDITS[gen]
    before = dna.GENERATORS[gen](RESULTS)
    assert before.endswith("\n") and before.strip()
    after = dna.GENERATORS[gen](_edited(tmp_path, name, edit))
    assert after != before


@pytest.mark.parametrize("gen", sorted(EDITS))
def test_a_missing_results_file_names_the_command_that_writes_it(dna, gen, tmp_path):
    name, _ = EDITS[gen]
    folder = tmp_path / "results"
    shutil.copytree(RESULTS, folder)
    (folder / f"{name}.json").unlink()
    with pytest.raises(FileNotFoundError) as e:
        dna.GENERATORS[gen](folder)
    assert dna.COMMANDS[name] in str(e.value) and f"{name}.json" in str(e.value)


def test_a_table_number_is_rounded_to_its_error_bar(dna, tmp_path):
    edit = _set(("rows", "lorenz", "stderr", 0), 0.0123)
    text = dna.validation_table(_edited(tmp_path, "analysis_validation", edit))
    lorenz = next(line for line in text.splitlines() if line.startswith("| Lorenz (10"))
    x = json.loads((RESULTS / "analysis_validation.json").read_text())["rows"]["lorenz"]["exponents"][0]
    assert f"{x:.3f} ± 0.012," in lorenz  # two significant digits of the error bar


def test_the_results_file_holds_every_row_of_the_script(dra):
    rows = json.loads((RESULTS / "analysis_validation.json").read_text())["rows"]
    assert set(rows) == set(dra.ROWS)
    for name, r in rows.items():
        assert r["meta"]["group"] == dra.ROWS[name][0]
        assert r["meta"]["wall_s"] > 0 and len(r["meta"]["load_start"]) == 3 and r["meta"]["versions"]["numpy"]


def test_a_bad_only_name_is_refused_in_one_line_before_any_run(dra, capsys, monkeypatch):
    ran = []
    monkeypatch.setattr(dra, "ROWS", {k: (g, lambda: ran.append(1)) for k, (g, _) in dra.ROWS.items()})
    with pytest.raises(SystemExit) as e:
        dra.main(["--only", "lorenz", "--only", "no_such_row"])
    assert e.value.code == 2 and not ran
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "no_such_row" in err and "lorenz" in err and "twin_bias_200" in err
