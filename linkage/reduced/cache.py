"""Keep numba's on-disk cache of this package consistent with the sources it was compiled from."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

# numba checks a cached function only against the modification time of its own source file, but
# the kernels here inline or link code from other modules (the fields, the torque laws, and
# linkage/geometry.py's closure derivatives). When any of those sources changes, the cache entries
# of every module of this package are dropped, so that nothing stale is ever loaded.

_PACKAGE = Path(__file__).resolve().parent
#: The sources with compiled code (or constants compiled into it), in a fixed order.
_SOURCES = [_PACKAGE / f"{m}.py" for m in ("layout", "torque", "hinge", "exact", "potential", "circuit",
                                            "kernels")] + [_PACKAGE.parent / "geometry.py"]
_STAMP = "linkage-reduced-sources.sha1"


def fingerprint() -> str:
    """SHA-1 of the sources the compiled kernels depend on."""
    h = hashlib.sha1()
    for f in _SOURCES:
        if f.exists():
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def invalidate_stale(cache_dir: str | os.PathLike) -> bool:
    """Drop this package's cache files in ``cache_dir`` if the sources changed; True if dropped."""
    d = Path(cache_dir)
    stamp = d / _STAMP
    fp = fingerprint()
    try:
        if stamp.read_text().strip() == fp:
            return False
    except OSError:
        pass
    modules = {f.stem for f in _SOURCES if f.parent == _PACKAGE}
    try:
        for f in d.iterdir():
            if f.suffix in (".nbi", ".nbc") and f.name.split(".", 1)[0] in modules:
                try:
                    f.unlink()
                except OSError:
                    pass
        stamp.write_text(fp + "\n")
    except OSError:  # read-only or missing cache folder: numba will not cache there either
        return False
    return True
