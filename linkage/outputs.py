"""Output files: paths checked before a run, atomic writes, the versions a result records, step-count text.

Every command and layer that writes a file checks its path here first (so a bad path ends in one
clear error before any computation) and writes through :func:`atomic_path` (so a failed run leaves
no partial file). Imports nothing of the project.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path


class OutputPathError(ValueError):
    """An output path that cannot be written (named by its option, with how to fix it)."""


def steps_text(n: float) -> str:
    """A step count for messages and bars: ``5,000`` below a million, ``1.2e+07`` above."""
    return f"{n:,.0f}" if n < 1e6 else f"{n:.3g}"


def _first_existing(p: Path) -> Path:
    """``p`` or its nearest ancestor that exists (``.`` at the latest)."""
    while not p.exists() and p != p.parent:
        if not str(p.parent) or str(p.parent) == ".":
            return Path(".")
        p = p.parent
    return p


def check_output_file(path: str | os.PathLike | None, option: str, *,
                      suffixes: tuple[str, ...] | None = None) -> Path | None:
    """Check an output file before anything is computed; returns it as a Path (None stays None).

    The name must end in one of ``suffixes`` (if given), must not be a folder, and its folder
    must exist, be a folder (not a regular file) and be writable; an existing file must be
    writable. Raises :class:`OutputPathError` naming ``option`` and saying how to fix it.
    """
    if path is None:
        return None
    text = str(path)
    p = Path(text).expanduser()
    if not text.strip():
        raise OutputPathError(f"{option}: empty file name; give e.g. {option} result{(suffixes or ('',))[0]}")
    if p.is_dir():
        raise OutputPathError(f"{option} {text!r} is a folder; give a file name in it, e.g. "
                              f"{str(p / ('result' + (suffixes or ('',))[0]))!r}")
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise OutputPathError(f"{option} must name a file ending in {' or '.join(suffixes)}, "
                              f"got {text!r}")
    parent = p.parent
    found = _first_existing(parent)
    if not found.is_dir():
        raise OutputPathError(f"{option} {text!r}: {str(found)!r} is a file, not a folder; choose "
                              "another path")
    if found != parent and parent.resolve() != found.resolve():
        raise OutputPathError(f"{option} {text!r}: folder {str(parent)!r} does not exist; create it "
                              f"first (mkdir -p {parent})")
    if not os.access(found, os.W_OK | os.X_OK):
        raise OutputPathError(f"{option} {text!r}: folder {str(found)!r} is not writable; choose "
                              "another folder")
    if p.exists() and not os.access(p, os.W_OK):
        raise OutputPathError(f"{option} {text!r}: the file exists and is not writable")
    return p


def check_output_folder(path: str | os.PathLike | None, option: str) -> Path | None:
    """Check an output folder (created later if missing) before anything is computed.

    It must be a folder if it exists; else its nearest existing ancestor must be a writable
    folder. Raises :class:`OutputPathError` naming ``option``; None stays None.
    """
    if path is None:
        return None
    text = str(path)
    if not text.strip():
        raise OutputPathError(f"{option}: empty folder name; give e.g. {option} out")
    p = Path(text).expanduser()
    if p.exists():
        if not p.is_dir():
            raise OutputPathError(f"{option} {text!r} is a file, not a folder; give a folder name")
        found = p
    else:
        found = _first_existing(p)
        if not found.is_dir():
            raise OutputPathError(f"{option} {text!r}: {str(found)!r} is a file, not a folder; "
                                  "choose another path")
    if not os.access(found, os.W_OK | os.X_OK):
        raise OutputPathError(f"{option} {text!r}: folder {str(found)!r} is not writable; choose "
                              "another folder")
    return p


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary name for ``path`` in its folder (same suffix), to write ``path`` atomically.

    It is renamed onto ``path`` when the block succeeds and deleted when it fails: readers see the
    old file or the whole new one.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


#: File types the figure options (``--plot``, ``--diagram``) write (matplotlib picks the format).
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


#: Distributions whose versions every result file records (besides Python).
VERSIONED = ("triple-linkage", "numpy", "scipy", "numba", "mujoco", "dask", "distributed")


def versions() -> dict[str, str]:
    """Versions of Python and of :data:`VERSIONED` in this process (``"absent"`` if not installed)."""
    import importlib.metadata
    import platform

    out = {"python": platform.python_version()}
    for name in VERSIONED:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "absent"
    return out
