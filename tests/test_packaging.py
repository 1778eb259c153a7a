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


def _lock() -> dict[str, str]:
    """scripts/constraints.txt as {normalised name: version}."""
    out = {}
    for line in (ROOT / "scripts" / "constraints.txt").read_text().splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            name, _, version = line.partition("==")
            assert version, f"every line of the lock pins one version: {line!r}"
            out[re.sub(r"[-_.]+", "-", name).lower()] = version
    return out


def test_the_lock_pins_every_dependency_within_pyprojects_ranges():
    """The set-up installs from the lock: it must name each requirement, at a version the range admits."""
    from packaging.requirements import Requirement

    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())
    lock = _lock()
    reqs = [*cfg["project"]["dependencies"], *cfg["project"]["optional-dependencies"]["dev"],
            *cfg["build-system"]["requires"], "pip"]
    for text in reqs:
        req = Requirement(text)
        name = re.sub(r"[-_.]+", "-", req.name).lower()
        assert name in lock, f"{req.name} is not in scripts/constraints.txt: run scripts/update-lock.sh"
        assert req.specifier.contains(lock[name], prereleases=True), \
            f"the lock's {req.name}=={lock[name]} is outside pyproject's {req.specifier}"
    for extra in (e for r in reqs for e in Requirement(r).extras):
        assert extra in {"distributed"}, extra  # dask[distributed]: its packages are pinned too
    assert "distributed" in lock


def test_setup_installs_from_the_lock_and_reinstalls_when_it_changes():
    text = (ROOT / "scripts" / "setup.sh").read_text()
    assert "-c \"$LOCK\"" in text and "LOCK=scripts/constraints.txt" in text
    assert 'cat pyproject.toml "$LOCK"' in text  # the stamp covers both files
    assert "--no-build-isolation" in text


def test_every_model_file_is_package_data_and_found_by_model_path():
    """What the wheel carries (tests/test_wheel.py builds it under `slow`): every file of models/."""
    import fnmatch

    import linkage

    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())
    patterns = cfg["tool"]["setuptools"]["package-data"]["linkage"]
    assert (ROOT / "linkage" / "models").resolve() == (ROOT / "models").resolve()
    files = [p.relative_to(ROOT).as_posix() for p in (ROOT / "models").rglob("*") if p.is_file()]
    assert files
    for f in files:
        assert any(fnmatch.fnmatch(f, pat) for pat in patterns), f"{f} is not package data"
    assert linkage.model_path() == ROOT / "linkage" / "models" / "triple_linkage" / "scene.xml"
    with pytest.raises(FileNotFoundError, match=r"scene\.xml"):
        linkage.model_path("nope.xml")
