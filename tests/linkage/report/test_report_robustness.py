"""The report's section "Rough in steel": it runs the study's preset, writes its figures and states its fractions with intervals."""

from __future__ import annotations

import json

from linkage.report.build import build_report
from linkage.report.sections import robustness as RS
from linkage.robustness.study import PRESETS


def test_every_resolution_has_a_preset_and_the_full_one_is_largest():
    assert set(RS.PRESET_OF) == {"tiny", "quick", "full"}
    n = [PRESETS[RS.PRESET_OF[k]].samples for k in ("tiny", "quick", "full")]
    assert n == sorted(n) and n[0] < n[-1]


def test_the_section_runs_and_states_its_fractions(tmp_path):
    out = tmp_path / "rep"
    build_report(out, resolution_name="tiny", only=["robustness"], video=False, progress=False)
    res = json.loads((out / "results.json").read_text())
    sec = {s["key"]: s for s in res["sections"]}["robustness"]
    assert sec["status"] == "ok", sec
    for name in ("robustness_q001", "robustness_families"):
        assert (out / "figures" / f"{name}.png").is_file() and (out / "figures" / f"{name}.svg").is_file()
    page = (out / "index.md").read_text()
    assert "Rough in steel" in page and "hyperbolic fraction (95 % CI)" in page
    mc = res["numbers"]["robustness_mc"]
    s = next(iter(mc.values()))
    assert s["samples"] == PRESETS["tiny"].samples
    assert 0 <= s["ci_low"] <= s["fraction_hyperbolic"] <= s["ci_high"] <= 1
