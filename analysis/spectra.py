"""Power spectra of observables (Welch's method via scipy)."""

from __future__ import annotations

import dataclasses

import numpy as np

from analysis.orbit import Orbit, sample_orbit
from analysis.system import System, check_system


@dataclasses.dataclass
class PowerSpectrum:
    """A one-sided power spectral density.

    Attributes
    ----------
    f : (m,) frequencies in cycles per time unit. P : (m,) density (units of x^2 per (1/time)).
    key : observable name. fs : sampling rate (1/time). nperseg : Welch segment length (samples).
    """

    f: np.ndarray
    P: np.ndarray
    key: str
    fs: float
    nperseg: int

    @property
    def omega(self) -> np.ndarray:
        """Angular frequencies ``2 pi f`` (rad per time unit)."""
        return 2 * np.pi * self.f

    @property
    def peak(self) -> float:
        """Frequency of the largest density (cycles per time unit), DC excluded."""
        return float(self.f[1:][np.argmax(self.P[1:])])


def welch_spectrum(x: np.ndarray, dt: float, *, nperseg: int | None = None, key: str = "x",
                   window: str = "hann", detrend: str = "constant") -> PowerSpectrum:
    """Welch estimate of the power spectral density of ``x`` (m,) sampled every ``dt`` time units.

    ``nperseg`` defaults to ``min(m, 4096)``: segments overlap by half, so longer series average more.
    """
    x = np.asarray(x, dtype=float).ravel()
    if x.size < 16:
        raise ValueError(f"the series has {x.size} samples; at least 16 are needed for a spectrum")
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive finite sampling interval, got {dt!r}")
    if nperseg is None:
        nperseg = min(x.size, 4096)
    if not (isinstance(nperseg, (int, np.integer)) and 16 <= nperseg <= x.size):
        raise ValueError(f"nperseg must be an int in 16..{x.size} (the series length), got {nperseg!r}")
    from scipy.signal import welch  # scipy is imported on use: `import analysis` stays fast

    f, P = welch(x, fs=1.0 / dt, window=window, nperseg=int(nperseg), detrend=detrend)
    return PowerSpectrum(f=f, P=P, key=key, fs=1.0 / dt, nperseg=int(nperseg))


def power_spectrum(
    system: System,
    key: str = "cos_theta1",
    x0: np.ndarray | None = None,
    *,
    dt: float,
    T: float,
    every: int = 1,
    transient: float = 0.0,
    nperseg: int | None = None,
    seed: int | None = 0,
    orbit: Orbit | None = None,
) -> PowerSpectrum:
    """Power spectrum of the observable ``key`` of ``system`` along an orbit sampled every ``every`` steps."""
    system = check_system(system)
    if orbit is None:
        orbit = sample_orbit(system, x0, dt=dt, T=T, every=every, transient=transient, seed=seed)
    obs = system.observe(orbit.X, orbit.t)
    if key not in obs:
        raise ValueError(f"observable {key!r} not provided by {system.name}; it has: {', '.join(obs)}")
    h = float(orbit.t[1] - orbit.t[0]) if len(orbit.t) > 1 else dt * every
    return welch_spectrum(obs[key], h, nperseg=nperseg, key=key)
