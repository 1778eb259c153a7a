"""Resolutions of the report (quick, full, tiny): run lengths, sweep grids and video size, in time units."""

from __future__ import annotations

import dataclasses
from typing import Any

from linkage.catalog import CIRCUIT_DEFAULTS, PAPER, PAPER_MU, PAPER_NU, W_DEFAULT

#: The paper's parameter values (dimensionless), with the equation or figure they come from
#: (linkage.catalog.PAPER holds the sources of the shared ones).
NU = PAPER_NU                              # nu of Figs. 4-14
MU_ENERGY = PAPER_MU["energy"]             # Fig. 4 (law (15))
MU_SELF = PAPER_MU["self"]                 # Figs. 6, 10 (law (18), model (21))
MU_ANGLES_ENERGY = (MU_ENERGY, PAPER["mu_energy_strong"].value)   # Fig. 5
MU_ANGLES_SELF = (MU_SELF, PAPER["mu_self_strong"].value)         # Figs. 9, 14
MU_FIG11 = (0.06, 0.75)                    # Fig. 11
MU_FIG11_EXTRA = 0.45                      # added to Fig. 11: chaotic, below the transition
W_GEODESIC = W_DEFAULT                     # Fig. 2
KAPPA = PAPER["kappa"].value               # lambda = +- kappa sqrt(W) of the geodesic flow (8)
CIRCUIT = dict(CIRCUIT_DEFAULTS)           # eq. (30)
MU_CIRCUIT_NONHYPERBOLIC = PAPER["circuit_mu_nonhyperbolic"].value   # Fig. 24 (d)-(f), R1 = 2.5 kOhm
MU_POTENTIAL_TRANSITION = PAPER["mu_potential_transition"].value   # Figs. 12, 13: chaos -> limit cycle


def mu_grid(start: float, stop: float, step: float) -> tuple[float, ...]:
    """Values start, start + step, ..., <= stop, rounded to 10 digits (stop included when on the grid)."""
    if not (step > 0 and stop >= start):
        raise ValueError(f"mu_grid needs step > 0 and stop >= start, got {start}, {stop}, {step}")
    n = int((stop - start) / step + 1e-9) + 1
    return tuple(round(start + k * step, 10) for k in range(n))


@dataclasses.dataclass(frozen=True)
class Resolution:
    """How long and how fine every computation of the report is (times in the systems' time units).

    orbit_T / orbit_transient : trajectories on the Schwarz surface (Figs. 1, 11, 22).
    spectrum_T : recorded time of the power spectra (Figs. 2, 21). transient_T : the transients
    (Figs. 4, 6, 10), from the small initial velocity. waveform_T : Fig. 20.
    energy_* : the mean/std of W versus mu (Figs. 7, 12); lyap_* : exponents versus mu (Figs. 8,
    13, 23); ortho_time : time between re-orthonormalisations (and between two angles).
    angle_T : recorded time of one angle histogram (Figs. 5, 9, 14, 24).
    twin_* : the MuJoCo twin (its runs cost ~ 25 us of CPU per engine step of 1e-3).
    stated_lyap_T : the geodesic flow and the energy-surface oscillator (kappa = 0.70).
    twin_angle_interval : time between two of the twin's angles (None: ortho_time).
    twin_angle_align : alignment of the twin's forward vector before its recorded angles and of
    the adjoint after them (the analysis' default, 0.1 T, is 5 at T = 50: unconverged, the
    smallest angle then dips towards zero; 40 converges, docs/robustness.md). floquet_mu :
    the values of mu of the Floquet exponents of the uniform rotation of (21) (mu_c).
    video_* : the rendered video (video_start: model time skipped first; None: the transient, 80).
    dpi : of the PNG figures. compare_quick, compare_parts : passed to
    linkage.compare.run_comparison (its statistics and softness parts cost minutes of twin time
    each, so the quick report runs only the trajectory and convergence parts).
    """

    name: str
    orbit_T: float
    orbit_transient: float
    spectrum_T: float
    transient_T: float
    waveform_T: float
    energy_mu_hinge: tuple[float, ...]
    energy_mu_potential: tuple[float, ...]
    energy_T: float
    energy_transient: float
    lyap_mu_hinge: tuple[float, ...]
    lyap_mu_potential: tuple[float, ...]
    lyap_mu_circuit: tuple[float, ...]
    lyap_T: float
    lyap_transient: float
    ortho_time: float
    angle_T: float
    angle_transient: float
    stated_lyap_T: float
    twin_orbit_T: float
    twin_energy_mu: tuple[float, ...]
    twin_energy_T: float
    twin_energy_transient: float
    twin_lyap_T: float
    twin_angle_T: float            # 0: no twin histogram
    video_seconds: float
    video_fps: float
    video_size: tuple[int, int]
    compare_quick: bool
    compare_parts: tuple[str, ...] = ("trajectory", "convergence", "statistics", "softness")
    blocks: int = 10
    dpi: int = 110
    twin_angle_interval: float | None = None
    twin_angle_align: float = 40.0
    floquet_mu: tuple[float, ...] = mu_grid(0.02, 0.8, 0.01)
    video_start: float | None = None
    #: The electronic twin (ngspice, ~4 ms of CPU per tau): the orbit of Figs. 18, 19, 22 (d) (tau;
    #: Fig. 17 shows its first 50 tau), and the Monte Carlo: circuits per configuration of
    #: linkage.electronic.montecarlo.STUDY (0: the (26) mapping only) and tau per circuit.
    spice_T: float = 1000.0
    spice_mc_n: int = 6
    spice_mc_configs: tuple[str, ...] = ("rc1", "rc5_trim")
    spice_mc_T: float = 150.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready copy (tuples become lists)."""
        return dataclasses.asdict(self)


QUICK = Resolution(
    name="quick",
    orbit_T=1500.0, orbit_transient=300.0, spectrum_T=3000.0, transient_T=250.0,
    waveform_T=200.0,
    energy_mu_hinge=mu_grid(0.02, 0.60, 0.04), energy_mu_potential=mu_grid(0.02, 0.76, 0.04),
    energy_T=500.0, energy_transient=300.0,
    lyap_mu_hinge=mu_grid(0.04, 0.60, 0.04), lyap_mu_potential=mu_grid(0.04, 0.76, 0.04),
    lyap_mu_circuit=mu_grid(0.04, 0.52, 0.04),
    lyap_T=1000.0, lyap_transient=300.0, ortho_time=1.0,
    angle_T=4000.0, angle_transient=300.0, stated_lyap_T=2000.0,
    twin_orbit_T=400.0, twin_energy_mu=(0.06, 0.39), twin_energy_T=150.0,
    twin_energy_transient=150.0, twin_lyap_T=200.0, twin_angle_T=50.0, twin_angle_interval=0.2,
    video_seconds=8.0, video_fps=20.0, video_size=(640, 480), compare_quick=True,
    compare_parts=("trajectory", "convergence"),
)

FULL = Resolution(
    name="full",
    orbit_T=5000.0, orbit_transient=1000.0, spectrum_T=40000.0, transient_T=250.0,
    waveform_T=200.0,
    energy_mu_hinge=mu_grid(0.01, 0.60, 0.01), energy_mu_potential=mu_grid(0.01, 0.80, 0.01),
    energy_T=10000.0, energy_transient=1000.0,
    lyap_mu_hinge=mu_grid(0.02, 0.60, 0.02), lyap_mu_potential=mu_grid(0.02, 0.80, 0.02),
    lyap_mu_circuit=mu_grid(0.02, 0.52, 0.02),
    lyap_T=5000.0, lyap_transient=1000.0, ortho_time=0.5,
    angle_T=3000.0, angle_transient=1000.0, stated_lyap_T=10000.0,
    twin_orbit_T=2000.0, twin_energy_mu=mu_grid(0.02, 0.58, 0.08), twin_energy_T=2000.0,
    twin_energy_transient=300.0, twin_lyap_T=1000.0, twin_angle_T=300.0,
    video_seconds=20.0, video_fps=30.0, video_size=(640, 480), compare_quick=False,
    spice_T=5000.0, spice_mc_n=40, spice_mc_T=300.0,
    spice_mc_configs=("rc1", "rc5", "rc1_temp1", "temp", "diodes", "rc5_trim", "all_trim"),
)

#: For the tests: everything a few time units long, grids of two points.
TINY = Resolution(
    name="tiny",
    orbit_T=40.0, orbit_transient=10.0, spectrum_T=80.0, transient_T=20.0, waveform_T=10.0,
    energy_mu_hinge=(0.06, 0.3), energy_mu_potential=(0.06, 0.6), energy_T=20.0,
    energy_transient=10.0,
    lyap_mu_hinge=(0.06, 0.3), lyap_mu_potential=(0.06, 0.6), lyap_mu_circuit=(0.07497, 0.3),
    lyap_T=10.0, lyap_transient=5.0, ortho_time=1.0,
    angle_T=8.0, angle_transient=5.0, stated_lyap_T=10.0,
    twin_orbit_T=4.0, twin_energy_mu=(0.06,), twin_energy_T=2.0, twin_energy_transient=1.0,
    twin_lyap_T=2.0, twin_angle_T=0.0,
    video_seconds=0.4, video_fps=10.0, video_size=(160, 120), compare_quick=True,
    compare_parts=("trajectory",), blocks=2, dpi=40, floquet_mu=(0.3, 0.6), video_start=2.0,
    spice_T=60.0, spice_mc_n=0,
)

RESOLUTIONS = {r.name: r for r in (QUICK, FULL, TINY)}


def resolution(name: str) -> Resolution:
    """The resolution called ``name`` (quick, full or tiny); ``ValueError`` naming the choices."""
    if name not in RESOLUTIONS:
        raise ValueError(f"unknown report resolution {name!r}; choose one of {', '.join(RESOLUTIONS)}")
    return RESOLUTIONS[name]
