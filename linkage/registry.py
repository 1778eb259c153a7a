"""One factory that builds any system of the project by name from the common parameters."""

from __future__ import annotations

from typing import Any

SYSTEMS = ("geodesic", "hinge", "exact", "twin", "potential", "circuit", "circuit-averaged")
TORQUES = ("none", "energy", "self")
#: Loop-closure regularisers of the twin (linkage.twin.closure): MuJoCo's own, or calibrated.
REGULARIZERS = ("mujoco", "calibrated")


def make_system(name: str, **params: Any):
    """Build the system ``name`` (one of :data:`SYSTEMS`) with keyword parameters.

    Common keywords (each system takes the subset that applies and rejects the rest with a
    ``TypeError`` naming it): ``torque`` (one of :data:`TORQUES`), ``mu``, ``nu``, ``W``,
    ``r``, ``R``, ``rod_mass``, ``gamma``, ``Omega``. Returns an object implementing
    :class:`analysis.System`.
    """
    if name not in SYSTEMS:
        raise ValueError(f"unknown system {name!r}; choose one of: {', '.join(SYSTEMS)}")
    torque = params.get("torque")
    if torque is not None and torque not in TORQUES:
        raise ValueError(f"unknown torque law {torque!r}; choose one of: {', '.join(TORQUES)}")
    if name == "twin":
        from linkage.twin import make_twin

        return make_twin(**params)
    from linkage.reduced import make_reduced

    return make_reduced(name, **params)
