"""One built device measured: the twin with its imperfections, <W>, lambda1..4, the angle quantiles, and its fate.

A device's record (JSON-ready) holds ``W_mean`` / ``W_err`` (kinetic energy, batch means),
``lyapunov`` / ``lyapunov_err`` (the 4 physical exponents, 1/time, standard errors over segments),
``phi_min``, ``phi_q001``, ``phi_q01`` (radians, the angle criterion's minimum and 0.1 %, 1 %
quantiles), ``lambda1_forward`` and ``fate``: ``"rest"`` (W below :data:`W_REST_FRACTION` of the
law's scale mu / nu: friction pinned the disks), ``"regular"`` (lambda1 not above
max(2 err, :data:`LAMBDA_MIN`): a cycle or a torus), ``"chaotic, not hyperbolic"`` (the 0.1 %
quantile of phi below :data:`PHI_HYPERBOLIC`) or ``"hyperbolic"``; the Monte Carlo and the sweeps
then overturn a chaotic fate to ``"decays"`` where the energy drains after the run
(:mod:`linkage.robustness.stationarity`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import numpy as np

from linkage.robustness.tolerances import Case
from linkage.twin.imperfections import Imperfections

#: A device is at rest if its mean kinetic energy is below this fraction of mu / nu (the ideal
#: attractor's <W> is about 0.2-0.5 mu / nu).
W_REST_FRACTION = 0.01
#: The smallest largest exponent (1/time) read as chaos, and the standard errors it must exceed
#: (2: a short run's error bar is itself uncertain; a cycle passes for chaos at about 2.5 %).
LAMBDA_MIN = 0.005
LAMBDA_SIGMAS = 2.0
#: A chaotic device is hyperbolic if the 0.1 % quantile of the angle phi exceeds this (radians):
#: 2 degrees, the threshold below which the report reads a histogram as reaching zero
#: (linkage.report.measures.angle_verdict).
PHI_HYPERBOLIC = math.radians(2.0)
#: Alignment of the angle criterion's vectors at both ends (time units): 40 converges the twin's
#: angles at the paper's parameters, 20 does not (Settings.angle_align).
ANGLE_ALIGN = 40.0
#: The fates, in the order figures and tables list them.
#: "does not assemble": the imperfect geometry has no loop closure (the geometry's own error).
#: "decays": hyperbolic or chaotic over the run but its energy drains over two long windows after it
#: (linkage.robustness.stationarity): a slow transient toward rest, not an attractor.
FATES = ("hyperbolic", "chaotic, not hyperbolic", "regular", "decays", "rest", "does not assemble", "failed")
#: The fates of a device that could not be measured (no exponents, no angles).
UNMEASURED = ("does not assemble", "failed")


@dataclasses.dataclass(frozen=True)
class Settings:
    """How long a device runs (time units): the ideal twin's transient, the device's settling, then the spectrum and the angles.

    dt : analysis step (a multiple of the engine timestep 1e-3). T : averaging time of the spectrum
    and the span of the recorded angles. transient : the ideal twin's time from
    ``initial_state(seed)`` onto its attractor. settle : the device's own time from there, before
    it is measured (its attractor, if it has one nearby; friction may stop it).
    ortho_every : steps per QR (one tangent interval; 10 x 0.01 = 0.1 time units, the twin's
    ``ortho_time``). blocks : segments / batches of the error bars. tangent_transient : time the
    spectrum's random frame aligns before averaging (the analysis' default, 0.05 T, is too short
    for a short T: the frame has not converged and lambda2 comes out beside lambda1).
    angle_align : alignment time of the angle criterion's forward vector before the recorded span
    and of its adjoint after it (not recorded). The analysis' default, min(0.1 T, 100), is 2 time
    units at T = 20: the ideal twin's smallest angle then comes out near zero (0.006 rad, law (15),
    mu = 0.12) where aligned vectors give 0.26; over the same span 40 and 80 give the same angles to
    1e-3 rad and 20 does not (docs/robustness.md, "Alignment").
    """

    T: float = 40.0
    transient: float = 150.0
    settle: float = 30.0
    tangent_transient: float = 10.0
    angle_align: float = ANGLE_ALIGN
    dt: float = 0.01
    ortho_every: int = 10
    blocks: int = 5

    def __post_init__(self) -> None:
        for name in ("T", "transient", "settle", "tangent_transient", "angle_align", "dt"):
            v = getattr(self, name)
            positive = name in ("T", "dt")
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or not (v > 0 if positive else v >= 0):
                raise ValueError(f"{name} must be a finite number {'> 0' if positive else '>= 0'} "
                                 f"(time units), got {v!r}")
            object.__setattr__(self, name, float(v))
        for name in ("ortho_every", "blocks"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < (2 if name == "blocks" else 1):
                raise ValueError(f"{name} must be an integer >= {2 if name == 'blocks' else 1}, got {v!r}")
        if self.T < self.blocks * self.dt * self.ortho_every:
            raise ValueError(f"T = {self.T:g} holds fewer QR intervals than blocks = {self.blocks}; lengthen T")

    def engine_steps(self, timestep: float = 1e-3) -> float:
        """Engine steps of one device, nominal runs only (the tangent maps add their finite differences)."""
        a = self.angle_align
        b = self.tangent_transient
        return (self.transient + 3 * self.settle + b + 2 * self.T + 2 * (a + self.T + a)) / timestep

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return dataclasses.asdict(self)


def device(case: Case, imperfections: Imperfections | None, **twin: Any):
    """The twin of one built device (:func:`linkage.registry.make_system`, so its speed-ups apply)."""
    from linkage.registry import make_system

    return make_system("twin", torque=case.torque, mu=case.mu, nu=case.nu,
                       imperfections=imperfections, **twin)


def fate(rec: dict[str, Any], case: Case) -> str:
    """The fate of a measured device (see the module docstring)."""
    if "error" in rec:
        return "does not assemble" if "do not assemble" in rec["error"] else "failed"
    if rec["W_mean"] < W_REST_FRACTION * case.mu / case.nu:
        return "rest"
    lam, err = rec["lyapunov"][0], rec["lyapunov_err"][0]
    if not lam > max(LAMBDA_SIGMAS * (err if math.isfinite(err) else 0.0), LAMBDA_MIN):
        return "regular"
    if not rec["phi_q001"] > PHI_HYPERBOLIC:
        return "chaotic, not hyperbolic"
    return "hyperbolic"


def fate_of(rec: dict[str, Any]) -> str:
    """The fate of a stored record (one stored before "does not assemble" existed reads so from its error)."""
    f = rec.get("fate", "failed")
    if f == "failed" and "do not assemble" in str(rec.get("error", "")):
        return "does not assemble"
    return f


def start(case: Case, imp: Imperfections, settings: Settings, seed: int) -> tuple[Any, np.ndarray]:
    """(the device's system, its state after the settle): the ideal twin's ``transient`` from ``initial_state(seed)``, then the device's ``settle``."""
    s = settings
    ideal = device(case, None)
    x0 = ideal.initial_state(seed)
    if s.transient > 0:
        x0 = ideal.advance(x0, 0.0, s.dt, max(1, round(s.transient / s.dt)))
    sys_ = ideal if imp.is_ideal else device(case, imp)
    if s.settle > 0:
        x0 = sys_.advance(x0, 0.0, s.dt, max(1, round(s.settle / s.dt)))
    return sys_, x0


def measure(case: Case, imperfections: Imperfections | None, settings: Settings, seed: int) -> dict[str, Any]:
    """Measure one device; a failing engine gives ``{"fate": "failed", "error": ...}``, a geometry without closure ``"does not assemble"``.

    The ideal twin runs ``transient`` from ``initial_state(seed)`` onto its attractor; the device
    starts there (the question is whether the attractor survives the imperfections, not whether
    the device starts itself: friction can hold a disk at the paper's small initial speed) and runs
    ``settle``; the spectrum, the energy and the angles then follow the same orbit start. With no
    imperfection the device is the ideal twin itself. Returns the record of the module docstring
    (plus ``wall_s`` and ``imperfections``).
    """
    import analysis
    from analysis.stats import batch_means
    from linkage.twin import TwinInstabilityError

    t0 = time.perf_counter()
    imp = imperfections if imperfections is not None else Imperfections()
    rec: dict[str, Any] = {"seed": int(seed), "case": case.as_dict(), "imperfections": imp.nonzero()}
    s = settings
    try:
        sys_, x0 = start(case, imp, s, seed)
        lya = analysis.lyapunov_spectrum(sys_, x0, dt=s.dt, T=s.T, ortho_every=s.ortho_every, nseg=s.blocks,
                                         tangent_transient=s.tangent_transient, seed=seed)
        orbit = analysis.sample_orbit(sys_, x0, dt=s.dt, T=s.T, every=s.ortho_every)
        W = np.asarray(sys_.observe(orbit.X)["W"], dtype=float)
        wm = batch_means(W, s.blocks, np.mean)
        ang = analysis.hyperbolicity_angles(sys_, x0, dt=s.dt, T=s.T, every=s.ortho_every, seed=seed,
                                            forward_transient=s.angle_align, backward_transient=s.angle_align)
    except (TwinInstabilityError, ValueError, FloatingPointError) as exc:
        rec.update(error=f"{type(exc).__name__}: {str(exc).splitlines()[0][:300]}")
        rec["fate"] = fate(rec, case)
        rec["wall_s"] = time.perf_counter() - t0
        return rec
    rec.update(
        W_mean=float(wm.value), W_err=float(wm.stderr),
        lyapunov=[float(v) for v in lya.exponents], lyapunov_err=[float(v) for v in lya.stderr],
        phi_min=float(ang.stats["phi_min"]), phi_q001=float(ang.stats["phi_q001"]),
        phi_q01=float(ang.stats["phi_q01"]), n_angles=int(ang.stats["n"]),
        lambda1_forward=float(ang.lambda1_forward), wall_s=time.perf_counter() - t0,
    )
    rec["fate"] = fate(rec, case)
    return rec
