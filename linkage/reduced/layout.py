"""Layout of the kernels' parameter vector p and the integer codes of the reduced systems."""

from __future__ import annotations

# System codes (the kernels dispatch on them).
HINGE, EXACT, POTENTIAL, CIRCUIT, AVERAGED = 0, 1, 2, 3, 4
#: State dimension of each system code.
DIMS = (6, 6, 6, 7, 7)
#: Whether the system code carries a holonomic constraint (projected after each step).
CONSTRAINED = (True, True, False, False, False)

# Indices into the float64 parameter vector p (the same layout for every system).
P_LAW = 0      # torque law code (linkage.reduced.torque.LAWS), stored as a float
P_MU = 1       # gain mu
P_NU = 2       # saturation nu
P_R = 3        # pin radius r (exact)
P_RROD = 4     # rod length R (exact)
P_GAMMA = 5    # leak rate gamma (circuits)
P_OMEGA = 6    # reference frequency Omega (circuit (27))
P_H3 = 7       # step of the centred difference of the Hessian of F (exact Jacobian), radians
NPAR = 8

# Integration modes.
MODE_PROJECT = 0     # project onto the constraint after every step
MODE_RAISE = 1       # no projection; stop at the first step whose residual exceeds tol
MODE_TRACK = 2       # no projection; record the largest residual and carry on
MODE_FREE = 3        # unconstrained system: nothing to project or track
MODE_PROJECT_STATE = 4  # project the state after every step, but not the tangent vectors
