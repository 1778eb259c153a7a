"""What the constraint's softness does: solref swept from stiff to soft, next to the potential model (21)."""

from __future__ import annotations

from typing import Any

import numpy as np

import analysis
from linkage.compare.common import DT_REDUCED, make_model, place_state, spec

#: Loop-closure time constants tau (solref = (tau, 1)) of the sweep, stiff (the default 2e-3) to soft.
TAUS = (0.002, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
#: Engine timesteps that divide the sampling step DT_REDUCED (the sweep picks the largest <= tau / 2).
TIMESTEPS = (1e-3, 2e-3, 4e-3, 5e-3, 1e-2)
#: The r of the swept twin.
R_SOFT = 0.1


def timestep_for(tau: float) -> float:
    """Engine timestep of the sweep at time constant tau: the largest of TIMESTEPS <= tau / 2 (>= 1e-3)."""
    ok = [t for t in TIMESTEPS if t <= tau / 2.0 * (1 + 1e-12)]
    return max(ok) if ok else TIMESTEPS[0]


def soft_spec(tau: float) -> dict[str, Any]:
    """The twin of the sweep at time constant tau: full 12-D engine state (soft closure modes included)."""
    return spec("twin", r=R_SOFT, solref=(float(tau), 1.0), dt=timestep_for(tau), gap_tol=0.5,
                full_state=True)


def softness_point(s: dict[str, Any], torque: str, mu: float, nu: float, x_hinge: np.ndarray, *,
                   T_orbit: float, T_lyap: float, T_angles: float, transient: float) -> dict[str, Any]:
    """Closure residual spread, full Lyapunov spectrum and angle statistics of one model of the sweep.

    ``s`` is :func:`soft_spec` (twin, 12-D engine state: 4 mechanism directions and 8 of the soft
    loop closure) or the potential model (6-D). The closure residual is given in units of
    G = sum cos theta, so that twin and potential compare: for the twin 3 |F| / r (F the exact
    closure function of the disk angles, F ~ -(r/3) G near r = 0; 0 on the ideal mechanism), and
    the rod-end gap / R; for the potential model G itself. Exponents and angles are unrestricted
    (the full state space: a soft closure is real dynamics, not a constraint).
    """
    system = make_model(s, torque, mu, nu)
    if s["model"] == "twin":
        x0 = system.lift(place_state(x_hinge, s["r"]))
    else:
        x0 = np.array(x_hinge, dtype=float)
    orb = analysis.sample_orbit(system, x0, dt=DT_REDUCED, T=T_orbit, every=10, transient=transient)
    if not orb.complete:
        raise KeyboardInterrupt
    obs = system.observe(orb.X, orb.t)
    if s["model"] == "twin":
        g_units = 3.0 * np.abs(obs["F"]) / s["r"]
        gap = np.asarray(obs["residual"], float)
    else:
        g_units = np.abs(obs["G"])
        gap = np.full(1, np.nan)
    xa = np.array(orb.X[-1])
    ly = analysis.lyapunov_spectrum(system, xa, dt=DT_REDUCED, T=T_lyap, ortho_every=10, physical=False,
                                    nseg=10, tangent_transient=20.0, seed=0)
    an = analysis.hyperbolicity_angles(system, np.array(ly.x_final), dt=DT_REDUCED, T=T_angles, every=10,
                                       forward_transient=40.0, backward_transient=40.0, physical=False,
                                       seed=0)
    return {
        "spec": s, "residual_G_rms": float(np.sqrt(np.mean(g_units ** 2))),
        "residual_G_max": float(np.max(g_units)), "gap_rms": float(np.sqrt(np.mean(gap ** 2))),
        "gap_max": float(np.max(gap)), "W_mean": float(np.mean(obs["W"])),
        "exponents": ly.exponents, "stderr": ly.stderr, "phi": an.phi, "angle_stats": an.stats,
        "lambda1_forward": an.lambda1_forward,
    }


def softness_answer(points: list[dict[str, Any]], potential: dict[str, Any]) -> dict[str, Any]:
    """The answer of the sweep: does the minimum angle fall towards zero as tau grows?

    Compares the minimum and 1 % quantile of the angles of the softest twin with those of the
    stiffest and with the potential model's; a twin counts as hyperbolic at a point if its 1 %
    angle quantile stays above 0.05 rad (about 3 degrees) and its leading exponent is positive.
    """
    taus = [p["spec"]["solref"][0] for p in points]
    q01 = [p["angle_stats"]["phi_q01"] for p in points]
    pmin = [p["angle_stats"]["phi_min"] for p in points]
    lam1 = [float(p["exponents"][0]) for p in points]
    hyper = [bool(q > 0.05 and lam > 0) for q, lam in zip(q01, lam1)]
    pot_h = bool(potential["angle_stats"]["phi_q01"] > 0.05 and potential["exponents"][0] > 0)
    return {
        "tau": taus, "phi_min": pmin, "phi_q01": q01, "lambda1": lam1, "hyperbolic": hyper,
        "potential_phi_min": float(potential["angle_stats"]["phi_min"]),
        "potential_phi_q01": float(potential["angle_stats"]["phi_q01"]),
        "potential_hyperbolic": pot_h,
        "residual_G_rms": [p["residual_G_rms"] for p in points],
        "potential_residual_G_rms": float(potential["residual_G_rms"]),
        "breaks": bool(hyper[0] and not all(hyper)),
    }
