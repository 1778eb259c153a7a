"""Shared parts of the fuzz suite: hypothesis profiles, the time budget, value strategies, the CLI runner.

The profiles (registered here, loaded by ``conftest.py``):

- ``default``: few examples, derandomized (the same examples on every run, so CI is reproducible),
  no example database (nothing is written into the checkout), no shrinking (a failing example is
  reported as drawn; shrinking would rerun slow failures many times), a deadline for a 2-core CI
  machine.
- ``slow``: the ``@pytest.mark.slow`` tests, many more examples, random, with shrinking.
- ``dev``: as ``default`` but random and with shrinking, to find and minimise failures by hand
  (``HYPOTHESIS_PROFILE=dev pytest tests/fuzz``).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import signal
import sys
import tempfile
import threading
import time
import traceback
import warnings
from dataclasses import dataclass, field
from datetime import timedelta
from pathlib import Path

from hypothesis import HealthCheck, Phase, settings
from hypothesis import strategies as st

_QUIET_CHECKS = [HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much,
                 HealthCheck.function_scoped_fixture]
settings.register_profile(
    "default", max_examples=20, deadline=timedelta(seconds=15), derandomize=True, database=None,
    phases=(Phase.explicit, Phase.generate), suppress_health_check=_QUIET_CHECKS, print_blob=False)
settings.register_profile(
    "slow", max_examples=1000, deadline=None, derandomize=False, database=None,
    suppress_health_check=_QUIET_CHECKS, print_blob=True)
settings.register_profile(
    "dev", parent=settings.get_profile("default"), derandomize=False,
    phases=(Phase.explicit, Phase.generate, Phase.shrink), print_blob=True)

#: Settings of the slow tests (``@SLOW`` under ``@pytest.mark.slow``), whatever profile is loaded.
SLOW = settings(settings.get_profile("slow"))


def examples(n: int) -> settings:
    """Settings of a default-suite test with ``n`` examples (the loaded profile's other settings)."""
    return settings(max_examples=n)


# --------------------------------------------------------------------------- time budget


class BudgetExceeded(BaseException):
    """A case ran past its time budget (a BaseException, so no ``except Exception`` swallows it)."""


@contextlib.contextmanager
def time_budget(seconds: float, what: str = "the case"):
    """Raise :class:`BudgetExceeded` in the block after ``seconds`` of wall time (SIGALRM).

    Python-level only: a compiled loop that never returns to the interpreter is caught by
    pytest-timeout instead. Restores an outer alarm (pytest-timeout's) afterwards.
    """
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        yield
        return

    def on_alarm(signum, frame):
        raise BudgetExceeded(f"{what} took more than {seconds:g} s")

    t0 = time.monotonic()
    old_handler = signal.signal(signal.SIGALRM, on_alarm)
    old_delay, old_interval = signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old_handler)
        if old_delay > 0:  # the outer alarm, less the time spent here
            signal.setitimer(signal.ITIMER_REAL, max(old_delay - (time.monotonic() - t0), 1e-3),
                             old_interval)


# --------------------------------------------------------------------------- values

NAN, INF = float("nan"), float("inf")
#: Numbers that are invalid or extreme for almost every parameter.
BAD_NUMBERS = (NAN, INF, -INF, -1.0, 0.0, -0.0, 1e300, -1e300, 1e-300, 5e-324, 1.7976931348623157e308)
#: Values of the wrong type.
WRONG_TYPES = ("0.1", "abc", "", None, True, False, [0.1], (1, 2), {}, b"1", complex(1, 1), object())


def bad_number():
    return st.sampled_from(BAD_NUMBERS)


def wrong_type():
    return st.sampled_from(WRONG_TYPES)


def anything(valid):
    """``valid`` (a strategy) mixed with extreme numbers and wrong types."""
    return st.one_of(valid, valid, bad_number(), wrong_type())


def is_finite_array(a) -> bool:
    import numpy as np

    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        return False
    return bool(np.all(np.isfinite(arr)))


def names_one_of(message: str, names) -> bool:
    """Whether ``message`` names one of ``names`` as a word (``rod_mass`` also as ``rod-mass``)."""
    for n in names:
        base = str(n).lstrip("-")
        for variant in {base, base.replace("_", "-"), base.replace("-", "_")}:
            if re.search(rf"(?<![\w-])(?:--)?{re.escape(variant)}(?![\w-])", message):
                return True
    return False


# --------------------------------------------------------------------------- the CLI runner

TRACEBACK = "Traceback (most recent call last)"


@dataclass
class CliRun:
    """What one in-process ``linkage`` call did."""

    argv: list[str]
    rc: int | None
    out: str
    err: str
    left: list[str]                 # paths (relative to the run's folder) that were not there before
    files: dict[str, bytes] = field(default_factory=dict)  # first bytes of the new files
    wall: float = 0.0
    timed_out: bool = False
    escaped: str = ""               # traceback of an exception that escaped main()

    def describe(self) -> str:
        return (f"linkage {' '.join(self.argv)}\n  rc={self.rc} wall={self.wall:.2f}s "
                f"timed_out={self.timed_out}\n  stdout: {self.out[-1500:]!r}\n  stderr: "
                f"{self.err[-1500:]!r}\n  left: {self.left}\n{self.escaped}")


class _FdCapture:
    """Capture what C code writes to the file descriptors 1 and 2 (MuJoCo's warnings, ffmpeg)."""

    def __init__(self):
        self._saved = {}
        self._files = {}

    def __enter__(self):
        for stream in (sys.__stdout__, sys.__stderr__):
            with contextlib.suppress(OSError, AttributeError, ValueError):
                stream.flush()
        for fd in (1, 2):
            f = tempfile.TemporaryFile()
            self._saved[fd] = os.dup(fd)
            os.dup2(f.fileno(), fd)
            self._files[fd] = f
        return self

    def __exit__(self, *exc):
        for fd, saved in self._saved.items():
            os.dup2(saved, fd)
            os.close(saved)
        return False

    def text(self, fd: int) -> str:
        f = self._files[fd]
        f.seek(0)
        data = f.read().decode("utf-8", "replace")
        f.close()
        return data


def _snapshot(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


#: Fixtures in the run's folder that option values may point at.
FIXTURE_FILE = "afile"     # a regular file: "afile/out.npz" is a path under a file
FIXTURE_DIR = "adir"       # an existing empty folder


def run_cli(argv: list[str], budget: float) -> CliRun:
    """Run ``linkage.cli.main.main(argv)`` in a fresh temporary folder, capturing everything.

    The folder holds :data:`FIXTURE_FILE` and :data:`FIXTURE_DIR`; ``XDG_CACHE_HOME`` points into
    it (the compare cache), so every file the command writes is seen in ``left``. Python warnings
    are shown as the command line shows them (on stderr), not collected by pytest.
    """
    from linkage.cli.main import main

    with tempfile.TemporaryDirectory(prefix="linkage-fuzz-") as tmp:
        root = Path(tmp)
        work = root / "work"
        work.mkdir()
        (work / FIXTURE_FILE).write_text("not a folder\n")
        (work / FIXTURE_DIR).mkdir()
        (root / "xdg").mkdir()
        before = _snapshot(root)
        env_keys = ("XDG_CACHE_HOME", "MPLBACKEND", "LINKAGE_DEBUG")
        old_env = {k: os.environ.get(k) for k in env_keys}
        old_cwd = os.getcwd()
        out, err = io.StringIO(), io.StringIO()
        rc, timed_out, escaped = None, False, ""
        t0 = time.perf_counter()
        os.chdir(work)
        os.environ["XDG_CACHE_HOME"] = str(root / "xdg")
        os.environ["MPLBACKEND"] = "Agg"
        os.environ.pop("LINKAGE_DEBUG", None)
        fds = _FdCapture()
        try:
            with fds, contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), \
                    warnings.catch_warnings():
                warnings.resetwarnings()
                warnings.simplefilter("default")
                for cat in (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning):
                    warnings.simplefilter("ignore", cat)
                try:
                    with time_budget(budget, f"linkage {' '.join(argv)}"):
                        try:
                            rc = main(list(argv))
                        except SystemExit as exc:  # argparse
                            rc = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
                except BudgetExceeded:
                    timed_out = True
                except Exception:  # an escaped exception is what we look for
                    escaped = traceback.format_exc()
        finally:
            os.chdir(old_cwd)
            for k, v in old_env.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        wall = time.perf_counter() - t0
        # other programs' caches under XDG_CACHE_HOME (Mesa's shader cache) are not the command's
        left = sorted(p for p in _snapshot(root) - before
                      if not p.startswith("xdg/") or p.startswith("xdg/triple-linkage"))
        heads = {}
        for rel in left:
            p = root / rel
            if p.is_file():
                with p.open("rb") as f:
                    heads[rel] = f.read(1 << 16)
                if p.stat().st_size > (1 << 16):  # keep the tail too (PNG IEND, MP4 moov)
                    with p.open("rb") as f:
                        f.seek(-(1 << 16), os.SEEK_END)
                        heads[rel] += b"..." + f.read()
        c_out, c_err = fds.text(1), fds.text(2)
        return CliRun(argv=list(argv), rc=rc, out=out.getvalue() + c_out, err=err.getvalue() + c_err,
                      left=left, files=heads, wall=wall, timed_out=timed_out, escaped=escaped)


def _reject_constant(name: str):
    raise ValueError(f"non-finite number {name} in the JSON output")


def json_object(text: str) -> dict:
    """The one JSON object that ``text`` (stdout of a --json run) must be, with finite numbers."""
    body = text.strip()
    assert body, "no output on stdout"
    assert "\n" not in body, f"more than one line on stdout: {body[:300]!r}"
    obj = json.loads(body, parse_constant=_reject_constant)
    assert isinstance(obj, dict), f"stdout is JSON but not an object: {body[:200]!r}"
    return obj


def finite_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def error_lines(err: str) -> list[str]:
    """The non-empty lines of stderr (progress bars are off: the runs pass --quiet)."""
    return [ln for ln in re.split(r"[\r\n]+", err) if ln.strip()]


def check_refusal(run: CliRun, cmd: str, names) -> None:
    """Exit 2: one error line naming an option (argparse: usage, then that line); nothing left."""
    lines = error_lines(run.err)
    assert lines, f"exit 2 with nothing on stderr\n{run.describe()}"
    if lines[0].startswith("usage:"):
        line = lines[-1]
        assert all(not ln.startswith(f"linkage {cmd}: error:") for ln in lines[1:-1]), run.describe()
    else:
        assert len(lines) == 1, f"refusal with {len(lines)} lines on stderr\n{run.describe()}"
        line = lines[0]
    assert line.startswith(f"linkage {cmd}: error:"), f"refusal line not 'linkage {cmd}: error:'\n" \
        f"{run.describe()}"
    assert names_one_of(line, names), f"refusal does not name an option given ({sorted(names)})\n" \
        f"{run.describe()}"
    assert not run.left, f"refusal left files behind: {run.left}\n{run.describe()}"


PNG_SIG = b"\x89PNG\r\n\x1a\n"
HDF5_SIG = b"\x89HDF\r\n\x1a\n"


def check_file(run: CliRun, rel: str) -> None:
    """The output file ``rel`` (relative to the run's folder) exists, is non-empty and complete."""
    assert rel in run.files, f"output {rel} missing (left: {run.left})\n{run.describe()}"
    data = run.files[rel]
    assert data, f"output {rel} is empty\n{run.describe()}"
    if rel.endswith(".png"):
        assert data.startswith(PNG_SIG) and b"IEND" in data[-64:], f"{rel}: not a complete PNG"
    elif rel.endswith(".nc"):
        assert data.startswith(HDF5_SIG), f"{rel}: not a netCDF4/HDF5 file"
    elif rel.endswith(".npz"):
        assert data.startswith(b"PK\x03\x04"), f"{rel}: not a zip (.npz) file"
    elif rel.endswith(".mp4"):
        assert b"ftyp" in data[:64] and b"moov" in data, f"{rel}: not a complete MP4"


def check_no_partial_files(run: CliRun) -> None:
    bad = [p for p in run.left if re.search(r"(\.tmp|\.part|\.partial|~)$", p) or "MUJOCO_LOG" in p]
    assert not bad, f"partial or stray files left: {bad}\n{run.describe()}"


def check_cli_case(run: CliRun, cmd: str, names, *, outputs=(), required=(),
                   allow_rc=(0, 2)) -> dict | None:
    """The property of one CLI case: success or a clean refusal; returns the JSON on success.

    Success: exit 0, one JSON object with finite numbers, ``steps`` >= 1 where reported,
    ``required`` keys finite, ``outputs`` complete. Clean refusal: exit 2, :func:`check_refusal`.
    Never a traceback, never past the budget.
    """
    assert not run.timed_out, f"ran past its time budget\n{run.describe()}"
    assert not run.escaped, f"an exception escaped main()\n{run.describe()}"
    assert TRACEBACK not in run.err and TRACEBACK not in run.out, f"traceback\n{run.describe()}"
    assert run.rc in allow_rc, f"exit status {run.rc} (neither success nor refusal)\n{run.describe()}"
    if run.rc == 2:
        check_refusal(run, cmd, names)
        return None
    obj = json_object(run.out)
    if "steps" in obj:
        assert isinstance(obj["steps"], int) and obj["steps"] >= 1, \
            f"success with steps = {obj['steps']!r}\n{run.describe()}"
    for key in required:
        v = obj.get(key)
        vals = v if isinstance(v, list) else [v]
        flat = []
        for x in vals:
            flat.extend(x if isinstance(x, list) else [x])
        assert flat and all(finite_number(x) for x in flat), \
            f"success with {key} = {v!r} (not finite numbers)\n{run.describe()}"
    for rel in outputs:
        check_file(run, rel)
    check_no_partial_files(run)
    return obj


def rel_output(value: str) -> str:
    """The path (relative to the run's folder) of an output option's value, as run_cli reports it."""
    return str(Path("work") / value)
