"""The comparison study's generated tables (scripts/docnumbers_compare.py) follow their results file.

The input is ``tests/data/compare_smoke.json``: the output of the study at the smoke preset
(``run_paper_study(preset="smoke")``, one r, short runs), not the full study's numbers; the test
checks the generators, ``tests/test_docnumbers.py`` checks the real tables against the real file.
"""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "tests" / "data" / "compare_smoke.json"


@pytest.fixture(scope="module")
def dc(script):
    return script("docnumbers_compare")


@pytest.fixture(scope="module")
def smoke() -> dict:
    return json.loads(SMOKE.read_text())


def _folder(tmp_path: Path, data: dict) -> Path:
    (tmp_path / "compare_full.json").write_text(json.dumps(data))
    return tmp_path


def _render_all(dc, folder: Path) -> dict[str, str]:
    return {name: fn(folder) for name, fn in dc.GENERATORS.items()}


def test_the_fixture_is_the_smoke_preset(smoke):
    assert {c["preset"] for c in smoke["cases"]} == {"smoke"}


def test_every_generator_renders_a_block(dc, smoke, tmp_path):
    out = _render_all(dc, _folder(tmp_path, smoke))
    assert set(out) == {n for n in dc.GENERATORS if n.startswith("compare-")} == set(dc.GENERATORS)
    for name, text in out.items():
        assert text.endswith("\n") and not text.endswith("\n\n"), name
        assert "nan" not in text.lower().replace("nanosecond", ""), name
        assert "<!--" not in text, name
    labels = [lab for c in smoke["cases"] for lab in c["models"]]
    assert all(lab in out["compare-statistics"] for lab in labels)
    assert all(k in out["compare-verdicts"] for c in smoke["cases"] for k in c["comparisons"])
    for c in smoke["cases"]:
        for study in c["convergence"]:
            assert f"`{study}`" in out["compare-convergence"]


def test_the_statistics_carry_their_error_bars(dc, smoke, tmp_path):
    text = dc.statistics(_folder(tmp_path, smoke))
    m = smoke["cases"][0]["models"]["hinge"]["lambda1"]
    assert dc.pm(m["value"], m["err"]) in text
    rows = [r for r in text.splitlines() if r.startswith("|") and "±" in r]
    assert rows and all(r.count("±") >= 7 or "no error bar" in r for r in rows)


def _edit_lambda1(d):
    c = d["cases"][0]
    lab = next(k for k in c["models"] if k.startswith("twin"))
    c["models"][lab]["lambda1"]["value"] += 0.0123


def _edit_order(d):
    d["cases"][0]["convergence"]["solref"]["order"] += 0.137


def _edit_verdict(d):
    c = d["cases"][-1]
    key = next(k for k in c["comparisons"] if k.startswith("twin") and k.endswith("hinge"))
    c["comparisons"][key]["agree"] = not c["comparisons"][key]["agree"]
    c["comparisons"][key]["rejected"] = [] if c["comparisons"][key]["agree"] else ["lambda4"]


def _edit_time(d):
    tt = d["cases"][0]["trajectory"]["time_to_tol"]
    key = next(iter(tt))
    tol = next(iter(tt[key]))
    tt[key][tol] = 1.234 if tt[key][tol] is None else tt[key][tol] + 0.5


def _edit_prefactor(d):
    d["cases"][0]["convergence"]["solref"]["prefactor"] *= 1.5


def _edit_w_std(d):
    c = next(c for c in d["cases"] if c["case"]["torque"] == "energy")
    lab = next(k for k in c["models"] if k.startswith("twin"))
    c["models"][lab]["W_std"]["value"] *= 3.0


def _edit_r_match(d):
    fam = d["cases"][0]["r_dependence"]["exact"]
    fam["r_match"] = None if fam["r_match"] is not None else fam["r"][0]


def _edit_wasserstein(d):
    c = d["cases"][0]
    key = next(k for k in c["comparisons"] if k.startswith("exact") and k.endswith("hinge"))
    c["comparisons"][key]["tests"]["hist_cos_theta1"]["wasserstein"] += 0.5


def _edit_softness(d):
    c = next(c for c in d["cases"] if "softness" in c)
    c["softness"]["points"][0]["phi_min"] = 0.001


def _edit_tau_break(d):
    c = next(c for c in d["cases"] if "softness" in c)
    c["softness"]["answer"]["tau_break"] = 1.0


def _edit_softness_verdict(d):
    c = next(c for c in d["cases"] if "softness" in c)
    c["verdicts"]["softness"] = "hyperbolicity breaks as the closure softens (first angle below 0.05 rad at tau = 1)"


@pytest.mark.parametrize(("edit", "blocks"), [
    (_edit_lambda1, {"compare-statistics", "compare-readme"}),
    (_edit_order, {"compare-convergence", "compare-readme", "compare-leak"}),
    (_edit_verdict, {"compare-verdicts", "compare-readme"}),
    (_edit_time, {"compare-trajectory"}),
    (_edit_prefactor, {"compare-convergence", "compare-leak"}),
    (_edit_w_std, {"compare-statistics", "compare-energy-law"}),
    (_edit_r_match, {"compare-rdependence"}),
    (_edit_wasserstein, {"compare-rdependence"}),
    (_edit_softness, {"compare-softness"}),
    (_edit_tau_break, {"compare-softness"}),
    (_edit_softness_verdict, {"compare-softness", "compare-readme-softness"}),
])
def test_an_edited_number_changes_its_blocks(dc, smoke, tmp_path, edit, blocks):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    before = _render_all(dc, _folder(tmp_path / "a", smoke))
    data = copy.deepcopy(smoke)
    edit(data)
    after = _render_all(dc, _folder(tmp_path / "b", data))
    changed = {k for k in before if before[k] != after[k]}
    assert blocks <= changed, f"{edit.__name__}: expected {blocks} to change, changed {changed}"


@pytest.mark.parametrize("part", ["trajectory", "convergence", "models", "comparisons", "r_dependence"])
def test_a_file_without_a_part_names_the_command(dc, smoke, tmp_path, part):
    data = copy.deepcopy(smoke)
    del data["cases"][0][part]
    folder = _folder(tmp_path, data)
    failed = []
    for name, fn in dc.GENERATORS.items():
        try:
            fn(folder)
        except ValueError as e:
            assert "linkage compare --paper --full" in str(e) and repr(part) in str(e), str(e)
            failed.append(name)
    assert failed, f"no generator needs {part!r}"


def test_a_file_without_softness_names_the_command(dc, smoke, tmp_path):
    data = copy.deepcopy(smoke)
    for c in data["cases"]:
        c.pop("softness", None)
    for fn in (dc.softness, dc.softness_verdicts):
        with pytest.raises(ValueError, match=re.escape("linkage compare --paper --full")):
            fn(_folder(tmp_path, data))


def test_a_missing_file_names_the_command(dc, tmp_path):
    with pytest.raises(FileNotFoundError, match=re.escape("linkage compare --paper --full")):
        dc.trajectory(tmp_path)


def test_the_rounding_is_docnumbers_pm(dc):
    assert dc.pm(0.70996, 0.0070957) == "0.7100 ± 0.0071"
    assert dc.val({"value": 1.04e-6, "err": 0.03e-6}) == "(1.040 ± 0.030)e−6"
    assert dc.val({"value": 0.04, "err": 2e-15}) == "0.0400 ± 2e−15"
    assert dc.val({"value": 0.1385, "err": 0.0012}) == "0.1385 ± 0.0012"


def test_docnumbers_loads_the_generators_and_reads_its_results_folder(smoke, tmp_path, monkeypatch, script):
    dn = script("docnumbers", "docnumbers_t")
    monkeypatch.setattr(dn, "RESULTS", _folder(tmp_path, smoke))
    text = "<!-- numbers:compare-verdicts -->\nstale\n<!-- /numbers:compare-verdicts -->"
    new, changed = dn.render(text)
    assert changed == ["compare-verdicts"] and "stale" not in new
    assert dn.render(new)[1] == []


def _two_r(smoke: dict) -> dict:
    """The smoke file with every r = 0.1 entry copied to r = 0.05 (values scaled): the full study's shape."""
    def relabel(x):
        if isinstance(x, dict):
            return {relabel(k): relabel(v) for k, v in x.items()}
        if isinstance(x, list):
            return [relabel(v) for v in x]
        if isinstance(x, str):
            return x.replace("r=0.1", "r=0.05")
        return x

    def scale(x, f):
        if isinstance(x, dict):
            return {k: scale(v, f) if k != "r" else v for k, v in x.items()}
        if isinstance(x, list):
            return [scale(v, f) for v in x]
        return x * f if isinstance(x, float) else x

    data = copy.deepcopy(smoke)
    for c in data["cases"]:
        for part in ("models", "comparisons"):
            c[part].update({relabel(k): scale(relabel(v), 0.25) for k, v in list(c[part].items()) if "r=0.1" in k})
        for k in ("models",):
            for lab, m in c[k].items():
                if "r=0.05" in lab:
                    m["W_mean"] = c[k][lab.replace("r=0.05", "r=0.1")]["W_mean"]
                    m["spec"]["r"] = 0.05
        tr = c["trajectory"]
        for sub in ("time_to_tol", "distance_at_0", "distance_at_10"):
            tr[sub].update({relabel(k): scale(v, 0.25) for k, v in list(tr[sub].items()) if "r=0.1" in k})
        for d in c["r_dependence"].values():
            d["r"] = [0.05, *d["r"]]
    return data


def test_every_r_of_the_file_is_shown(dc, smoke, tmp_path):
    out = _render_all(dc, _folder(tmp_path, _two_r(smoke)))
    assert "| 0.1 / 0.05 |" in out["compare-trajectory"]
    assert "twin r=0.05" in out["compare-statistics"] and "twin r=0.05 vs hinge" in out["compare-verdicts"]
    rd = [r for r in out["compare-rdependence"].splitlines() if "| exact |" in r]
    assert rd and all("0.1 / 0.05" in r and r.count(" / ") >= 2 for r in rd)
    # std W / W scaled by 1/4 for r halved: the log-log slope in r is 2
    rows = [r for r in out["compare-energy-law"].splitlines() if "| twin |" in r]
    assert rows and all(r.split(" | ")[4] == "2.00" for r in rows), rows


def test_the_softness_series_are_condensed(dc, smoke, tmp_path):
    """Hyperbolic runs of a series become one row of ranges, a point below the threshold a bold row."""
    data = copy.deepcopy(smoke)
    c = next(c for c in data["cases"] if "softness" in c)
    pts = c["softness"]["points"]
    cal = [{**copy.deepcopy(p), "series": "calibrated", "tau": t} for t, p in zip((0.1, 0.3, 1.0, 3.0, 5.0), pts * 5)]
    cal[2]["phi_min"] = 0.01
    c["softness"]["points"] = pts + cal
    c["softness"]["failed"] = [{"solref": [10.0, 1.0], "series": "damped", "error": "loops came apart"}]
    text = dc.softness(_folder(tmp_path, data))
    rows = [r for r in text.splitlines() if r.startswith(f"| {dc.title(c['case'])} | calibrated")]
    assert [r.split(" | ")[2] for r in rows] == ["0.1 … 0.3 (2 points)", "1", "3 … 5 (2 points)"]
    assert "**0.010**" in rows[1]
    assert "solref [10.0, 1.0] (damped): the loops came apart" in text


def test_null_numbers_of_strict_json_render_as_missing(dc, smoke, tmp_path):
    """The CLI's --json writes NaN as null: such a number is shown as missing, not as a crash."""
    data = copy.deepcopy(smoke)
    c = data["cases"][0]
    lab = next(k for k in c["models"] if k.startswith("twin"))
    c["models"][lab]["lambda2"]["err"] = None
    c["models"][lab]["W_std"]["err"] = None
    c["convergence"]["solref"]["pairwise"][0] = None
    c["convergence"]["timestep_tied"]["prefactor"] = None
    out = _render_all(dc, _folder(tmp_path, data))
    assert "(no error bar)" in out["compare-statistics"] and "(no error bar)" in out["compare-energy-law"]
    assert "—" in out["compare-leak"]
