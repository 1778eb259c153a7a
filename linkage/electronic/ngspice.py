"""Running ngspice in batch mode: finding it, one independent process per run, its output and errors."""

from __future__ import annotations

import dataclasses
import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

#: Environment variable that names the ngspice executable (default: ``ngspice`` on PATH).
NGSPICE_ENV = "NGSPICE"
#: The one line printed when ngspice cannot be found.
INSTALL_HINT = ("ngspice is not installed (or not on PATH): install it with `apt-get install ngspice` "
                "(Debian/Ubuntu; the project's scripts/setup.sh does this as root), or set "
                f"{NGSPICE_ENV}=/path/to/ngspice")


class NgspiceNotFound(RuntimeError):
    """ngspice is missing; the message is one line saying how to install it."""


class NgspiceError(RuntimeError):
    """ngspice rejected the netlist or the run failed; the message names the setting to change."""


class TimestepTooSmall(NgspiceError):
    """ngspice stopped with 'timestep too small' (the tolerances or the start cannot be met)."""


def find_ngspice() -> str:
    """The ngspice executable (``$NGSPICE`` or ``ngspice`` on PATH); else :class:`NgspiceNotFound`."""
    given = os.environ.get(NGSPICE_ENV)
    exe = shutil.which(given) if given else shutil.which("ngspice")
    if exe is None:
        raise NgspiceNotFound(INSTALL_HINT if not given else
                              f"{NGSPICE_ENV}={given!r} is not an executable; " + INSTALL_HINT)
    return exe


def have_ngspice() -> bool:
    """True if :func:`find_ngspice` succeeds."""
    try:
        find_ngspice()
    except NgspiceNotFound:
        return False
    return True


def ngspice_version() -> str:
    """Ngspice's version line, e.g. ``'ngspice-39'``."""
    out = subprocess.run([find_ngspice(), "-v"], capture_output=True, text=True, timeout=30).stdout
    m = re.search(r"ngspice-\S+", out)
    return m.group(0) if m else out.strip().splitlines()[0] if out.strip() else "ngspice (unknown version)"


@dataclasses.dataclass
class NgspiceRun:
    """What one ngspice process returned.

    Attributes: ``outputs`` {file name: text} of the requested output files, ``log`` its stdout and
    stderr, ``wall_s`` wall-clock seconds, ``stats`` the counters of ``rusage all`` (``timepoints``,
    ``accepted``, ``rejected``, ``iterations``, ``analysis_s``), where printed.
    """

    outputs: dict[str, str]
    log: str
    wall_s: float
    stats: dict[str, float]


_STATS = {"Transient timepoints": "timepoints", "Accepted timepoints": "accepted",
          "Rejected timepoints": "rejected", "Transient iterations": "iterations",
          "Total analysis time (seconds)": "analysis_s"}
#: Lines of ngspice's log that mean the netlist was not accepted.
_REJECT = re.compile(r"(error|undefined parameter|cannot compute substitute|unknown subckt|"
                     r"could not find|no such|unable to find|fatal|unknown model|too few parameters)",
                     re.IGNORECASE)
_TIMESTEP = re.compile(r"timestep too small[^\n]*", re.IGNORECASE)


def _stats(log: str) -> dict[str, float]:
    out = {}
    for label, key in _STATS.items():
        m = re.search(re.escape(label) + r"\s*=\s*([-+0-9.eE]+)", log)
        if m:
            out[key] = float(m.group(1))
    return out


def run_ngspice(netlist: str, *, files: dict[str, str] | None = None, outputs: tuple[str, ...] = ("out.dat",),
                timeout: float | None = None, hint: str = "") -> NgspiceRun:
    """Run ``ngspice -b -n netlist.cir`` in a fresh temporary folder (removed afterwards).

    ``files``: further files written beside the netlist (e.g. the element library it includes);
    ``outputs``: files the run must produce (read back as text). ``hint``: appended to errors (the
    settings of this run that a user would change). Raises :class:`NgspiceNotFound`,
    :class:`TimestepTooSmall` (names ``reltol``/``tmax`` to change), :class:`NgspiceError` (the
    netlist rejected: the first offending lines of the log) or ``TimeoutError``.
    """
    exe = find_ngspice()
    with tempfile.TemporaryDirectory(prefix="linkage-ngspice-") as tmp:
        folder = Path(tmp)
        (folder / "netlist.cir").write_text(netlist)
        for name, text in (files or {}).items():
            (folder / name).write_text(text)
        t0 = time.perf_counter()
        try:
            proc = subprocess.run([exe, "-b", "-n", "netlist.cir"], cwd=folder, capture_output=True,
                                  text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise TimeoutError(f"ngspice ran longer than {timeout:g} s and was stopped (its steps fell far "
                               "below tmax: is the circuit out of its working range?); shorten the run or "
                               f"raise the timeout{hint}") from None
        wall = time.perf_counter() - t0
        log = proc.stdout + proc.stderr
        got = {name: (folder / name).read_text() for name in outputs if (folder / name).is_file()}
    m = _TIMESTEP.search(log)
    if m:
        raise TimestepTooSmall(f"ngspice stopped: {m.group(0).strip()}. The tolerances cannot be met "
                               "at the smallest step: raise reltol (or abstol/vntol), or start from a "
                               f"state on the attractor{hint}")
    missing = [n for n in outputs if n not in got or not got[n].strip()]
    if proc.returncode != 0 or missing:
        lines = [ln.strip() for ln in log.splitlines() if ln.strip() and not ln.startswith(" Reference value")]
        bad = [ln for ln in lines if _REJECT.search(ln)]
        what = "; ".join(dict.fromkeys(bad))[:600] or " / ".join(lines[-6:])[-600:] or "no output"
        raise NgspiceError(f"ngspice did not complete the run (exit status {proc.returncode}, "
                           f"missing {', '.join(missing) or 'nothing'}): {what}{hint}")
    return NgspiceRun(got, log, wall, _stats(log))


def read_wrdata(text: str) -> tuple[list[str], np.ndarray]:
    """Parse a ``wrdata`` file written with ``wr_singlescale`` and ``wr_vecnames``: (names, (m, k) array).

    The first column is the scale (``time``, or the swept source of a ``.dc``).
    """
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if not lines:
        raise NgspiceError("ngspice wrote an empty data file")
    names = lines[0].split()
    try:
        data = np.array([[float(v) for v in ln.split()] for ln in lines[1:]], dtype=float)
    except ValueError as exc:
        raise NgspiceError(f"unreadable ngspice data file ({exc})") from None
    if data.ndim != 2 or data.shape[1] != len(names):
        raise NgspiceError(f"ngspice data file: {len(names)} names but rows of shape {data.shape[1:]}")
    return names, data
