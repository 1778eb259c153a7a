"""Persisting sweep points as they finish (one JSON file each, written atomically) and assembling the data set."""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from linkage.sweep.spec import Point, SweepSpec

PARTS_SUFFIX = ".parts"
SPEC_FILE = "sweep.json"
LOCK_FILE = ".lock"
FORMAT = "triple-linkage sweep point v1"

# long_name and units of the variables the quantities produce (others get their name).
VARIABLE_ATTRS: dict[str, dict[str, str]] = {
    "W_mean": {"long_name": "mean kinetic energy W on the attractor", "units": "1"},
    "W_std": {"long_name": "standard deviation of the kinetic energy W", "units": "1"},
    "n_samples": {"long_name": "number of samples of the orbit", "units": "1"},
    "tau_int": {"long_name": "integrated autocorrelation time of W", "units": "time"},
    "lyapunov": {"long_name": "Lyapunov exponents (physical ones, largest first)", "units": "1/time"},
    "lyapunov_sum": {"long_name": "sum of the Lyapunov exponents", "units": "1/time"},
    "mean_divergence": {"long_name": "time mean of the divergence of the flow", "units": "1/time"},
    "phi_min": {"long_name": "smallest angle between unstable and stable+neutral subspaces",
                "units": "rad"},
    "phi_q01": {"long_name": "1 % quantile of the angles", "units": "rad"},
    "phi_mean": {"long_name": "mean angle", "units": "rad"},
    "lambda1": {"long_name": "largest Lyapunov exponent (forward vector of the angle run)",
                "units": "1/time"},
    "n_angles": {"long_name": "number of angles", "units": "1"},
    "angle_density": {"long_name": "probability density of the angles", "units": "1/rad"},
    "angle": {"long_name": "angle (bin centre)", "units": "rad"},
    "exponent": {"long_name": "index of the Lyapunov exponent (1 = largest)", "units": "1"},
    "point_ok": {"long_name": "1 where the point was computed, 0 where it failed or is missing",
                 "units": "1"},
    "point_seed": {"long_name": "seed of the point's initial state (hash of sweep seed and point)",
                   "units": "1"},
}


def parts_dir(out: str | os.PathLike) -> Path:
    """The folder that holds the finished points of the result ``out``: ``out`` + ``.parts``."""
    return Path(str(out) + PARTS_SUFFIX)


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so that readers see the old file or the whole new one, never a part."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


def _fsync_dir(folder: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


class PointStore:
    """The folder of finished points of one sweep result: ``sweep.json`` + one ``KEY.json`` per point.

    A point file is written once, atomically, when its point finishes; failures go to
    ``KEY.failed.json`` (retried by the next run, removed when the point succeeds). While a run
    holds the store (``with store:``) an exclusive lock keeps a second run off the same folder.
    """

    def __init__(self, folder: str | os.PathLike):
        self.folder = Path(folder)
        self._lock_fd: int | None = None

    def __enter__(self) -> PointStore:
        self.folder.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.folder / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise ValueError(
                f"another sweep is writing {self.folder} right now; wait for it or use another --out"
            ) from None
        self._lock_fd = fd
        return self

    def __exit__(self, *exc: object) -> None:
        if self._lock_fd is not None:
            fcntl.flock(self._lock_fd, fcntl.LOCK_UN)
            os.close(self._lock_fd)
            self._lock_fd = None

    def path(self, key: str) -> Path:
        """File of the finished point ``key``."""
        return self.folder / f"{key}.json"

    def failure_path(self, key: str) -> Path:
        """File of the last failure of point ``key``."""
        return self.folder / f"{key}.failed.json"

    def open(self, spec: SweepSpec, *, fresh: bool = False) -> None:
        """Make the folder hold points of ``spec``; raise ``ValueError`` if it holds another sweep's.

        Points are reusable between sweeps with the same :meth:`SweepSpec.identity` (system,
        quantity, fixed parameters, settings, seed), whatever their grids. ``fresh=True`` deletes
        the finished points first.
        """
        self.folder.mkdir(parents=True, exist_ok=True)
        for tmp in self.folder.glob(".*.tmp"):  # left by a run killed while writing
            tmp.unlink(missing_ok=True)
        spec_path = self.folder / SPEC_FILE
        ident = spec.identity()
        if fresh:
            for f in self.folder.glob("*.json"):
                f.unlink()
        elif spec_path.exists():
            try:
                old = json.loads(spec_path.read_text())
                if not isinstance(old, dict):
                    raise ValueError(f"it holds a {type(old).__name__}, not the sweep's settings")
            except (OSError, ValueError) as exc:
                raise ValueError(
                    f"{spec_path} is damaged ({exc}), so the points in {self.folder} cannot be "
                    "matched to this sweep; rerun with --fresh to discard them, or use another --out"
                ) from None
            if old != ident:
                diff = sorted(k for k in set(old) | set(ident) if old.get(k) != ident.get(k))
                detail = "; ".join(f"{k}: {old.get(k)!r} there, {ident.get(k)!r} now" for k in diff)
                raise ValueError(
                    f"{self.folder} holds points of a different sweep ({detail}); use another --out, "
                    "or --fresh to discard those points"
                )
        atomic_write_text(spec_path, json.dumps(ident, indent=1, sort_keys=True) + "\n")

    def load(self, points: list[Point], report: Callable[[str], None] | None = None
             ) -> dict[str, dict[str, Any]]:
        """The finished records among ``points``, by key.

        A damaged file (unreadable, not a point record of this point, a variable that is not
        numbers, or variables unlike those of the other points) counts as missing, so its point
        is computed again, and ``report`` (default: a line on stderr) names it.
        """
        say = report or _stderr
        out: dict[str, dict[str, Any]] = {}
        for p in points:
            f = self.path(p.key)
            if not f.exists():
                continue
            try:
                rec = json.loads(f.read_text())
                problem = record_problem(rec, p)
            except (OSError, ValueError) as exc:
                problem = f"unreadable: {exc}"
            if problem:
                say(f"sweep: {f} is damaged ({problem}); computing point {p.key} again")
                continue
            out[p.key] = rec
        # every point of one sweep has the same variables and shapes: the odd ones out are damaged
        shapes: dict[str, tuple] = {k: _layout(r) for k, r in out.items()}
        if len(set(shapes.values())) > 1:
            common = max(set(shapes.values()), key=list(shapes.values()).count)
            for k, lay in shapes.items():
                if lay != common:
                    say(f"sweep: {self.path(k)} is damaged (its variables differ from those of the "
                        f"other points); computing point {k} again")
                    del out[k]
        return out

    def save(self, point: Point, record: dict[str, Any]) -> None:
        """Persist the finished ``record`` of ``point`` atomically; forget its earlier failure."""
        rec = {"format": FORMAT, **record}
        atomic_write_text(self.path(point.key), json.dumps(rec, allow_nan=True) + "\n")
        self.failure_path(point.key).unlink(missing_ok=True)

    def save_failure(self, point: Point, error: str) -> None:
        """Record that ``point`` failed with the message ``error`` (retried by the next run)."""
        rec = {"params": point.params, "seed": point.seed, "error": error}
        atomic_write_text(self.failure_path(point.key), json.dumps(rec) + "\n")

    def failures(self, points: list[Point]) -> dict[str, str]:
        """The recorded failure messages among ``points``, by key."""
        out = {}
        for p in points:
            f = self.failure_path(p.key)
            if f.exists():
                with contextlib.suppress(OSError, ValueError):
                    out[p.key] = json.loads(f.read_text())["error"]
        return out


def _stderr(msg: str) -> None:
    """One line on stderr, above any progress bar."""
    try:
        from tqdm.auto import tqdm
    except ImportError:  # pragma: no cover - a declared dependency
        print(msg, file=sys.stderr)
    else:
        tqdm.write(msg, file=sys.stderr)


def _variables_problem(block: Any, what: str) -> str | None:
    """What is wrong with the ``data`` or ``coords`` block of a point record (None: nothing)."""
    if not isinstance(block, dict):
        return f"{what!r} is not a mapping of variables"
    for name, d in block.items():
        if not (isinstance(d, dict) and isinstance(d.get("dims"), list) and "values" in d
                and all(isinstance(x, str) for x in d["dims"])):
            return f"{what} variable {name!r} lacks its dims or values"
        try:
            v = np.asarray(d["values"], dtype=float)
        except (TypeError, ValueError):
            return f"{what} variable {name!r} holds {type(d['values']).__name__} values, not numbers"
        if v.ndim != len(d["dims"]):
            return f"{what} variable {name!r} has {v.ndim} dimension(s) but names {len(d['dims'])}"
    return None


def record_problem(rec: Any, point: Point, *, stored: bool = True) -> str | None:
    """What makes ``rec`` unusable as the record of ``point`` (None: it is fine).

    ``stored``: ``rec`` was read from a point file, which also names the :data:`FORMAT`.
    """
    if not isinstance(rec, dict):
        return f"it holds a {type(rec).__name__}, not a point record"
    if stored and rec.get("format") != FORMAT:
        return f"format {rec.get('format')!r}, not {FORMAT!r}"
    if rec.get("params") != point.params or rec.get("seed") != point.seed:
        return (f"it holds point {rec.get('params')!r} with seed {rec.get('seed')!r}, not "
                f"{point.params!r} with seed {point.seed}")
    if "data" not in rec:
        return "no 'data'"
    if not rec["data"]:
        return "no variables in 'data'"
    problem = _variables_problem(rec["data"], "data") or _variables_problem(rec.get("coords", {}), "coords")
    if problem:
        return problem
    if not isinstance(rec.get("meta", {}), dict):
        return "'meta' is not a mapping"
    return None


def _layout(rec: dict[str, Any]) -> tuple:
    """Names, dims and shapes of a valid record's variables and coordinates."""
    return tuple((blk, name, tuple(d["dims"]), np.shape(d["values"]))
                 for blk in ("data", "coords") for name, d in sorted(rec.get(blk, {}).items()))


def _attr(v: Any) -> Any:
    """A value netCDF can hold as an attribute."""
    if isinstance(v, bool):
        return int(v)
    if v is None:
        return "none"
    if isinstance(v, (int, float, str)):
        return v
    return json.dumps(v, sort_keys=True)


def assemble(spec: SweepSpec, records: dict[str, dict[str, Any]],
             failures: dict[str, str] | None = None):
    """The labelled data set of a sweep from its point ``records`` (by key), as an ``xarray.Dataset``.

    Dimensions: the swept parameters (coordinates: their values), then any per-point dimensions
    of the quantity (e.g. ``exponent``). A point without a record holds NaN (0 for integers) and
    ``point_ok = 0``; ``failures`` (key -> message) are listed in the ``failed_points`` attribute.
    Attributes: the spec (system, quantity, fixed parameters, settings, seed) and the versions
    of the packages that computed the points. The result depends only on the records' contents.
    """
    import xarray as xr

    failures = failures or {}
    points = spec.points()
    dims = list(spec.params)
    shape = spec.shape
    coords: dict[str, Any] = {p: (p, np.array(v, dtype=float)) for p, v in zip(spec.params, spec.values)}
    template = next((records[p.key] for p in points
                     if p.key in records and record_problem(records[p.key], p, stored=False) is None),
                    None)
    data: dict[str, np.ndarray] = {}
    var_dims: dict[str, list[str]] = {}
    if template is not None:
        for name, c in template["coords"].items():
            cv = np.asarray(c["values"])
            coords[name] = (tuple(c["dims"]), cv.astype(np.int32 if cv.dtype.kind in "iub" else float))
        for name, d in template["data"].items():
            v = np.asarray(d["values"])
            dt = np.int32 if v.dtype.kind in "iub" else np.float64  # int32: netCDF3 has no int64
            data[name] = np.full(shape + v.shape, 0 if dt is np.int32 else np.nan, dtype=dt)
            var_dims[name] = dims + list(d["dims"])
    ok = np.zeros(shape, dtype=np.int8)
    seeds = np.zeros(shape, dtype=np.int32)
    vers: list[dict[str, str]] = []
    dts: set[float] = set()
    orthos: set[int] = set()
    for p in points:
        seeds[p.index] = p.seed
        rec = records.get(p.key)
        if rec is None:
            continue
        problem = record_problem(rec, p, stored=False)
        if problem:
            raise ValueError(f"the record of point {p.key} is damaged ({problem})")
        for name, d in rec["data"].items():
            if name not in data:
                raise ValueError(f"point {p.key} has variable {name!r} that the other points lack")
            v = np.asarray(d["values"], dtype=float)
            if v.shape != data[name].shape[len(dims):]:
                raise ValueError(f"point {p.key}: variable {name!r} has shape {v.shape}, the other "
                                 f"points {data[name].shape[len(dims):]}")
            data[name][p.index] = v
        ok[p.index] = 1
        if rec.get("meta", {}).get("dt") is not None:
            dts.add(float(rec["meta"]["dt"]))
        if rec.get("meta", {}).get("ortho_every") is not None:  # the resolved QR interval (steps)
            orthos.add(int(rec["meta"]["ortho_every"]))
        v = rec.get("meta", {}).get("versions", {})
        if v not in vers:
            vers.append(v)
    variables = {name: (var_dims[name], arr) for name, arr in data.items()}
    variables["point_ok"] = (dims, ok)
    variables["point_seed"] = (dims, seeds)
    ds = xr.Dataset(variables, coords=coords)
    for name in ds.data_vars:
        base = name[:-4] if name.endswith("_err") else name
        attrs = dict(VARIABLE_ATTRS.get(base, {"long_name": base}))
        if name.endswith("_err"):
            attrs["long_name"] = f"standard error of {base} (batch means over {spec.settings['blocks']} blocks)"
        elif f"{name}_err" in ds.data_vars:
            attrs["ancillary_variables"] = f"{name}_err"
        ds[name].attrs.update(attrs)
    for p in spec.params:
        ds[p].attrs["long_name"] = f"swept parameter {p}"
    for c in ds.coords:
        if c in VARIABLE_ATTRS:
            ds[c].attrs.update(VARIABLE_ATTRS[c])
    attrs: dict[str, Any] = {
        "title": f"{spec.quantity} of {spec.system} versus {' and '.join(spec.params)}",
        "system": spec.system, "quantity": spec.quantity, "swept": " ".join(spec.params),
        "seed": spec.seed, "factory": spec.factory,
        "points_total": int(ok.size), "points_ok": int(ok.sum()),
        "spec": json.dumps(spec.to_dict(), sort_keys=True),
    }
    attrs.update({f"fixed_{k}": _attr(v) for k, v in sorted(spec.fixed.items())})
    attrs.update({f"setting_{k}": _attr(v) for k, v in sorted(spec.settings.items())})
    if dts:
        attrs["dt_used"] = min(dts) if len(dts) == 1 else json.dumps(sorted(dts))
    if orthos:
        attrs["ortho_every_used"] = min(orthos) if len(orthos) == 1 else json.dumps(sorted(orthos))
    if len(vers) == 1:
        attrs.update({f"version_{k}": v for k, v in sorted(vers[0].items())})
    elif vers:
        attrs["versions"] = json.dumps(vers, sort_keys=True)
        attrs["versions_note"] = "points were computed with different package versions"
    if failures:
        attrs["failed_points"] = "; ".join(f"{k}: {m.splitlines()[-1] if m else ''}"
                                           for k, m in sorted(failures.items()))
    ds.attrs.update({k: _attr(v) for k, v in attrs.items()})
    return ds


def check_result_path(out: str | os.PathLike) -> Path:
    """``out`` as a Path if it names a netCDF file (``.nc``) in an existing, writable folder.

    Else ValueError naming ``--out`` (:func:`linkage.outputs.check_output_file`).
    """
    from linkage.outputs import check_output_file

    return check_output_file(out, "--out", suffixes=(".nc",))


def netcdf_engine() -> str:
    """``"h5netcdf"`` (netCDF4/HDF5) if its h5py backend is installed, else ``"scipy"`` (netCDF3).

    h5netcdf >= 1.8 needs h5py (the ``h5netcdf[h5py]`` extra) to write; the netCDF3 fallback
    holds the same variables, coordinates and attributes (:func:`assemble` keeps to its types).
    """
    try:
        import h5netcdf  # noqa: F401
        import h5py  # noqa: F401
    except ImportError:
        return "scipy"
    return "h5netcdf"


def write_dataset(ds: Any, out: str | os.PathLike, engine: str | None = None) -> Path:
    """Write ``ds`` to the netCDF file ``out`` atomically; returns the path.

    ``engine``: default :func:`netcdf_engine`.
    """
    path = check_result_path(out)
    engine = engine or netcdf_engine()
    for stale in path.parent.glob(f".{path.name}.*.tmp"):  # left by a run killed while writing
        stale.unlink(missing_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        ds.to_netcdf(tmp, engine=engine)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def load_result(path: str | os.PathLike):
    """The sweep data set stored at ``path`` (an ``xarray.Dataset``, loaded into memory)."""
    import xarray as xr

    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"no sweep result at {str(p)!r}; run `linkage sweep ... --out {p}` first")
    with open(p, "rb") as f:
        magic = f.read(4)
    engine = "scipy" if magic[:3] == b"CDF" else "h5netcdf"
    return xr.load_dataset(p, engine=engine)
