"""Running a study's devices: one Dask task each (as the sweeps run), each finished device persisted atomically, so a rerun resumes.

The store is a folder of one JSON file per device, under a sub-folder named by a hash of
everything that decides the results (the study's identity), beside an ``identity.json`` that says
what it holds; a damaged file is named on stderr and computed again. ``inline=True`` runs the
devices one after the other in this process (tests, the quick report) instead of on Dask.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any


def identity_key(identity: dict[str, Any]) -> str:
    """A 16-hex-digit hash of the JSON of ``identity`` (sorted keys)."""
    return hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()[:16]


class DeviceStore:
    """One JSON record per device key in ``folder / identity_key(identity)`` (or nowhere if folder is None)."""

    def __init__(self, folder: str | os.PathLike | None, identity: dict[str, Any]):
        self.identity = identity
        self.path: Path | None = None
        if folder is not None:
            from linkage.sweep.store import atomic_write_text

            self.path = Path(folder) / identity_key(identity)
            self.path.mkdir(parents=True, exist_ok=True)
            marker = self.path / "identity.json"
            if not marker.is_file():
                atomic_write_text(marker, json.dumps(identity, sort_keys=True, indent=1))

    def load(self, key: str) -> dict[str, Any] | None:
        """The stored record of ``key``, or None (missing or damaged: named on stderr)."""
        if self.path is None:
            return None
        f = self.path / f"{key}.json"
        if not f.is_file():
            return None
        try:
            rec = json.loads(f.read_text())
            if not isinstance(rec, dict) or "fate" not in rec:
                raise ValueError("no 'fate'")
        except (OSError, ValueError) as exc:
            print(f"robustness: stored device {f} is damaged ({exc}); computing it again", file=sys.stderr)
            return None
        return rec

    def save(self, key: str, rec: dict[str, Any]) -> None:
        """Persist ``rec`` atomically (a failed device is not stored: a rerun retries it)."""
        if self.path is None or rec.get("fate") == "failed":
            return
        from linkage.sweep.store import atomic_write_text

        atomic_write_text(self.path / f"{key}.json", json.dumps(rec, sort_keys=True))


def run_devices(tasks: list[tuple[str, Callable[..., dict[str, Any]], tuple]], store: DeviceStore, *,
                inline: bool = False, scheduler: str | None = None, workers: int | None = None,
                progress: bool = True, desc: str = "robustness") -> dict[str, dict[str, Any]]:
    """Run ``tasks`` (key, function, args) not already in ``store``; returns key -> record, in task order.

    A task that raises gives ``{"fate": "failed", "error": ...}`` and leaves the others alone.
    Ctrl-C stops the run; the finished devices are kept and the same call computes the rest.
    """
    from tqdm.auto import tqdm

    out: dict[str, dict[str, Any]] = {}
    todo = []
    for key, fn, args in tasks:
        rec = store.load(key)
        if rec is None:
            todo.append((key, fn, args))
        else:
            out[key] = rec
    bar = tqdm(total=len(tasks), initial=len(out), desc=desc, unit="device", file=sys.stderr,
               disable=not progress, dynamic_ncols=True, leave=False)

    def done(key: str, rec: dict[str, Any]) -> None:
        store.save(key, rec)
        out[key] = rec
        bar.update(1)

    try:
        if todo and inline:
            for key, fn, args in todo:
                try:
                    rec = fn(*args)
                except Exception as exc:  # a device's failure is its record
                    rec = {"fate": "failed", "error": f"{type(exc).__name__}: {exc}"}
                done(key, rec)
        elif todo:
            from distributed import as_completed

            from linkage.sweep.runner import connect

            tag = identity_key(store.identity)
            with connect(scheduler, workers) as client:
                futures = {client.submit(fn, *args, key=f"robustness-{key}-{tag}",
                                         pure=False, retries=0): key for key, fn, args in todo}
                try:
                    for fut in as_completed(list(futures)):
                        key = futures.pop(fut)
                        try:
                            rec = fut.result()
                        except Exception as exc:
                            rec = {"fate": "failed", "error": f"{type(exc).__name__}: {exc}",
                                   "detail": "".join(traceback.format_exception(exc))[-2000:]}
                        done(key, rec)
                        fut.release()
                except BaseException:
                    client.cancel(list(futures))
                    raise
    except KeyboardInterrupt:
        where = f" in {store.path}" if store.path is not None else ""
        print(f"robustness: interrupted; {len(out)} of {len(tasks)} devices are kept{where}; run the "
              "same command again to compute the rest", file=sys.stderr)
        raise
    finally:
        bar.close()
    return {key: out[key] for key, _fn, _args in tasks if key in out}
