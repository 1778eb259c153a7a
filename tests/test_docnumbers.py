"""The generated numbers of the README and the docs agree with the results files they come from."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def dn(script):
    return script("docnumbers")


def test_every_generated_block_matches_its_results(dn):
    stale = []
    for doc in dn.DOCUMENTS:
        path = ROOT / doc
        if path.is_file():
            _, changed = dn.render(path.read_text())
            stale += [f"{doc}: {c}" for c in changed]
    assert not stale, f"run `.venv/bin/python scripts/docnumbers.py --write`: {stale}"


def test_every_generator_has_a_block(dn):
    unused = [k for k, docs in dn.blocks_used().items() if not docs]
    assert not unused, f"generators without a block in {dn.DOCUMENTS}: {unused}"


def test_a_changed_result_shows_in_its_table(dn, tmp_path, monkeypatch):
    """Edit one number of the results file: the README's table no longer matches."""
    shutil.copytree(dn.RESULTS, tmp_path / "results")
    path = tmp_path / "results" / "report_quick.json"
    data = json.loads(path.read_text())
    data["numbers"]["lyap_stated"]["geodesic"]["kappa"] += 0.05
    path.write_text(json.dumps(data))
    monkeypatch.setattr(dn, "RESULTS", tmp_path / "results")
    _, changed = dn.render((ROOT / "README.md").read_text())
    assert "report-findings" in changed


def test_error_bars_are_rounded_to_two_significant_digits(dn):
    assert dn.pm(0.70996, 0.0070957) == "0.7100 ± 0.0071"
    assert dn.pm(0.146, 0.0016, 3) == "0.146 ± 0.002"
    assert dn.pm(-0.24, 1.9e-13, 3) == "−0.240 ± 2e−13"
    assert dn.pm(-3.4e-6, 1.3e-5, 3) == "−3.4e−06 ± 1.3e−05"
    with pytest.raises(ValueError, match="error bar"):
        dn.pm(1.0, 0.0)
    with pytest.raises(ValueError, match="error bar"):
        dn.pm(1.0, float("nan"))


def test_an_incomplete_report_is_refused(dn, tmp_path):
    (tmp_path / "results.json").write_text(json.dumps({"complete": False}))
    with pytest.raises(SystemExit, match="incomplete"):
        dn.from_report(tmp_path)


def test_an_unknown_block_names_the_fix(dn):
    with pytest.raises(KeyError, match="add a generator"):
        dn.render("<!-- numbers:nope -->\n<!-- /numbers:nope -->")
