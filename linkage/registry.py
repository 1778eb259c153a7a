"""One factory that builds any system of the project by name from the common parameters."""

from __future__ import annotations

from typing import Any

from linkage import catalog
from linkage.catalog import REGULARIZERS, SYSTEMS, TORQUES

__all__ = ["REGULARIZERS", "SYSTEMS", "TORQUES", "make_system"]


def make_system(name: str, **params: Any):
    """Build the system ``name`` with keyword parameters.

    ``name`` is one of :data:`SYSTEMS`, the names of ``linkage.catalog.SYSTEM_INFO``.

    Common keywords (each system takes the subset that applies and rejects the rest with a
    ``TypeError`` naming it): ``torque`` (one of :data:`TORQUES`), ``mu``, ``nu``, ``W``,
    ``r``, ``R``, ``rod_mass``, ``rod_radius``, ``disk_inertia``, ``gamma``, ``Omega``
    (``linkage.catalog.PARAMETERS``). ``"twin"`` is :func:`linkage.twin.make_twin`,
    ``"circuit-spice"`` :func:`linkage.electronic.make_circuit_spice` (it raises
    ``linkage.electronic.NgspiceNotFound`` without ngspice); every other name is the reduced
    system its module registered (:func:`linkage.reduced.make_reduced`).
    Returns an object implementing :class:`analysis.System`.
    """
    known = tuple(catalog.SYSTEM_INFO)  # read at call time: the catalog is the one list of names
    if not isinstance(name, str) or name not in known:
        raise ValueError(f"unknown system {name!r}; choose one of: {', '.join(known)}")
    # the choice-valued common keywords (isinstance first: a list or dict value is no choice, and
    # must not reach a hash lookup)
    for key, choices, what in (("torque", TORQUES, "torque law"), ("regularizer", REGULARIZERS, "regularizer")):
        v = params.get(key)
        if v is not None and not (isinstance(v, str) and v in choices):
            raise ValueError(f"unknown {what} {v!r} ({key}); choose one of: {', '.join(choices)}")
    if name == "twin":
        from linkage.twin import make_twin

        return make_twin(**params)
    if name == "circuit-spice":
        from linkage.electronic import make_circuit_spice

        return make_circuit_spice(**params)
    from linkage.reduced import make_reduced

    return make_reduced(name, **params)
