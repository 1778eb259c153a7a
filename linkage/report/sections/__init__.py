"""The report's sections in page order: one function per group of the paper's figures (``SECTIONS``).

Each function takes the :class:`linkage.report.tasks.Context` and returns a
:class:`linkage.report.page.Section`: it computes (cached), plots, and compares with what the
paper states. :mod:`linkage.report.measures` holds the measures they apply.
"""

from __future__ import annotations

from collections.abc import Callable

from linkage.report.page import Section
from linkage.report.sections.electronic import electronic_twin
from linkage.report.sections.huntmackay import hunt_mackay
from linkage.report.sections.orbits import (
    circuit_waveforms,
    power_spectra,
    schwarz_trajectories,
    transients,
)
from linkage.report.sections.robustness import rough_in_steel
from linkage.report.sections.statistics import angle_histograms, energy_vs_mu, lyapunov_vs_mu
from linkage.report.sections.twin import twin_vs_ode, video
from linkage.report.tasks import Context

#: The sections in page order: (key, function).
SECTIONS: tuple[tuple[str, Callable[[Context], Section]], ...] = (
    ("trajectories", schwarz_trajectories),
    ("spectra", power_spectra),
    ("transients", transients),
    ("energy", energy_vs_mu),
    ("lyapunov", lyapunov_vs_mu),
    ("angles", angle_histograms),
    ("waveforms", circuit_waveforms),
    ("electronic", electronic_twin),
    ("compare", twin_vs_ode),
    ("huntmackay", hunt_mackay),
    ("robustness", rough_in_steel),
    ("video", video),
)
