"""Packaging, set-up and command-line skeleton: what a fresh user touches first."""

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from linkage.cli.main import SUBCOMMANDS, build_parser, main

ROOT = Path(__file__).resolve().parents[1]


def test_pyproject_declares_packages_script_and_slow_marker():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert cfg["project"]["scripts"]["linkage"] == "linkage.cli.main:main"
    assert set(cfg["tool"]["setuptools"]["packages"]["find"]["include"]) >= {"linkage*", "analysis*"}
    deps = " ".join(cfg["project"]["dependencies"])
    for core in ("mujoco", "numpy", "scipy", "matplotlib", "mediapy"):
        assert core in deps
    assert "not slow" in cfg["tool"]["pytest"]["ini_options"]["addopts"]
    assert any(m.startswith("slow:") for m in cfg["tool"]["pytest"]["ini_options"]["markers"])


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```(?:bash|sh)\n(.*?)```", readme, flags=re.S)
    commands = [ln.strip() for b in blocks for ln in b.splitlines() if ln.strip() and not ln.startswith("#")]
    assert len(commands) >= 3, "README must open with the set-up+main-job and set-up+tests commands"
    ci = (ROOT / ".ci" / "run").read_text()
    assert commands[1] in ci, f"the README's test command {commands[1]!r} must be what .ci/run runs"
    assert "report" in commands[0]
    assert "slow" in commands[2]


def test_help_lists_every_subcommand(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in SUBCOMMANDS:
        assert name in out


def test_every_subcommand_has_help_and_json_where_it_computes():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, sp in sub.choices.items():
        flags = {o for a in sp._actions for o in a.option_strings}
        assert "--help" in flags, name
        if name in {"simulate", "lyapunov", "angles", "compare", "sweep", "geometry"}:
            assert "--json" in flags, f"{name} computes numbers and must take --json"


def test_console_script_runs_in_a_subprocess():
    out = subprocess.run([sys.executable, "-m", "linkage.cli.main", "--help"], capture_output=True,
                         text=True, check=True, cwd=ROOT).stdout
    assert "usage: linkage" in out


def test_unknown_system_is_a_clear_error():
    from linkage.registry import make_system

    with pytest.raises(ValueError, match="unknown system 'foo'"):
        make_system("foo")
    with pytest.raises(ValueError, match="unknown torque law"):
        make_system("hinge", torque="bogus")
