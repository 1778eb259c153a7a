"""analysis/ must not depend on mujoco or linkage: neither in its source nor at import time."""

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FORBIDDEN = ("mujoco", "linkage")


def test_no_module_of_analysis_imports_mujoco_or_linkage():
    files = sorted((ROOT / "analysis").rglob("*.py"))
    assert len(files) >= 8
    bad = []
    for f in files:
        for node in ast.walk(ast.parse(f.read_text(), filename=str(f))):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            elif isinstance(node, ast.Call) and getattr(node.func, "id", None) == "__import__":
                names = [a.value for a in node.args[:1] if isinstance(a, ast.Constant)]
            elif (isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "import_module"):
                names = [a.value for a in node.args[:1] if isinstance(a, ast.Constant)]
            bad += [f"{f.name}: {n}" for n in names if str(n).split(".")[0] in FORBIDDEN]
    assert not bad, bad


def _loaded(setup: str, names: str) -> str:
    """Run ``setup`` in a fresh interpreter; the comma-joined loaded modules that ``names`` (an expression) selects."""
    code = f"import sys\n{setup}\nprint(','.join({names}))\n"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    return out.stdout.strip()


def test_importing_analysis_loads_neither_mujoco_nor_linkage():
    bad = _loaded("import analysis, analysis.lyapunov, analysis.angles, analysis.clv, analysis.floquet, "
                  "analysis.stats, analysis.spectra, analysis.tangent",
                  "m for m in sys.modules if m.split('.')[0] in ('mujoco', 'linkage')")
    assert bad == "", f"analysis imported {bad}"


def test_importing_analysis_and_building_the_cli_leave_scipy_submodules_for_later():
    # scipy.signal/optimize/stats cost ~1 s at import: they load when a tool that needs them runs
    heavy = _loaded("import analysis\nfrom linkage.cli.main import build_parser\nbuild_parser()",
                    "m for m in ('scipy.signal', 'scipy.optimize', 'scipy.stats') if m in sys.modules")
    assert heavy == "", f"loaded at import: {heavy}"
