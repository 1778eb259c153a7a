"""linkage compare: one JSON object with --json, figures and summary with --out, resume from the cache."""

from __future__ import annotations

import json
import re
from pathlib import Path

from linkage.cli.main import main
from linkage.compare.convergence import STUDIES


def test_compare_json_out_and_resume(tmp_path, capsys):
    out = tmp_path / "cmp"
    argv = ["compare", "--torque", "self", "--mu", "0.06", "--preset", "smoke", "--parts",
            "trajectory,convergence", "--out", str(out), "--json", "--quiet"]
    assert main(argv) == 0
    first = json.loads(capsys.readouterr().out)
    assert first["case"] == {"torque": "self", "mu": 0.06, "nu": 1.5}
    assert set(first["convergence"]) == set(STUDIES) >= {"solref", "solref_calibrated", "rod_mass", "timestep",
                                                         "timestep_tied", "r"}
    assert first["cache"]["misses"] > 0
    assert (out / "summary.md").is_file() and (out / "compare_convergence.png").is_file()
    # the summary shows the two figures these parts write, and names none that were not written
    written = sorted(p.name for p in out.glob("compare_*.png"))
    assert written == ["compare_convergence.png", "compare_trajectory.png"]
    summary = (out / "summary.md").read_text()
    assert sorted(set(re.findall(r"compare_\w+\.png", summary))) == written
    assert all(f"![{Path(f).stem}]({f})" in summary for f in written)
    assert "law (18), μ = 0.06, ν = 1.5" in summary
    assert main(argv) == 0
    second = json.loads(capsys.readouterr().out)
    assert second["cache"]["misses"] == 0 and second["cache"]["hits"] == first["cache"]["misses"]
    assert second["convergence"]["r"]["order"] == first["convergence"]["r"]["order"]


def test_compare_bad_input(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert main(["compare", "--mu", "-1", "--preset", "smoke", "--json"]) == 2
    assert "mu" in capsys.readouterr().err
    assert main(["compare", "--parts", "nope", "--json"]) == 2
    assert "parts" in capsys.readouterr().err
    assert main(["compare", "--workers", "0", "--paper", "--json"]) == 2
    assert "--workers must be >= 1" in capsys.readouterr().err
    assert main(["compare", "--workers", "2", "--json"]) == 2
    assert "--paper" in capsys.readouterr().err
