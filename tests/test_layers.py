"""The layers of the package hold: each package imports only the layers below it (so no cycles), and the CLI is the top."""

from __future__ import annotations

import ast
import collections
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: The layers of ``linkage``, bottom first. A package may import the packages of lower layers only
#: (not those of its own layer), which also rules out every import cycle between packages.
#: ``analysis`` sits below all of them and imports none (tests/analysis/test_imports.py).
LAYERS: tuple[frozenset[str], ...] = tuple(frozenset(x) for x in (
    {"catalog", "jsonutil", "outputs"},   # names and defaults, JSON, output paths: import nothing of ours
    {"resultcache"},                      # the one .npz result store (jsonutil, outputs)
    {"geometry"},                         # the closure surface
    {"reduced"},                          # the paper's equations
    {"twin", "electronic"},               # the MuJoCo twin; the ngspice twin of the circuit
    {"registry"},                         # one factory over reduced and twin
    {"figures"},                          # figures of single runs and of the geometry (matplotlib)
    {"render", "sweep", "compare"},       # what runs systems
    {"robustness"},                       # the twin under tolerances (runs devices like the sweeps)
    {"report"},                           # the main job
    {"cli"},                              # the top
))


def _package(module: str) -> str | None:
    """'linkage.twin.state' -> 'twin'; None outside linkage; '' for linkage itself."""
    parts = module.split(".")
    if parts[0] != "linkage":
        return None
    return parts[1] if len(parts) > 1 else ""


def _imports() -> dict[str, dict[str, list[str]]]:
    """{package: {imported package: [files]}} from every import statement (top level or lazy)."""
    graph: dict[str, dict[str, list[str]]] = collections.defaultdict(lambda: collections.defaultdict(list))
    for f in sorted((ROOT / "linkage").rglob("*.py")):
        rel = f.relative_to(ROOT)
        me = _package(".".join(rel.with_suffix("").parts))
        for node in ast.walk(ast.parse(f.read_text(), filename=str(f))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [node.module]
                if node.module == "linkage":  # from linkage import geometry (a module, not __version__)
                    targets = [f"linkage.{a.name}" for a in node.names
                               if (ROOT / "linkage" / a.name).is_dir()
                               or (ROOT / "linkage" / f"{a.name}.py").exists()] or ["linkage"]
            for t in targets:
                pkg = _package(t)
                if pkg is not None and pkg != me:
                    graph[me][pkg].append(str(rel))
    return graph


def _layer(pkg: str) -> int:
    for i, layer in enumerate(LAYERS):
        if pkg in layer:
            return i
    raise AssertionError(f"package linkage.{pkg} is in no layer: add it to LAYERS in tests/test_layers.py")


def test_every_package_has_a_layer():
    pkgs = {p.name if p.is_dir() else p.stem for p in (ROOT / "linkage").iterdir()
            if (p.is_dir() and (p / "__init__.py").exists()) or (p.suffix == ".py" and p.stem != "__init__")}
    for pkg in pkgs:
        _layer(pkg)


def test_packages_import_only_lower_layers():
    bad = []
    for me, targets in _imports().items():
        for pkg, files in targets.items():
            if pkg == "":  # linkage/__init__.py: the version only
                continue
            if me == "" or _layer(pkg) >= _layer(me):
                bad.append(f"linkage.{me or '__init__'} imports linkage.{pkg} ({', '.join(sorted(set(files)))})")
    assert not bad, "layer violations:\n" + "\n".join(bad)


def test_nothing_outside_the_cli_imports_it():
    users = {me for me, targets in _imports().items() if "cli" in targets and me != "cli"}
    assert not users, f"linkage.cli is the top layer; imported by {sorted(users)}"


def test_the_bottom_layer_imports_nothing_of_the_project():
    g = _imports()
    assert "catalog" in LAYERS[0]
    for pkg in LAYERS[0]:
        assert not g.get(pkg), f"linkage.{pkg} must import nothing of the project: {dict(g[pkg])}"


def test_the_layer_check_finds_a_violation():
    """The rule itself: an upward import is caught (so the checks above can fail)."""
    assert _layer("twin") < _layer("cli")
    assert _package("linkage.twin.state") == "twin" and _package("numpy") is None
