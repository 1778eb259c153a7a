"""One-at-a-time sweeps: each imperfection family from zero upwards, the twin's <W>, lambda1..4 and angle quantiles, and where hyperbolicity is lost.

A family (:data:`linkage.robustness.tolerances.FAMILIES`) is one imperfection with a fixed
per-disk pattern, scaled by its level; level 0 is the ideal twin (the same record for every
family, measured once). Each (family, level) is one device of :mod:`linkage.robustness.runner`,
measured from the same initial-state seed, so the curves differ by the imperfection alone.
"""

from __future__ import annotations

import math
import os
from typing import Any

from linkage.robustness import stationarity
from linkage.robustness.measure import Settings, fate_of, measure
from linkage.robustness.runner import DeviceStore, run_devices
from linkage.robustness.tolerances import FAMILIES, Case, family_imperfections

#: Quick levels of each family (its unit: FAMILIES), from realistic to past where the attractor
#: changes: friction to 3x the law's peak torque (above 1x no motor can turn its disk against the
#: bearing), damping to 3 mu (above mu the law's linear gain is cancelled), spreads to 0.9 (a
#: motor or disk at a tenth of the others), rods to 100x their mass.
QUICK_LEVELS: dict[str, tuple[float, ...]] = {
    "axle": (0.01, 0.03, 0.06, 0.1), "pin_radius": (0.1, 0.3, 0.45, 0.6), "rod_length": (0.01, 0.03, 0.06, 0.1),
    "disk_inertia": (0.1, 0.3, 0.6, 0.9), "rod_mass": (1.0, 3.0, 10.0, 30.0, 100.0),
    "axle_friction": (0.1, 0.3, 1.0, 1.5, 3.0), "pin_friction": (0.1, 0.3, 1.0, 3.0),
    "axle_damping": (0.1, 0.3, 1.0, 3.0), "mu_spread": (0.1, 0.3, 0.6, 0.9), "nu_spread": (0.1, 0.3, 0.6, 0.9),
}
#: Full levels (``--full``): more points along each family, to the same far ends.
FULL_LEVELS: dict[str, tuple[float, ...]] = {
    "axle": (0.001, 0.003, 0.01, 0.02, 0.03, 0.05, 0.07, 0.1),
    "pin_radius": (0.01, 0.03, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6),
    "rod_length": (0.001, 0.003, 0.01, 0.02, 0.03, 0.05, 0.07, 0.1),
    "disk_inertia": (0.01, 0.03, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9),
    "rod_mass": (0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0),
    "axle_friction": (0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 1.5, 3.0),
    "pin_friction": (0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 3.0),
    "axle_damping": (0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 3.0),
    "mu_spread": (0.01, 0.03, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9),
    "nu_spread": (0.01, 0.03, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9),
}

#: Families that change the geometry, where :func:`assembly_limit` applies.
GEOMETRIC = ("axle", "pin_radius", "rod_length")


def assembly_limit(family: str, case: Case, top: float = 1.0, rtol: float = 1e-6) -> float | None:
    """The level of a geometric family above which the mechanism no longer assembles, or None.

    Bisection of :meth:`linkage.twin.imperfections.Imperfections.check` (the geometry's own closure
    test, no simulation) on (0, ``top``] to a relative width ``rtol``; None where the mechanism
    assembles at ``top``. Raises ``ValueError`` for a family that does not change the geometry.
    """
    from linkage.catalog import R_PIN_DEFAULT, R_ROD_DEFAULT

    if family not in GEOMETRIC:
        raise ValueError(f"{family!r} does not change the geometry; the assembly limit is defined for "
                         f"{', '.join(GEOMETRIC)}")

    def builds(level: float) -> bool:
        try:
            family_imperfections(family, level, case).check(R_PIN_DEFAULT, R_ROD_DEFAULT)
        except ValueError:
            return False
        return True

    if builds(top):
        return None
    lo, hi = 0.0, float(top)
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if builds(mid) else (lo, mid)
    return hi


def family_device(case: dict[str, Any], family: str, level: float, settings: dict[str, Any],
                  seed: int) -> dict[str, Any]:
    """Measure the device of ``family`` at ``level`` (the Dask task; dicts in, a record out)."""
    from linkage.sweep.tasks import quiet_engine

    c = Case(**case)
    imp = family_imperfections(family, level, c) if level > 0 else None
    quiet_engine()
    rec = measure(c, imp, Settings(**settings), seed)
    rec.update(family=family, level=float(level))
    return rec


def sweep(case: Case, levels: dict[str, tuple[float, ...]], settings: Settings | None = None, seed: int = 0,
          *, store: str | os.PathLike | None = None, inline: bool = False, scheduler: str | None = None,
          workers: int | None = None, progress: bool = True) -> dict[str, Any]:
    """Every family of ``levels`` at its levels (plus the ideal twin at level 0) for ``case``.

    Returns ``{"case", "settings", "seed", "ideal": record, "families": {family: [records by
    level]}, "loss": {family: where_lost(...)}, "assembly_limit": {geometric family: level}}``.
    """
    settings = Settings() if settings is None else settings
    unknown = sorted(set(levels) - set(FAMILIES))
    if unknown:
        raise ValueError(f"unknown imperfection family {unknown[0]!r}; choose among {', '.join(FAMILIES)}")
    for fam, lv in levels.items():
        if not lv or any(not (isinstance(x, (int, float)) and math.isfinite(x) and x > 0) for x in lv):
            raise ValueError(f"levels of {fam} must be finite numbers > 0 (level 0, the ideal twin, is "
                             f"always measured), got {lv!r}")
    cd, sd = case.as_dict(), settings.as_dict()
    ident = {"kind": "one_at_a_time", "case": cd, "settings": sd, "seed": int(seed)}
    tasks = [("ideal", family_device, (cd, "axle", 0.0, sd, int(seed)))]
    tasks += [(f"{fam}-{lv!r}", family_device, (cd, fam, float(lv), sd, int(seed)))
              for fam, lvs in levels.items() for lv in sorted(lvs)]
    recs = run_devices(tasks, DeviceStore(store, ident), inline=inline, scheduler=scheduler, workers=workers,
                       progress=progress, desc=f"one at a time {case.key}")
    recs = stationarity.check(recs, {key: (stationarity.family_task, args) for key, _fn, args in tasks}, ident,
                              store=store, inline=inline, scheduler=scheduler, workers=workers, progress=progress,
                              desc=f"stationarity {case.key}")
    ideal = recs["ideal"]
    fams = {fam: [recs[f"{fam}-{lv!r}"] for lv in sorted(lvs) if f"{fam}-{lv!r}" in recs]
            for fam, lvs in levels.items()}
    return {"case": cd, "settings": sd, "seed": int(seed), "ideal": ideal, "families": fams,
            "loss": {fam: where_lost(ideal, rows) for fam, rows in fams.items()},
            "assembly_limit": {fam: assembly_limit(fam, case) for fam in levels if fam in GEOMETRIC}}


def where_lost(ideal: dict[str, Any], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Where a family's device stops being hyperbolic: the last level that is and the first that is not.

    ``{"last_hyperbolic": level or None, "first_lost": level or None, "fate": the fate there}``;
    level 0 is ``ideal``. None for ``first_lost`` means hyperbolic at every level measured.
    """
    last = 0.0 if fate_of(ideal) == "hyperbolic" else None
    for r in rows:
        if fate_of(r) == "hyperbolic":
            if last is not None:
                last = r["level"]
        else:
            return {"last_hyperbolic": last, "first_lost": r["level"], "fate": fate_of(r)}
    return {"last_hyperbolic": last, "first_lost": None, "fate": None}
