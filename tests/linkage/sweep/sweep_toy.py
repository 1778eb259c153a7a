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
        log = os.environ.get("SWEEP_TOY_LOG")
        if log and getattr(self, "log_key", None) is not None:  # a computation starts here
            with open(log, "a") as f:
                f.write(self.log_key + "\n")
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
    """Factory in the shape of ``linkage.registry.make_system``: the oscillator whatever ``name``.

    Any ``name`` gives it, so the CLI's ``--system`` choices pass. Logs each computation of a
    point (its initial state; not a mere build, as the CLI's check of the grid's corners does) to
    $SWEEP_TOY_LOG.
    """
    system = Oscillator(**params)
    system.log_key = ",".join(f"{k}={v!r}" for k, v in sorted(params.items()))
    return system


#: Relative tolerance of results computed in other processes (Dask workers, a CLI subprocess).
#: The same code on the same machine gives the same bits in practice, but nothing promises it
#: across processes (a worker's numba or BLAS may pick another CPU code path): the sweeps compared
#: here are non-chaotic (the oscillator) or short (twin, T = 1.25, lambda1 T ~ 0.1), so round-off
#: stays at ~1e-15 relative and 1e-10 still fails on any real difference of a point's result.
RTOL_OTHER_PROCESS = 1e-10


def assert_same_result(a, b, rtol: float = RTOL_OTHER_PROCESS) -> None:
    """Two sweep datasets agree: same variables, coordinates and attributes; numbers within ``rtol``."""
    import xarray as xr

    assert set(a.data_vars) == set(b.data_vars) and set(a.coords) == set(b.coords)
    for name in a.coords:
        xr.testing.assert_identical(a[name], b[name])  # the grid itself is given, not computed
    for name in a.data_vars:
        x, y = a[name], b[name]
        assert x.dims == y.dims and x.attrs == y.attrs, name
        if np.issubdtype(x.dtype, np.floating):
            np.testing.assert_allclose(x.values, y.values, rtol=rtol, atol=0.0, equal_nan=True,
                                       err_msg=name)
        else:
            np.testing.assert_array_equal(x.values, y.values, err_msg=name)
    different = {k for k in set(a.attrs) | set(b.attrs) if a.attrs.get(k) != b.attrs.get(k)}
    assert not different, f"attributes differ: {sorted(different)}"
