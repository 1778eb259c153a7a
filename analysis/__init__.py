"""System-agnostic analysis tools (Lyapunov spectra, angle criterion, CLVs, Floquet, statistics, spectra).

Nothing here imports ``mujoco`` or ``linkage``: every tool works on the small
:class:`analysis.system.System` interface that the MuJoCo twin and every reduced ODE implement.

One call::

    res = analysis.lyapunov_spectrum(system, dt=0.01, T=2000, transient=100)   # res.exponents, res.stderr
    ang = analysis.hyperbolicity_angles(system, dt=0.01, T=2000)               # ang.stats["phi_min"]

Low level (your own loop)::

    st = analysis.LyapunovStepper(system, dt=0.01, ortho_every=10)
    for _ in range(1000):
        st.step()                                                              # st.exponents, st.vectors
"""

from analysis.angles import AngleResult, angle_histogram, angle_statistics, hyperbolicity_angles
from analysis.clv import CLVResult, covariant_lyapunov_vectors, subspace_angle, vector_angle
from analysis.floquet import (
    FloquetResult,
    PeriodicOrbit,
    distance_to_orbit,
    floquet_exponents,
    floquet_spectrum,
    periodic_orbit,
    stability_threshold,
)
from analysis.lyapunov import LyapunovResult, lyapunov_spectrum
from analysis.orbit import Orbit, sample_orbit
from analysis.spectra import PowerSpectrum, power_spectrum, welch_spectrum
from analysis.stats import (
    Estimate,
    batch_means,
    energy_statistics,
    integrated_autocorrelation_time,
    series_statistics,
)
from analysis.system import System, check_system
from analysis.tangent import LyapunovStepper, TangentMap, qr_positive

__all__ = [
    "AngleResult",
    "CLVResult",
    "Estimate",
    "FloquetResult",
    "LyapunovResult",
    "LyapunovStepper",
    "Orbit",
    "PeriodicOrbit",
    "PowerSpectrum",
    "System",
    "TangentMap",
    "angle_histogram",
    "angle_statistics",
    "batch_means",
    "check_system",
    "covariant_lyapunov_vectors",
    "distance_to_orbit",
    "energy_statistics",
    "floquet_exponents",
    "floquet_spectrum",
    "hyperbolicity_angles",
    "integrated_autocorrelation_time",
    "lyapunov_spectrum",
    "periodic_orbit",
    "power_spectrum",
    "qr_positive",
    "sample_orbit",
    "series_statistics",
    "stability_threshold",
    "subspace_angle",
    "vector_angle",
    "welch_spectrum",
]
