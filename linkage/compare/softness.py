"""What the constraint's softness does: solref swept from stiff to soft, next to the potential model (21)."""

from __future__ import annotations

from typing import Any

import numpy as np

import analysis
from linkage.compare.common import DT_REDUCED, make_model, place_state, spec

#: Engine timesteps that divide the sampling step DT_REDUCED (the sweep picks the largest <= tau / 2).
TIMESTEPS = (1e-3, 2e-3, 4e-3, 5e-3, 1e-2)
#: Bumped when the softness computation changes (part of the cache key of its points).
SOFT_VERSION = 2
#: The r of the swept twin.
R_SOFT = 0.1


def timestep_for(tau: float) -> float:
    """Engine timestep of the sweep at time constant tau: the largest of TIMESTEPS <= tau / 2 (>= 1e-3)."""
    ok = [t for t in TIMESTEPS if t <= tau / 2.0 * (1 + 1e-12)]
    return max(ok) if ok else TIMESTEPS[0]


def soft_spec(tau: float, dampratio: float = 1.0, regularizer: str = "mujoco") -> dict[str, Any]:
    """The twin of the sweep at solref = (tau, dampratio): full 12-D engine state (soft closure modes included).

    With MuJoCo's regulariser (``"mujoco"``) the closure mode that moves the disks has an effective
    impedance d_eff ~ 0.7 (:mod:`linkage.twin.closure`): it decays at d_eff / tau, rings, and the
    mechanism's unconstrained acceleration leaks into it, so the residual grows ~ tau^2. With
    ``"calibrated"`` every mode has solimp's impedance (0.9999): the residual obeys
    r'' + (2/tau) r' + r / (tau dampratio)^2 = 1e-4 (forcing) and stays small at any tau.
    """
    s = spec("twin", r=R_SOFT, solref=(float(tau), float(dampratio)), dt=timestep_for(tau), gap_tol=0.9,
             full_state=True)
    if regularizer != "mujoco":
        s["regularizer"] = regularizer   # absent for MuJoCo's own: the cache keys of the first sweeps stay
    return s


def series_of(s: dict[str, Any]) -> str:
    """The sweep a twin specification belongs to: ``damped`` (tau, 1), ``spring`` (tau, 1/tau) or ``calibrated``."""
    if s.get("regularizer", "mujoco") == "calibrated":
        return "calibrated"
    return "damped" if s["solref"][1] == 1.0 else "spring"


def slow_mode(s: dict[str, Any], torque: str, mu: float, nu: float, x_hinge: np.ndarray) -> dict[str, Any]:
    """Effective impedance and rate (1/time) of the slowest closure mode of twin ``s`` at the common point."""
    from linkage.twin import closure_modes

    system = make_model(s, torque, mu, nu)
    modes = closure_modes(system, system.lift(place_state(x_hinge, s["r"])))
    rate = modes.slowest_rate
    return {"impedance": float(modes.impedance[0]), "nominal_impedance": modes.nominal_impedance,
            "rate": [rate.real, rate.imag]}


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
    from linkage.twin import TwinInstabilityError

    try:
        return _point(s, torque, mu, nu, x_hinge, T_orbit=T_orbit, T_lyap=T_lyap, T_angles=T_angles,
                      transient=transient)
    except TwinInstabilityError as exc:  # the loops come apart: record it, it is a result too
        return {"spec": s, "failed": str(exc)}


def _point(s: dict[str, Any], torque: str, mu: float, nu: float, x_hinge: np.ndarray, *,
           T_orbit: float, T_lyap: float, T_angles: float, transient: float) -> dict[str, Any]:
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
                                    nseg=10, tangent_transient=50.0, seed=0)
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


#: A run counts as hyperbolic if its smallest angle stays above this (radians, about 3 degrees) and
#: its leading exponent is positive. The paper's hyperbolic cases have smallest angles of 0.13-0.2 rad.
PHI_HYPERBOLIC = 0.05


def _is_hyperbolic(p: dict[str, Any]) -> bool:
    return bool(p["angle_stats"]["phi_min"] > PHI_HYPERBOLIC and p["exponents"][0] > 0)


def softness_answer(points: list[dict[str, Any]], potential: dict[str, Any]) -> dict[str, Any]:
    """The answer of the sweep: does the smallest angle fall towards zero as the closure softens.

    ``points`` are :func:`softness_point` results of twins with solref (tau, 1) (the ``damped``
    series, stiff to soft), (tau, 1/tau) (the ``spring`` series: undamped-like closure of
    natural frequency 1, the potential model's scale), both with MuJoCo's regulariser, and
    (tau, 1) with the calibrated one (the ``calibrated`` series; ``breaks_calibrated``,
    ``tau_break_calibrated``). A point is hyperbolic if its smallest
    angle exceeds :data:`PHI_HYPERBOLIC` and its leading exponent is positive. ``breaks``: the
    stiffest damped point is hyperbolic and some softer one is not; ``tau_break``: the smallest
    such tau. Points whose loops came apart (``failed``) are listed in ``failed`` and left out.
    """
    failed = [list(p["spec"]["solref"]) for p in points if "failed" in p]
    ok = [p for p in points if "failed" not in p]
    series = {}
    for name in ("damped", "spring", "calibrated"):
        pts = sorted((p for p in ok if series_of(p["spec"]) == name), key=lambda p: p["spec"]["solref"][0])
        series[name] = {
            "tau": [p["spec"]["solref"][0] for p in pts], "dampratio": [p["spec"]["solref"][1] for p in pts],
            "phi_min": [p["angle_stats"]["phi_min"] for p in pts],
            "phi_q01": [p["angle_stats"]["phi_q01"] for p in pts],
            "lambda1": [float(p["exponents"][0]) for p in pts],
            "closure_exponent": [float(p["exponents"][4]) for p in pts],
            "residual_G_rms": [p["residual_G_rms"] for p in pts],
            "hyperbolic": [_is_hyperbolic(p) for p in pts],
            "impedance": [p.get("slow_mode", {}).get("impedance") for p in pts],
        }

    def _breaks(d):
        b = bool(d["hyperbolic"] and d["hyperbolic"][0] and not all(d["hyperbolic"]))
        return b, (next((t for t, h in zip(d["tau"], d["hyperbolic"]) if not h), None) if b else None)

    breaks, tau_break = _breaks(series["damped"])
    breaks_cal, tau_break_cal = _breaks(series["calibrated"])
    return {
        **series,
        "potential_phi_min": float(potential["angle_stats"]["phi_min"]),
        "potential_phi_q01": float(potential["angle_stats"]["phi_q01"]),
        "potential_hyperbolic": _is_hyperbolic(potential),
        "potential_residual_G_rms": float(potential["residual_G_rms"]),
        "breaks": breaks, "tau_break": tau_break, "failed": failed,
        "breaks_calibrated": breaks_cal, "tau_break_calibrated": tau_break_cal,
    }
