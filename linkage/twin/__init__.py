"""The MuJoCo mechanical twin of the triple linkage: MJCF builder, exact state conversions, System."""

from __future__ import annotations

from typing import Any

from linkage.catalog import PARAMETERS, check_law_keywords
from linkage.twin.builder import MODEL_XML, SCENE_XML, TwinParams, build_model, build_spec, to_xml
from linkage.twin.closure import ClosureModes, closure_modes, steady_residual, stretched_lift
from linkage.twin.imperfections import Imperfections, TableTop
from linkage.twin.system import TwinFullSystem, TwinInstabilityError, TwinSystem

__all__ = [
    "MODEL_XML",
    "SCENE_XML",
    "ClosureModes",
    "Imperfections",
    "TableTop",
    "TwinFullSystem",
    "TwinInstabilityError",
    "TwinParams",
    "TwinSystem",
    "build_model",
    "build_spec",
    "closure_modes",
    "make_twin",
    "steady_residual",
    "stretched_lift",
    "to_xml",
]

#: make_twin keyword -> TwinParams field (the common keywords of linkage.registry and the twin's own).
_PARAM_KEYS = {
    "torque": "torque", "mu": "mu", "nu": "nu", "r": "r", "R": "R", "rod_mass": "rod_mass",
    "dt": "timestep", "integrator": "integrator", "solref": "solref", "solimp": "solimp",
    "disk_inertia": "disk_inertia", "rod_radius": "rod_radius", "tolerance": "tolerance",
    "iterations": "iterations", "regularizer": "regularizer", "imperfections": "imperfections",
}
#: System options (not model parameters).
_OPTIONS = ("W", "full_state", "input_tol", "rate_tol", "fd_scheme", "fd_eps", "threads", "gap_tol",
            "cache_size", "ledger_size")
#: The System's surface tolerances (input_tol, rate_tol, gap_tol) for a geometrically imperfect
#: twin: its disk coordinates are converted with the ideal mechanism's formulas, which then miss
#: its closure surface by up to the geometry's displacement s (relative to R); each tolerance is
#: widened to its default plus ``GEOMETRIC_SLACK`` s (rate_tol: per unit speed of the disks).
GEOMETRIC_SLACK = 20.0


def make_twin(**params: Any) -> TwinSystem | TwinFullSystem:
    """Build the twin as an :class:`analysis.System`.

    Common keywords: ``torque`` (``"none"``, ``"energy"`` = law (15), ``"self"`` = law (18);
    default ``"self"``), ``mu``, ``nu`` (defaults: the paper's, 0.12 / 0.06 and 1.5; not with
    torque ``"none"``), ``r`` (pin radius, default 0.1 as for ``exact``), ``R`` (rod length, 1),
    ``rod_mass`` (0.01), ``W`` (initial kinetic energy, torque ``"none"`` only, default 0.3).
    Twin keywords: ``dt`` (engine timestep, 1e-3), ``integrator`` (``"RK4"``), ``solref``,
    ``solimp``, ``disk_inertia`` (1), ``rod_radius``, ``tolerance``, ``iterations`` (solver),
    ``regularizer`` (``"mujoco"``, or ``"calibrated"``: see :mod:`linkage.twin.closure`);
    options ``full_state`` (True: the 12-D engine state, :class:`TwinFullSystem`), ``input_tol``,
    ``rate_tol``, ``fd_scheme`` (finite differences of the tangent map: ``"forward"``, the default,
    or ``"central"``, the 12-D twin's default), ``fd_eps`` (their increment; default 1e-6 forward, 1e-5 central),
    ``threads`` (rollout threads of the tangent map; default ``$LINKAGE_TWIN_THREADS``, else 1
    inside a Dask worker, else min(2, cores)), ``gap_tol`` (largest closure residual / R accepted,
    default 1e-4), ``cache_size``, ``ledger_size``; ``imperfections`` (an
    :class:`~linkage.twin.imperfections.Imperfections` or a dict of its fields: per-disk
    manufacturing tolerances and bearing friction, docs/robustness.md; with geometric ones the
    surface tolerances widen by :data:`GEOMETRIC_SLACK` times their displacement). The common
    physical keywords are checked by ``linkage.catalog.PARAMETERS`` first. Keywords given as
    ``None`` are ignored; unknown ones raise ``TypeError`` naming them. See docs/twin.md.
    """
    given = {k: v for k, v in params.items() if v is not None}
    unknown = sorted(set(given) - set(_PARAM_KEYS) - set(_OPTIONS))
    if unknown:
        raise TypeError(f"twin: unknown parameter(s) {', '.join(unknown)}; the twin takes "
                        f"{', '.join(list(_PARAM_KEYS) + list(_OPTIONS))}")
    torque = given.get("torque", "self")
    check_law_keywords("twin", torque, given)
    for k in sorted(set(given) & set(PARAMETERS)):
        PARAMETERS[k].check(given[k])
    fields = {_PARAM_KEYS[k]: v for k, v in given.items() if k in _PARAM_KEYS}
    fields.setdefault("torque", torque)
    for k in ("solref", "solimp"):
        if k in fields:
            try:
                fields[k] = tuple(float(x) for x in fields[k])
            except (TypeError, ValueError):
                raise TypeError(f"{k} must be a sequence of numbers, got {fields[k]!r}") from None
    p = TwinParams(**fields)
    opts = {k: given[k] for k in _OPTIONS if k in given}
    if p.imperfections is not None and p.imperfections.is_geometric:
        s = GEOMETRIC_SLACK * p.imperfections.geometric_scale(p.r, p.R)
        for k, default in (("input_tol", 1e-6), ("rate_tol", 1e-5), ("gap_tol", 1e-4)):
            opts.setdefault(k, default + s)
    full = opts.pop("full_state", False)
    if not isinstance(full, bool):
        raise TypeError(f"full_state must be True or False, got {full!r}")
    geometric = p.imperfections is not None and p.imperfections.is_geometric
    if full:
        if geometric:
            raise ValueError("full_state=True does not take geometric imperfections (axle offsets, pin "
                             "radii, rod lengths): the 12-D twin converts states with the ideal "
                             "mechanism's formulas; use the disk state (full_state=False)")
        for k in ("cache_size", "ledger_size"):
            opts.pop(k, None)
        return TwinFullSystem(p, **opts)
    if geometric:
        from linkage.twin.imperfect import ImperfectTwinSystem

        return ImperfectTwinSystem(p, **opts)
    return TwinSystem(p, **opts)
