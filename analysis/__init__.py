"""System-agnostic analysis tools (Lyapunov spectra, angle criterion, statistics, spectra).

Nothing here imports ``mujoco`` or ``linkage``: every tool works on the small
:class:`analysis.system.System` interface that the MuJoCo twin and every reduced ODE implement.
"""

from analysis.orbit import Orbit, sample_orbit
from analysis.system import System, check_system

__all__ = ["Orbit", "System", "check_system", "sample_orbit"]
