"""Layout of the kernels' parameter vector p, the integration modes and the kernels' status codes."""

from __future__ import annotations

from typing import Any

import numpy as np

#: The slots of the float64 parameter vector p, in order (one layout for every system of the shared
#: kernels; a system leaves the slots it does not use at their defaults). A new kernel parameter
#: is a new name here; its index constant below is what the compiled code reads.
LAYOUT: tuple[str, ...] = (
    "law",    # torque law code (linkage.catalog.LAWS[name].code), stored as a float
    "mu",     # gain mu
    "nu",     # saturation nu
    "r",      # pin radius r (exact)
    "R",      # rod length R (exact)
    "gamma",  # leak rate gamma (circuits)
    "Omega",  # reference frequency Omega (circuit (27))
    "h3",     # step of the centred difference of the Hessian of F (exact Jacobian), radians
)
INDEX: dict[str, int] = {name: i for i, name in enumerate(LAYOUT)}
NPAR = len(LAYOUT)
#: Values of the slots no parameter sets.
SLOT_DEFAULTS: dict[str, float] = {"h3": 6e-6}

# Indices into p (compile-time constants of the kernels).
P_LAW = INDEX["law"]
P_MU = INDEX["mu"]
P_NU = INDEX["nu"]
P_R = INDEX["r"]
P_RROD = INDEX["R"]
P_GAMMA = INDEX["gamma"]
P_OMEGA = INDEX["Omega"]
P_H3 = INDEX["h3"]

# Integration modes.
MODE_PROJECT = 0     # project onto the constraint after every step
MODE_RAISE = 1       # no projection; stop at the first step whose residual exceeds tol
MODE_TRACK = 2       # no projection; record the largest residual and carry on
MODE_FREE = 3        # unconstrained system: nothing to project or track
MODE_PROJECT_STATE = 4  # project the state after every step, but not the tangent vectors

# Status codes returned by the kernels.
OK, NONFINITE, DRIFT, MAXSTEPS, OFFSURFACE, BADINPUT = 0, 1, 2, 3, 4, 5


def pack(params: dict[str, Any], law_code: int | None = None) -> np.ndarray:
    """The kernels' parameter vector of ``params``.

    The parameter vector (NPAR,) of ``params`` (the names of :data:`LAYOUT` it has; others are
    ignored), the torque law's code in slot ``law``, :data:`SLOT_DEFAULTS` elsewhere, else 0.
    """
    p = np.zeros(NPAR)
    for name, v in SLOT_DEFAULTS.items():
        p[INDEX[name]] = v
    for name, v in params.items():
        if name in INDEX and name != "law":
            p[INDEX[name]] = v
    if law_code is not None:
        p[P_LAW] = law_code
    return np.ascontiguousarray(p, dtype=np.float64)
