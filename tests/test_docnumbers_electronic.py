"""The generated numbers of docs/electronic.md follow docs/results/electronic_checks.json and the Monte Carlo's file."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"


@pytest.fixture(scope="module")
def de(script):
    """The two plugins of docs/electronic.md, their generators in one table."""
    mod = script("docnumbers_electronic")
    mod.GENERATORS = {**mod.GENERATORS, **script("docnumbers_electronic_sections").GENERATORS}
    return mod


@pytest.fixture(scope="module")
def dr(script):
    return script("docresults_electronic")


@pytest.fixture
def results(tmp_path):
    """A copy of the results files this plugin reads."""
    out = tmp_path / "results"
    out.mkdir()
    for name in ("electronic_checks.json", "electronic_montecarlo.json"):
        shutil.copy(RESULTS / name, out / name)
    return out


def _edit(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def _parts(d: dict) -> dict:
    return d["parts"]


@pytest.mark.parametrize("block, change", [
    ("electronic-statistics", lambda d: _parts(d)["statistics"]["spice"]["W_mean"].__setitem__(0, 0.05)),
    ("electronic-statistics", lambda d: _parts(d)["statistics"]["comparison"].update(hist_G_chi2=99.0)),
    ("electronic-statistics-runs", lambda d: _parts(d)["statistics"]["meta"].update(wall_s=12345.0)),
    ("electronic-statistics-reading", lambda d: _parts(d)["statistics"]["circuit"]["W_mean"].__setitem__(0, 0.03)),
    ("electronic-statistics-reading", lambda d: _parts(d)["statistics"]["windows_27"]["G_std"].__setitem__(0, 0.001)),
    ("electronic-lyapunov", lambda d: _parts(d)["lyapunov"]["spice"].update(lambda1=0.2)),
    ("electronic-lyapunov", lambda d: _parts(d)["lyapunov"]["benettin"].update(lambda1_err=0.01)),
    ("electronic-variants", lambda d: _parts(d)["variants"]["variants"]["poly"].update(distance=1e-2)),
    ("electronic-variants", lambda d: _parts(d)["variants"]["variants"]["1pole_1MHz"]["stats"]["W_std"]
     .__setitem__(0, 0.009)),
    ("electronic-variants-reading", lambda d: _parts(d)["variants"]["variants"]["1pole_10MHz"].update(distance=1e-4)),
    ("electronic-sensitivity", lambda d: _parts(d)["sensitivity"]["sensitivities"].update(R10=0.5)),
    ("electronic-sensitivity-reading", lambda d: _parts(d)["sensitivity"]["sensitivities"].update(TEMP=-3.5)),
    ("electronic-designer", lambda d: _parts(d)["sensitivity"]["cubic"].update(dmu_dlnR1=-2.0)),
    ("electronic-elements", lambda d: _parts(d)["elements"]["netlist"]["pair"].update(mu=0.08)),
    ("electronic-elements", lambda d: _parts(d)["elements"].update(dmu_dT=-3.1)),
    ("electronic-dc", lambda d: _parts(d)["dc"]["checks"]["35"].update(formula_rel_dev=3e-15)),
    ("electronic-dc", lambda d: _parts(d)["dc"]["far"].update(rel_dev=0.04)),
    ("electronic-convergence", lambda d: _parts(d)["convergence"]["study"]["tmax_sweep"][2].update(err=2e-6)),
    ("electronic-convergence", lambda d: _parts(d)["convergence"]["study"]["reltol_sweep"][1][3].update(rejected=7)),
    ("electronic-convergence-reading", lambda d: _parts(d)["convergence"]["study"]["model"].update(ideal_vs_27=3e-9)),
    ("electronic-convergence-reading", lambda d: _parts(d)["convergence"]["study"]["reltol_sweep"][0][2]
     .update(err=9e-5)),
])
def test_a_changed_result_changes_its_block(de, results, block, change):
    before = de.GENERATORS[block](results)
    _edit(results / "electronic_checks.json", change)
    assert de.GENERATORS[block](results) != before


@pytest.mark.parametrize("block, change", [
    ("electronic-designer", lambda d: d["configs"]["rc5"]["summary"]["counts"].update({"chaotic, near the surface": 7})),
    ("electronic-sensitivity-reading", lambda d: d["configs"]["rc1"]["summary"]["mu_quantiles"].__setitem__(0, -0.9)),
    ("electronic-montecarlo-trimmed", lambda d: d["configs"]["rc5_trim"]["circuits"][0].update(rate=0.5)),
])
def test_a_changed_monte_carlo_changes_its_block(de, results, block, change):
    before = de.GENERATORS[block](results)
    _edit(results / "electronic_montecarlo.json", change)
    assert de.GENERATORS[block](results) != before


@pytest.mark.parametrize("block", sorted(
    ["electronic-statistics-runs", "electronic-statistics", "electronic-statistics-reading", "electronic-lyapunov",
     "electronic-variants", "electronic-variants-reading", "electronic-sensitivity",
     "electronic-sensitivity-reading", "electronic-designer", "electronic-montecarlo-trimmed",
     "electronic-elements", "electronic-dc", "electronic-convergence", "electronic-convergence-reading"]))
def test_each_block_renders_from_the_stored_file(de, block):
    text = de.GENERATORS[block](RESULTS)
    assert text.endswith("\n") and "nan" not in text.lower().split() and "None" not in text


def test_the_statistics_carry_error_bars_and_the_run_lengths(de):
    table = de.GENERATORS["electronic-statistics"](RESULTS)
    rows = [r for r in table.splitlines()[2:] if "histogram" not in r]
    assert all("±" in r for r in rows)
    runs = json.loads((RESULTS / "electronic_checks.json").read_text())["parts"]["statistics"]["runs"]
    assert f"{runs['T_spice']:g} τ" in de.GENERATORS["electronic-statistics-runs"](RESULTS)


def test_a_missing_part_names_the_option_that_computes_it(de, results):
    _edit(results / "electronic_checks.json", lambda d: d["parts"].pop("lyapunov"))
    with pytest.raises(KeyError, match=re.escape("docresults_electronic.py --only lyapunov")):
        de.GENERATORS["electronic-lyapunov"](results)


@pytest.mark.parametrize("block, command", [
    ("electronic-statistics", "docresults_electronic.py"),
    ("electronic-sensitivity", "docresults_electronic.py"),
    ("electronic-convergence", "docresults_electronic.py"),
])
def test_a_missing_results_file_names_the_command_that_writes_it(de, tmp_path, block, command):
    with pytest.raises(FileNotFoundError, match=re.escape(command)):
        de.GENERATORS[block](tmp_path)


def test_a_missing_monte_carlo_names_its_command(de, results):
    (results / "electronic_montecarlo.json").unlink()
    with pytest.raises(FileNotFoundError, match=re.escape("linkage.electronic montecarlo --study all")):
        de.GENERATORS["electronic-designer"](results)


def test_the_stored_sensitivities_are_those_of_26(dr):
    """The sensitivity part is (26) evaluated, not measured: recomputing it gives the stored values."""
    stored = json.loads((RESULTS / "electronic_checks.json").read_text())["parts"]["sensitivity"]
    now = dr.part_sensitivity()
    assert now["sensitivities"] == pytest.approx(stored["sensitivities"], rel=1e-6, abs=1e-9)
    assert now["cubic"]["dmu_dlnR1"] == pytest.approx(stored["cubic"]["dmu_dlnR1"], rel=1e-6)


def test_an_unknown_part_is_refused_before_any_work(dr, tmp_path):
    with pytest.raises(SystemExit, match="unknown part"):
        dr.run_parts(["nope"], tmp_path / "checks.json")
    assert not (tmp_path / "checks.json").exists()


@pytest.mark.parametrize("part, block", [("elements", "electronic-elements"), ("dc", "electronic-dc"),
                                         ("convergence", "electronic-convergence-reading")])
def test_a_missing_section_1_2_part_names_its_option(de, results, part, block):
    _edit(results / "electronic_checks.json", lambda d: d["parts"].pop(part))
    with pytest.raises(KeyError, match=re.escape(f"docresults_electronic.py --only {part}")):
        de.GENERATORS[block](results)


def _conv_rows(d: dict) -> tuple[list, list]:
    s = _parts(d)["convergence"]["study"]
    return s["tmax_sweep"], s["reltol_sweep"]


@pytest.mark.parametrize("change, what", [
    (lambda d: _conv_rows(d)[0][1].update(order_err=1.2), "the order in tmax is 2"),
    (lambda d: _conv_rows(d)[1][0][1].update(err=1e-6), "tightening reltol at the default tmax does not help"),
    (lambda d: _conv_rows(d)[0][3].update(timepoints=100), "the default is the cheapest setting"),
])
def test_a_conclusion_that_no_longer_holds_is_refused(de, results, change, what):
    """The reading's conclusions are checked on the stored numbers: new numbers that break one stop the check."""
    _edit(results / "electronic_checks.json", change)
    with pytest.raises(ValueError, match=re.escape(what)):
        de.GENERATORS["electronic-convergence-reading"](results)


def test_the_element_table_shows_both_elements_where_they_differ(de, results):
    _edit(results / "electronic_checks.json", lambda d: _parts(d)["elements"]["netlist"]["poly"].update(nu=1.75))
    assert "1.731563 (pair) / 1.750000 (polynomial)" in de.GENERATORS["electronic-elements"](results)


def test_the_stored_elements_are_those_of_26(dr):
    """The elements part is (26) evaluated, not measured: recomputing it gives the stored values."""
    stored = json.loads((RESULTS / "electronic_checks.json").read_text())["parts"]["elements"]
    now = dr.part_elements()
    for nle in ("pair", "poly"):
        assert now["netlist"][nle] == pytest.approx(stored["netlist"][nle], rel=1e-9)
    assert now["dmu_dT"] == pytest.approx(stored["dmu_dT"], rel=1e-6)
