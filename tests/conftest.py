"""Shared test helpers: the repository's scripts (``scripts/*.py``, not a package) loaded as modules."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def load_script(name: str, as_name: str | None = None, folder: str = "scripts"):
    """``FOLDER/NAME.py`` (``scripts/`` or ``bench/``) executed as a fresh module called ``as_name`` (default ``name``)."""
    spec = importlib.util.spec_from_file_location(as_name or name, ROOT / folder / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="session")
def script():
    """:func:`load_script` as a fixture: ``script("docnumbers")`` is the module of scripts/docnumbers.py."""
    return load_script
