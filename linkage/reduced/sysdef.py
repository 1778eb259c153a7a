"""The contract of a reduced system: its definition (SystemDef), registered by its own module, checked and built by name."""

from __future__ import annotations

import dataclasses
import importlib
import pkgutil
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from linkage import catalog
from linkage.reduced import checks

#: Integration options every reduced system takes (not physical parameters; see ReducedSystem).
OPTIONS = ("project", "project_tangent", "drift_tol", "on_drift", "input_tol")


def _assembly(r: Any, R: Any) -> tuple[float, float]:
    from linkage.geometry import check_assembly

    return check_assembly(r, R)


#: Parameters checked together (each pair by one function returning both as floats), instead of
#: one by one with their linkage.catalog range.
JOINT_CHECKS: dict[tuple[str, ...], Callable[..., tuple[float, ...]]] = {("r", "R"): _assembly}


@dataclasses.dataclass(frozen=True, eq=False)
class SystemDef:
    """Everything :func:`build` needs to make the reduced system ``name`` (one entry per system).

    name : the registry name, a key of ``linkage.catalog.SYSTEM_INFO`` (whose ``state`` must equal
        ``state``). state : the names of the state's components.
    params : the physical keywords it takes besides ``torque`` (names of ``catalog.PARAMETERS``),
        in the order of ``system.params``.
    laws : the torque laws it takes (``()``: no ``torque`` keyword); ``torque``: the default law.
        With laws, ``mu`` and ``nu`` default to the law's paper values (``catalog.PAPER_MU``,
        ``PAPER_NU``) and apply only with a law, ``W`` only with ``"none"``.
    defaults : the defaults of the other parameters (read from ``linkage.catalog``).
    bounds : ``catalog.Parameter`` objects replacing the catalog's own range for this system.
    law_hint : the message for a law it does not take (``{torque}`` is replaced by the law).
    kernels : its :class:`linkage.reduced.kernels.Kernels` (``kernels.build``).
    default_dt : ``default_dt(params) -> float``, the step when the caller gives none.
    initial_state : ``initial_state(system, rng) -> x``, the rule of ``system.initial_state(seed)``.
    cls : the class built (default :class:`linkage.reduced.base.ReducedSystem`), as
        ``cls(definition, params, **options)``.
    make : instead of ``cls``: ``make(definition, params, options) -> system`` (a system with its
        own class and kernels, e.g. ``massive``).
    """

    name: str
    state: tuple[str, ...]
    params: tuple[str, ...] = ()
    laws: tuple[str, ...] = ()
    torque: str | None = None
    defaults: Mapping[str, float] = dataclasses.field(default_factory=dict)
    bounds: Mapping[str, catalog.Parameter] = dataclasses.field(default_factory=dict)
    law_hint: str = ""
    kernels: Any = None
    default_dt: Callable[[dict[str, Any]], float] | None = None
    initial_state: Callable[[Any, np.random.Generator], np.ndarray] | None = None
    cls: type | None = None
    make: Callable[[SystemDef, dict[str, Any], dict[str, Any]], Any] | None = None

    @property
    def accepts(self) -> frozenset[str]:
        """The keywords it takes (besides the integration options)."""
        return frozenset(self.params) | ({"torque"} if self.laws else set())

    @property
    def dim(self) -> int:
        """The state's dimension."""
        return len(self.state)

    def validate(self) -> None:
        """``ValueError`` naming what is missing or inconsistent (called by :func:`register`)."""
        where = f"SystemDef {self.name!r}"
        unknown = [k for k in self.params if k not in catalog.PARAMETERS]
        if unknown:
            raise ValueError(f"{where}: parameter(s) {unknown} are not in linkage.catalog.PARAMETERS; "
                             "add them there first (docs/CONTRIBUTING.md)")
        bad = [law for law in self.laws if law not in catalog.LAWS]
        if bad or (self.laws and self.torque not in self.laws) or (not self.laws and self.torque):
            raise ValueError(f"{where}: laws {self.laws} and default torque {self.torque!r} must be laws of "
                             f"linkage.catalog.LAWS, the default one of them")
        own = [k for k in self.params if not (self.laws and k in ("mu", "nu", "W"))]
        for pair in JOINT_CHECKS:
            if set(pair) & set(self.params) and not set(pair) <= set(self.params):
                raise ValueError(f"{where}: {pair} are checked together; take all of them or none")
        missing = [k for k in own if k not in self.defaults]
        if missing:
            raise ValueError(f"{where}: no default for {missing}")
        info = catalog.SYSTEM_INFO.get(self.name)
        if info is not None and tuple(info.state) != tuple(self.state):
            raise ValueError(f"{where}: state {self.state} differs from linkage.catalog.SYSTEM_INFO's "
                             f"{info.state}")
        if self.make is None and (self.kernels is None or self.default_dt is None or self.initial_state is None):
            raise ValueError(f"{where}: give kernels, default_dt and initial_state (or make)")

    # ------------------------------------------------------------------ parameters

    def check(self, given: Mapping[str, Any]) -> dict[str, Any]:
        """The checked physical parameters (defaults filled in) from the keywords ``given``.

        ``TypeError`` for a keyword that is unknown or does not apply (naming it), ``ValueError``
        for a bad value (naming the parameter).
        """
        name = self.name
        common = ("torque", *catalog.COMMON)
        unknown = sorted(set(given) - set(common))
        if unknown:
            raise TypeError(f"{name}: unknown parameter(s) {', '.join(unknown)}; the common parameters "
                            f"are {', '.join(common)} and the options {', '.join(OPTIONS)}")
        extra = sorted(set(given) - self.accepts)
        if extra:
            raise TypeError(f"{name}: parameter(s) {', '.join(extra)} do not apply to this system; it takes "
                            f"{', '.join(sorted(self.accepts))}")
        params: dict[str, Any] = {}
        torque = None
        if self.laws:
            torque = given.get("torque", self.torque)
            if not isinstance(torque, str) or torque not in catalog.LAWS:
                raise ValueError(f"torque must be one of {', '.join(catalog.LAWS)}, got {torque!r}")
            if torque not in self.laws:
                raise ValueError(self.law_hint.format(torque=torque) if self.law_hint else
                                 f"{name} takes the torque law(s) {', '.join(self.laws)}, got torque={torque!r}")
            if len(self.laws) > 1:
                params["torque"] = torque
            catalog.check_law_keywords(name, torque, given)
        done: set[str] = set()
        for key in self.params:
            if key in done:
                continue
            pair = next((p for p in JOINT_CHECKS if key in p), None)
            if pair is not None:
                values = JOINT_CHECKS[pair](*(given.get(k, self.defaults[k]) for k in pair))
                for k, v in zip(pair, values):
                    params[k] = v
                done.update(pair)
                continue
            if self.laws and key in ("mu", "nu", "W"):
                if (key == "W") != (torque == "none"):
                    continue
                default = (catalog.W_DEFAULT if key == "W" else
                           catalog.PAPER_MU[torque] if key == "mu" else catalog.PAPER_NU)
            else:
                default = self.defaults[key]
            value = given.get(key, default)
            if key == "W":
                params[key] = checks.kinetic_energy(value)
            else:
                params[key] = self.bounds.get(key, catalog.PARAMETERS[key]).check(value)
        return params

    def law(self, params: Mapping[str, Any]) -> str | None:
        """The torque law of checked parameters (the default where it is not recorded)."""
        return params.get("torque", self.torque) if self.laws else None

    # ------------------------------------------------------------------ building

    def build(self, **kw: Any):
        """The system with keywords ``kw`` (physical parameters and options; ``None`` values ignored)."""
        opts = {k: kw.pop(k) for k in OPTIONS if k in kw}
        params = self.check({k: v for k, v in kw.items() if v is not None})
        if self.make is not None:
            return self.make(self, params, opts)
        from linkage.reduced.base import ReducedSystem

        return (self.cls or ReducedSystem)(self, params, **opts)


# --------------------------------------------------------------------------- the registry

_REGISTRY: dict[str, SystemDef] = {}
_DISCOVERED = False


def register(definition: SystemDef) -> SystemDef:
    """Add ``definition`` to the registry (a module registers its systems when imported); returns it."""
    if not isinstance(definition, SystemDef):
        raise TypeError(f"register() takes a SystemDef, got {definition!r}")
    definition.validate()
    old = _REGISTRY.get(definition.name)
    if old is not None and old is not definition:
        raise ValueError(f"reduced system {definition.name!r} is registered already; choose another name "
                         f"(or unregister it first)")
    _REGISTRY[definition.name] = definition
    return definition


def unregister(name: str) -> None:
    """Remove ``name`` from the registry (tests of the contract)."""
    _REGISTRY.pop(name, None)


def _discover() -> None:
    """Import every module of linkage.reduced once, so that each registers its systems."""
    global _DISCOVERED
    if _DISCOVERED:
        return
    import linkage.reduced as pkg

    for mod in pkgutil.iter_modules(pkg.__path__):
        if not mod.name.startswith("_"):
            importlib.import_module(f"{pkg.__name__}.{mod.name}")
    _DISCOVERED = True


def names() -> tuple[str, ...]:
    """The registered reduced systems: those of linkage.catalog in its order, then any others."""
    _discover()
    order = {n: i for i, n in enumerate(catalog.SYSTEM_INFO)}
    return tuple(sorted(_REGISTRY, key=lambda n: (order.get(n, len(order)), n)))


def lookup(name: Any) -> SystemDef:
    """The definition of the reduced system ``name``; ``ValueError`` listing the systems if unknown."""
    if isinstance(name, str) and name in _REGISTRY:
        return _REGISTRY[name]
    known = names()
    if isinstance(name, str) and name in _REGISTRY:
        return _REGISTRY[name]
    raise ValueError(f"unknown reduced system {name!r}; choose one of: {', '.join(known)}")
