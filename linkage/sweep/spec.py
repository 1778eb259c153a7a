"""What a sweep is: the system, the quantity, one or two swept parameters, the grid and per-point seeds."""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
from typing import Any

import numpy as np

from linkage.catalog import COMMON

QUANTITIES = ("energy", "lyapunov", "angles")

# System keyword parameters that can be swept (the numeric ones of linkage.registry.make_system).
SWEEPABLE = COMMON

# Run settings every quantity takes, with their defaults (time in the systems' time units).
# dt = None: the system's own ``default_dt`` (0.01 for a system without one).
COMMON_SETTINGS: dict[str, Any] = {"dt": None, "T": 2000.0, "transient": 500.0, "blocks": 10}
# Settings of each quantity on top of the common ones. ortho_every = None: the system's QR interval
# in time, max(10, round(ortho_time / dt)) steps (the twin: ortho_time = 0.1; others 10 steps), as
# ``linkage lyapunov`` resolves it (linkage.sweep.tasks.resolved_settings).
QUANTITY_SETTINGS: dict[str, dict[str, Any]] = {
    "energy": {"every": 10},
    "lyapunov": {"ortho_every": None},
    "angles": {"ortho_every": None, "bins": 45},
}
_INT_SETTINGS = ("blocks", "every", "ortho_every", "bins")

MAX_POINTS = 100_000


def _tidy(x: float) -> float:
    """``x`` rounded to 12 significant digits (so 0.02 + 2 * 0.02 is 0.06), with -0.0 -> 0.0."""
    return float(f"{x:.12g}") + 0.0


def parse_values(text: str, name: str = "--values") -> tuple[float, ...]:
    """Parse a list of parameter values: ``start:stop:step`` (stop included), ``a,b,c`` or a mix.

    ``"0.02:0.6:0.02"`` gives 0.02, 0.04, ..., 0.6 (30 values); ``"0.06,0.39"`` gives two;
    ``"0.02:0.1:0.02,0.39"`` gives six. Returns the sorted values as floats. Raises ``ValueError``
    naming ``name`` for an empty, malformed, non-finite or duplicated list.
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"{name}: empty list of values; give e.g. 0.02:0.6:0.02 or 0.06,0.39")
    out: list[float] = []
    for item in text.split(","):
        item = item.strip()
        parts = item.split(":")
        try:
            nums = [float(p) for p in parts]
        except ValueError:
            raise ValueError(
                f"{name}: {item!r} is not a number or a range start:stop:step (e.g. 0.02:0.6:0.02)"
            ) from None
        if not all(math.isfinite(v) for v in nums):
            raise ValueError(f"{name}: {item!r} is not finite; values must be finite numbers")
        if len(nums) == 1:
            out.append(_tidy(nums[0]))
        elif len(nums) == 3:
            start, stop, step = nums
            if not step > 0:
                raise ValueError(f"{name}: step of {item!r} must be > 0, got {step!r}")
            if stop < start:
                raise ValueError(f"{name}: range {item!r} has stop < start; write start:stop:step")
            n = math.floor((stop - start) / step + 1e-9) + 1
            if n > MAX_POINTS:
                raise ValueError(f"{name}: range {item!r} has {n} values, more than {MAX_POINTS}")
            out.extend(_tidy(start + k * step) for k in range(n))
        else:
            raise ValueError(f"{name}: {item!r} is neither a value nor start:stop:step")
    dup = sorted({v for v in out if out.count(v) > 1})
    if dup:
        raise ValueError(f"{name}: values repeat ({', '.join(map(repr, dup))}); list each value once")
    return tuple(sorted(out))


def point_key(params: dict[str, float]) -> str:
    """The file-name-safe key of a point, e.g. ``"mu=0.06"`` or ``"mu=0.06,nu=1.5"`` (sweep order)."""
    return ",".join(f"{k}={float(v)!r}" for k, v in params.items())


def point_seed(seed: int, params: dict[str, float]) -> int:
    """The seed of one point: a hash of the sweep's ``seed`` and the point's parameter values.

    It depends on nothing else (not the grid, the order, or the number of workers), so a point
    has the same seed in every sweep that contains it. Returns an int in [0, 2**31) (it fits
    the int32 of every netCDF format).
    """
    text = json.dumps(sorted((str(k), _tidy(float(v))) for k, v in params.items()))
    words = np.frombuffer(hashlib.sha256(text.encode()).digest()[:16], dtype="<u4")
    ss = np.random.SeedSequence([int(seed), *(int(w) for w in words)])
    return int(ss.generate_state(1, np.uint32)[0] >> 1)


@dataclasses.dataclass(frozen=True)
class Point:
    """One point of the grid: ``index`` (one int per swept parameter), ``params``, ``key``, ``seed``."""

    index: tuple[int, ...]
    params: dict[str, float]
    key: str
    seed: int


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """A sweep: ``quantity`` of system ``system`` at every point of the grid ``params`` x ``values``.

    Attributes
    ----------
    system : name given to ``factory`` (``linkage.registry.make_system`` by default).
    quantity : one of :data:`QUANTITIES`.
    params : the swept parameter names, one or two, e.g. ``("mu",)``.
    values : one tuple of floats per swept parameter (sorted on construction).
    fixed : the other system keywords (``torque``, ``nu``, ...), the same at every point.
    settings : run settings of the quantity (``dt``, ``T``, ``transient``, ...; see
        :data:`COMMON_SETTINGS`, :data:`QUANTITY_SETTINGS`); missing ones take the defaults.
    seed : the sweep's seed (>= 0); each point's seed is :func:`point_seed` of it.
    factory : ``"module:function"`` that builds the system from ``(system, **params)``.
    """

    system: str
    quantity: str
    params: tuple[str, ...]
    values: tuple[tuple[float, ...], ...]
    fixed: dict[str, Any] = dataclasses.field(default_factory=dict)
    settings: dict[str, Any] = dataclasses.field(default_factory=dict)
    seed: int = 0
    factory: str = "linkage.registry:make_system"

    def __post_init__(self) -> None:
        if self.quantity not in QUANTITIES:
            raise ValueError(f"quantity must be one of {', '.join(QUANTITIES)}, got {self.quantity!r}")
        params = tuple(self.params)
        if not 1 <= len(params) <= 2:
            raise ValueError(f"a sweep has one or two swept parameters, got {len(params)}")
        for p in params:
            if p not in SWEEPABLE:
                raise ValueError(f"--param {p!r} cannot be swept; choose one of {', '.join(SWEEPABLE)}")
        if len(set(params)) != len(params):
            raise ValueError(f"--param2 must differ from --param, both are {params[0]!r}")
        if len(self.values) != len(params):
            raise ValueError(f"give one list of values per swept parameter ({len(params)}), got {len(self.values)}")
        values = tuple(tuple(sorted(_tidy(float(v)) for v in vs)) for vs in self.values)
        for p, vs in zip(params, values):
            if not vs:
                raise ValueError(f"no values given for the swept parameter {p!r}")
            if len(set(vs)) != len(vs):
                raise ValueError(f"values of {p!r} must be distinct, got {vs}")
        clash = [p for p in params if p in self.fixed]
        if clash:
            raise ValueError(
                f"{', '.join(clash)} is swept and also fixed (--{clash[0]}); drop one of the two"
            )
        if not (isinstance(self.seed, (int, np.integer)) and self.seed >= 0):
            raise ValueError(f"--seed must be an integer >= 0, got {self.seed!r}")
        if ":" not in self.factory:
            raise ValueError(f"factory must be 'module:function', got {self.factory!r}")
        npts = math.prod(len(vs) for vs in values)
        if npts > MAX_POINTS:
            raise ValueError(f"the grid has {npts} points, more than {MAX_POINTS}; use coarser values")
        object.__setattr__(self, "params", params)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "fixed", dict(self.fixed))
        object.__setattr__(self, "settings", _full_settings(self.quantity, self.settings))
        object.__setattr__(self, "seed", int(self.seed))

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape, one length per swept parameter."""
        return tuple(len(vs) for vs in self.values)

    def points(self) -> list[Point]:
        """Every point of the grid, in C order of the swept parameters."""
        out = []
        for index in itertools.product(*(range(n) for n in self.shape)):
            params = {p: self.values[d][i] for d, (p, i) in enumerate(zip(self.params, index))}
            out.append(Point(tuple(index), params, point_key(params), point_seed(self.seed, params)))
        return out

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict of the whole spec (inverse: :meth:`from_dict`)."""
        return {
            "system": self.system, "quantity": self.quantity, "params": list(self.params),
            "values": [list(v) for v in self.values], "fixed": dict(self.fixed),
            "settings": dict(self.settings), "seed": self.seed, "factory": self.factory,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SweepSpec:
        """The spec described by ``d`` (as made by :meth:`to_dict`)."""
        return cls(system=d["system"], quantity=d["quantity"], params=tuple(d["params"]),
                   values=tuple(tuple(v) for v in d["values"]), fixed=dict(d.get("fixed", {})),
                   settings=dict(d.get("settings", {})), seed=int(d.get("seed", 0)),
                   factory=d.get("factory", "linkage.registry:make_system"))

    def identity(self) -> dict[str, Any]:
        """Everything that decides a point's result except the grid.

        Two sweeps with the same identity give the same result at a point they share, so their
        points can be reused.
        """
        d = self.to_dict()
        d.pop("values")
        return d


def _full_settings(quantity: str, given: dict[str, Any]) -> dict[str, Any]:
    """``given`` completed with the defaults of ``quantity``, checked; ValueError names a bad one."""
    defaults = {**COMMON_SETTINGS, **QUANTITY_SETTINGS[quantity]}
    unknown = sorted(set(given) - set(defaults))
    if unknown:
        raise ValueError(
            f"setting {unknown[0]!r} does not apply to quantity {quantity!r}; "
            f"its settings are {', '.join(defaults)}"
        )
    out: dict[str, Any] = {}
    for k, default in defaults.items():
        v = given.get(k)
        v = default if v is None else v
        if v is None:
            out[k] = None
            continue
        if k in _INT_SETTINGS:
            if isinstance(v, float) and v.is_integer():
                v = int(v)
            if not (isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v >= 1):
                raise ValueError(f"--{k} must be an integer >= 1, got {v!r}")
            v = int(v)
        else:
            v = float(v)
            ok = math.isfinite(v) and (v > 0 if k in ("dt", "T") else v >= 0)
            if not ok:
                raise ValueError(f"--{k} must be a finite number {'> 0' if k in ('dt', 'T') else '>= 0'}, got {v!r}")
        out[k] = v
    if out["blocks"] < 2:
        raise ValueError(f"--blocks must be >= 2 for error bars, got {out['blocks']}")
    return out
