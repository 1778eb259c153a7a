"""The uniform rotation of the potential model (21): the orbit, its Floquet exponents (shooting and co-rotating frame), mu_c, and the time an orbit takes to settle onto it."""

from __future__ import annotations

import math

import numpy as np

from linkage.catalog import PAPER_NU

#: Step of the shooting runs (time units).
FLOQUET_DT = 0.005


def mu_c_closed_form(nu: float) -> float:
    """The mu where the uniform rotation of (21) turns stable.

    The real co-rotating eigenvalue vanishes where 4 mu^2 + mu / nu = 3/2 (docs/analysis.md).
    """
    return (-1.0 / nu + math.sqrt(1.0 / nu**2 + 24.0)) / 8.0


def uniform_rotation(mu: float, nu: float = PAPER_NU):
    """The potential model (21) and its uniform rotation: ``(system, x0 (6,), period)``.

    The rotation is theta_k = phi - 2 pi k / 3, |theta_dot_k| = sqrt(mu / nu).
    """
    from linkage.reduced import make_reduced

    s = make_reduced("potential", torque="self", mu=mu, nu=nu)
    w = math.sqrt(mu / nu)
    x0 = np.array([0.0, -2.0 * math.pi / 3.0, -4.0 * math.pi / 3.0, w, w, w])
    return s, x0, 2.0 * math.pi / w


def floquet_at(mu: float, nu: float = PAPER_NU):
    """The :class:`analysis.floquet.FloquetResult` of the uniform rotation of (21) at ``mu`` (shooting, step FLOQUET_DT)."""
    from analysis.floquet import floquet_exponents

    s, x0, T = uniform_rotation(mu, nu)
    return floquet_exponents(s, x0, T, dt=FLOQUET_DT, wrap=(0, 1, 2))


def rotating_frame_exponents(mu: float, nu: float = PAPER_NU) -> np.ndarray:
    """Floquet exponents (6,), descending, of theta_k = w t - 2 pi k/3 (w^2 = mu/nu) in model (21), derived by hand.

    Perturbations along (1,1,1): 0 (phase) and -2 mu (d/dv of (mu - nu v^2) v at v = w). In the
    plane normal to it the coupling -(3/2) n n^T rotates with n at rate w; in the co-rotating frame
    eta'' + (2 w J + 2 mu) eta' + (-w^2 + 2 mu w J + (3/2) e1 e1^T) eta = 0 has constant coefficients.
    """
    w = math.sqrt(mu / nu)
    J = np.array([[0.0, -1.0], [1.0, 0.0]])
    I2 = np.eye(2)
    K = w * w * I2 - 2 * mu * w * J - 1.5 * np.diag([1.0, 0.0])
    C = -(2 * w * J + 2 * mu * I2)
    A = np.block([[np.zeros((2, 2)), I2], [K, C]])
    return np.sort(np.concatenate([np.linalg.eigvals(A).real, [0.0, -2 * mu]]))[::-1]


def chaotic_lifetime(mu: float, seed: int, T: float, chunk: float = 100.0, settle: float = 3000.0,
                     nu: float = PAPER_NU) -> float:
    """Time until the orbit of (21) from ``initial_state(seed)`` settles on a uniform rotation (inf if not by T).

    On any image of the uniform rotation under the model's symmetries (permutations, sign flips of
    single angles) W = 3 w^2 / 2 = 3 mu / (2 nu) exactly; settled = within 1e-3 of it for
    ``settle`` time units without a break. Times in time units; the orbit is sampled every 0.1.
    """
    import analysis
    from linkage.reduced import make_reduced

    s = make_reduced("potential", mu=mu, nu=nu)
    Wc = 1.5 * mu / nu
    x, t, last_off = s.initial_state(seed), 0.0, 0.0
    while t < T:
        o = analysis.sample_orbit(s, x, dt=0.02, T=chunk, every=5, t0=t)
        W = s.observe(o.X, o.t)["W"]
        x, t = o.X[-1], float(o.t[-1])
        if np.max(np.abs(W - Wc)) > 1e-3 * Wc:
            last_off = t
        elif t - last_off >= settle:
            return last_off
    return math.inf
