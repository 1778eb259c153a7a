"""Running the whole report: every section in order, results.json and the page written after each one."""

from __future__ import annotations

import datetime
import functools
import json
import os
import platform
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

from linkage.report.cache import ResultCache
from linkage.report.config import Resolution, resolution
from linkage.report.page import Section, missing_figures, write_page
from linkage.report.sections import SECTIONS
from linkage.report.tasks import Context

FORMAT = "triple-linkage report v1"
TITLE = "Chaos in three coupled rotators: the paper's figures, reproduced"


@functools.cache
def _versions() -> dict[str, str]:
    from linkage.outputs import versions

    return versions()


def results_dict(sections: list[Section], res: Resolution, *, wall_s: float, started: str,
                 complete: bool, cache: ResultCache | None = None,
                 sweeps: dict[str, int] | None = None) -> dict[str, Any]:
    """Everything the report measured, JSON-ready.

    Per section and item the status, figures, table rows and numbers; ``numbers`` maps each item
    key to its numbers.
    """
    from linkage.jsonutil import jsonable

    secs = []
    numbers: dict[str, Any] = {}
    for s in sections:
        items = []
        for it in s.items:
            items.append({"key": it.key, "title": it.title, "status": it.status, "paper": it.paper,
                          "figures": it.figures, "videos": it.videos, "text": it.text,
                          "rows": [r.__dict__ for r in it.rows], "numbers": it.numbers})
            numbers[it.key] = it.numbers
        secs.append({"key": s.key, "title": s.title, "status": s.status, "error": s.error,
                     "wall_s": s.wall_s, "items": items})
    return jsonable({
        "format": FORMAT, "title": TITLE, "resolution": res.to_dict(), "started": started,
        "wall_s": wall_s, "complete": complete, "host": platform.node(), "cpu_count": os.cpu_count(),
        "load_avg": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "versions": _versions(), "sections": secs, "numbers": numbers,
        "cache": None if cache is None else {"hits": len(cache.hits), "computed": len(cache.misses)},
        "sweep_points": None if sweeps is None else dict(sweeps),
    })


def sections_from_results(results: dict[str, Any]) -> list[Section]:
    """The sections recorded in a results dict (as written to results.json), rebuilt."""
    from linkage.report.page import Item, Row

    out = []
    for sd in results.get("sections", []):
        items = [Item(key=i["key"], title=i["title"], paper=i.get("paper", ""), figures=list(i["figures"]),
                      rows=[Row(**r) for r in i.get("rows", [])], text=i.get("text", ""),
                      status=i["status"], numbers=i.get("numbers", {}), videos=list(i.get("videos", [])))
                 for i in sd.get("items", [])]
        out.append(Section(key=sd["key"], title=sd["title"], items=items, status=sd["status"],
                           error=sd.get("error", ""), wall_s=sd.get("wall_s", 0.0)))
    return out


def _previous(outp: Path, res: Resolution, keep: set[str]) -> dict[str, Section]:
    """Sections of an earlier run of the same resolution in ``outp`` (for ``only``), by key."""
    try:
        old = json.loads((outp / "results.json").read_text())
    except (OSError, ValueError):
        return {}
    if old.get("format") != FORMAT or old.get("resolution", {}).get("name") != res.name:
        return {}
    try:
        secs = sections_from_results(old)
    except (KeyError, TypeError):
        return {}
    return {s.key: s for s in secs if s.key in keep and not missing_figures([s], outp)}


def wall_text(wall_s: float, complete: bool, cache: ResultCache | None = None,
              sweeps: dict[str, int] | None = None) -> str:
    """The page's "wall time": seconds, and how much of the run was read back from an earlier one.

    Read back: ``.cache/`` entries and stored sweep points of ``data/``.
    """
    text = f"{wall_s:.0f} s"
    hits = len(cache.hits) if cache is not None else 0
    done = hits + (len(cache.misses) if cache is not None else 0)
    reused = (sweeps or {}).get("reused", 0)
    points = reused + (sweeps or {}).get("computed", 0)
    parts = []
    if hits:
        parts.append(f"{hits} of {done} results read from the cache (.cache/)")
    if reused:
        parts.append(f"{reused} of {points} sweep points from an earlier run (data/)")
    if parts and hits == done and reused == points:
        text += " — everything read from the cache of an earlier run: " + "; ".join(parts)
    elif parts:
        text += " — " + "; ".join(parts) + "; the rest computed"
    elif done or points:
        text += " — everything computed (nothing from the cache)"
    return text + ("" if complete else " (interrupted: run again to resume)")


def page_meta(res: Resolution, *, wall_s: float, started: str, complete: bool,
              sections: list[Section], cache: ResultCache | None = None,
              sweeps: dict[str, int] | None = None) -> dict[str, Any]:
    """Header, facts and notes of the page."""
    v = _versions()
    status = {s.key: s.status for s in sections}
    bad = [k for k, st in status.items() if st in ("failed", "missing", "partial")]
    return {
        "title": TITLE,
        "subtitle": [
            "S. P. Kuznetsov, *Chaos in three coupled rotators: from Anosov dynamics to hyperbolic "
            "attractors*: the reduced equations (with the corrections of the project's docs/errata.md applied; citation in docs/paper.md) "
            "and the MuJoCo twin of the Thurston–Weeks–MacKay–Hunt triple linkage, side by side "
            "where a figure concerns the linkage.",
            "All quantities are dimensionless, as in the paper: disk inertia 1, the disk centres on "
            "the unit circle, time in the units of eq. (8) (τ of eq. (25) for the circuit models), "
            "angles in radians (the angle histograms in degrees).",
        ],
        "facts": [
            ("resolution", f"{res.name}" + (" (coarse sweeps, short runs)" if res.name == "quick" else "")),
            ("wall time", wall_text(wall_s, complete, cache, sweeps)),
            ("started", started), ("machine", f"{platform.node()}, {os.cpu_count()} cores"),
            ("versions", ", ".join(f"{k} {v[k]}" for k in ("triple-linkage", "numpy", "mujoco") if k in v)),
            ("numbers", "[results.json](results.json)"),
            ("video", "[linkage.mp4](linkage.mp4), shown in [the last section](#video)"
             if status.get("video") in ("ok", "partial") else "not rendered"),
            ("sections not complete", ", ".join(bad) if bad else "none"),
        ],
        "notes": [
            "Each figure shows what the paper's figure shows; below it, **Paper** is what the caption "
            "and text state and the table puts the paper's statements beside our numbers "
            "(every number is also in results.json). The sweeps' netCDF files are in `data/`.",
        ],
    }


def build_report(out: str | os.PathLike, *, resolution_name: str = "quick", video: bool = True,
                 progress: bool = True, fresh: bool = False, workers: int | None = None,
                 scheduler: str | None = None, only: list[str] | None = None,
                 log: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Compute the report into folder ``out``; returns the results dict (also in ``out/results.json``).

    resolution_name : quick, full or tiny (:mod:`linkage.report.config`). video : render
    ``linkage.mp4``. fresh : ignore the stored results of an earlier run (recompute all but
    the comparison's parts, which ``linkage.compare`` keeps in ``out/compare/*/cache``).
    workers / scheduler : where the sweeps run (see :class:`Context`). only : section keys to
    compute (default: all; the other sections of an earlier run of the same resolution in ``out``
    stay on the page). An interrupted report keeps every finished computation in
    ``out/.cache`` and ``out/data/*.parts``; running it again resumes.
    """
    res = resolution(resolution_name)
    keys = [k for k, _ in SECTIONS]
    if only is not None:
        unknown = sorted(set(only) - set(keys))
        if unknown:
            raise ValueError(f"unknown report section(s) {', '.join(unknown)}; choose from {', '.join(keys)}")
    if workers is not None and not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    from linkage.outputs import check_output_folder

    outp = check_output_folder(out, "--out")
    outp.mkdir(parents=True, exist_ok=True)
    from linkage.report import figures

    figures.configure(res.dpi)
    say = log or _stderr
    cache = ResultCache(outp / ".cache", enabled=not fresh)
    ctx = Context(out=outp, res=res, cache=cache, log=say, progress=progress, workers=workers,
                  scheduler=scheduler, video=video, fresh=fresh)
    ctx.fig_dir.mkdir(exist_ok=True)
    started = datetime.datetime.now().isoformat(timespec="seconds")
    t0 = time.perf_counter()
    sections: list[Section] = []
    complete = False
    todo = [(k, fn) for k, fn in SECTIONS if only is None or k in only]
    # with ``only``: the other sections of an earlier run of this resolution stay on the page
    kept = {} if only is None else _previous(outp, res, set(keys) - set(only))
    order = {k: i for i, k in enumerate(keys)}
    try:
        for i, (key, fn) in enumerate(todo, start=1):
            say(f"[report] ({i}/{len(todo)}) {key}")
            ts = time.perf_counter()
            try:
                sec = fn(ctx)
            except KeyboardInterrupt:
                raise
            except Exception as exc:
                sec = Section(key, key, status="failed",
                              error=f"{type(exc).__name__}: {exc}\n\n{traceback.format_exc()}")
                say(f"[report] {key} FAILED: {type(exc).__name__}: {exc}")
            sec.wall_s = time.perf_counter() - ts
            if sec.status == "ok" and any(it.status != "ok" for it in sec.items):
                sec.status = "partial"
            sections.append(sec)
            _write(outp, _merged(sections, kept, order), res, t0, started, False, cache, ctx.sweep_points)
            say(f"[report] {key}: {sec.status}, {sec.wall_s:.1f} s")
        complete = True
    finally:
        ctx.close()
        sections = _merged(sections, kept, order)
        results = _write(outp, sections, res, t0, started, complete, cache, ctx.sweep_points)
    lost = missing_figures(sections, outp)
    if lost:
        raise RuntimeError(f"the page references figures that were not written: {', '.join(lost)}")
    say(f"[report] done in {results['wall_s']:.0f} s: {outp / 'index.md'}")
    return results


def _merged(done: list[Section], kept: dict[str, Section], order: dict[str, int]) -> list[Section]:
    new = {s.key for s in done}
    return sorted([*done, *(s for k, s in kept.items() if k not in new)], key=lambda s: order.get(s.key, 99))


def _write(outp: Path, sections: list[Section], res: Resolution, t0: float, started: str,
           complete: bool, cache: ResultCache, sweeps: dict[str, int] | None = None) -> dict[str, Any]:
    wall = time.perf_counter() - t0
    results = results_dict(sections, res, wall_s=wall, started=started, complete=complete, cache=cache,
                           sweeps=sweeps)
    tmp = outp / f".results.json.{os.getpid()}.tmp"
    tmp.write_text(json.dumps(results, indent=1) + "\n", encoding="utf-8")
    os.replace(tmp, outp / "results.json")
    write_page(sections, page_meta(res, wall_s=wall, started=started, complete=complete,
                                   sections=sections, cache=cache, sweeps=sweeps), outp)
    return results


def _stderr(msg: str) -> None:
    try:
        from tqdm.auto import tqdm

        tqdm.write(msg, file=sys.stderr)
    except ImportError:  # pragma: no cover
        print(msg, file=sys.stderr)
