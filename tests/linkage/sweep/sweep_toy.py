"""A damped harmonic oscillator with an exact flow: a System whose sweep answers are known in closed form."""

from __future__ import annotations

import os

import numpy as np
import scipy.linalg

HERE = os.path.dirname(os.path.abspath(__file__))
#: The factory of the toy, as the sweep's --factory takes it (HERE must be on sys.path).
TOY = "sweep_toy:make_system"


class Oscillator:
    """x'' = -2 gamma x' - mu^2 x in state (x, v), advanced exactly (matrix exponential).

    Analytic truths: for gamma = 0 the kinetic energy W = v^2/2 has time mean E/2 and standard
    deviation E/(2 sqrt 2) (E the total energy); for 0 < gamma < mu both Lyapunov exponents are
    -gamma and their sum is the divergence -2 gamma.
    """

    name = "oscillator"
    dim = 2
    phys_dim = 2
    autonomous = True

    def __init__(self, mu: float = 1.0, gamma: float = 0.0, nu: float = 0.0):
        if not mu > 0:
            raise ValueError(f"mu must be > 0 (the frequency), got {mu!r}")
        if nu < 0:
            raise ValueError(f"nu must be >= 0, got {nu!r} (the toy's way to fail on purpose)")
        self.params = {"mu": mu, "gamma": gamma, "nu": nu}
        self._A = np.array([[0.0, 1.0], [-mu * mu, -2.0 * gamma]])
        self._cache: dict[tuple[float, int], np.ndarray] = {}

    def _step(self, dt: float, nsteps: int) -> np.ndarray:
        key = (dt, nsteps)
        if key not in self._cache:
            self._cache[key] = scipy.linalg.expm(self._A * dt * nsteps)
        return self._cache[key]

    def initial_state(self, seed: int | None = None) -> np.ndarray:
        rng = np.random.default_rng(seed)
        return rng.uniform(0.5, 1.5, size=2)

    def advance(self, x, t, dt, nsteps):
        x = np.asarray(x, dtype=float)
        if not np.all(np.isfinite(x)):
            raise ValueError("non-finite state")
        return self._step(dt, nsteps) @ x

    def advance_tangent(self, x, t, dt, nsteps, V):
        M = self._step(dt, nsteps)
        return M @ np.asarray(x, dtype=float), M @ np.asarray(V, dtype=float)

    def tangent_basis(self, x):
        return np.eye(2)

    def divergence(self, x, t):
        return -2.0 * self.params["gamma"]

    def observe(self, X, t):
        X = np.atleast_2d(X)
        return {"W": 0.5 * X[:, 1] ** 2}


def make_system(name: str, **params):
    """Factory in the shape of ``linkage.registry.make_system``: the oscillator whatever ``name``
    (so the CLI's ``--system`` choices pass); logs each build to $SWEEP_TOY_LOG."""
    log = os.environ.get("SWEEP_TOY_LOG")
    if log:
        with open(log, "a") as f:
            f.write(",".join(f"{k}={v!r}" for k, v in sorted(params.items())) + "\n")
    return Oscillator(**params)
