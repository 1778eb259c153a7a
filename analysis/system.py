"""The small interface every dynamical system implements so that the analysis tools can run on it."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class System(Protocol):
    """A dynamical system as the analysis tools see it (in the spirit of ChaosTools.jl).

    A system defines its state, its rule (``advance``), its parameters, its tangent map
    (``advance_tangent``) and the tangent space of its physical manifold (``tangent_basis``).
    The analysis never defines a system; it only calls these methods.

    Attributes
    ----------
    name : str
        Short identifier, e.g. ``"hinge"`` or ``"twin"``.
    dim : int
        n, the dimension of the state vector the analysis sees.
    phys_dim : int
        p <= n, the dimension of the physical tangent space (p = n for unconstrained systems;
        p = 4 for the linkage models in (theta, theta_dot) coordinates, n = 6).
    autonomous : bool
        False if the rule depends explicitly on time (e.g. the circuit model (27)).
    params : dict
        Parameter names and values (JSON-serialisable), e.g. ``{"mu": 0.06, "nu": 1.5}``.

    Methods
    -------
    initial_state(seed) -> (n,) array
        A valid state (on the constraint surface for constrained systems), deterministic in seed.
    advance(x, t, dt, nsteps) -> (n,) array
        The state after ``nsteps`` fixed steps of size ``dt`` from state ``x`` at time ``t``.
        Must not modify ``x``. Raises ``ValueError`` for non-finite input or output.
    advance_tangent(x, t, dt, nsteps, V) -> ((n,) array, (n, k) array)
        The state after ``nsteps`` steps and the tangent vectors ``V`` (columns, shape (n, k))
        carried along by the linearised step (the step's Jacobian applied to ``V``).
    tangent_basis(x) -> (n, p) array
        Orthonormal columns spanning the physical tangent space at ``x`` (for constrained systems:
        the perturbations that keep the constraint and its time derivative zero).
    observe(X, t) -> dict[str, (m,) array]
        Named scalar observables of states ``X`` (shape (m, n)) at times ``t`` (shape (m,)).
        Standard keys: ``"W"`` kinetic energy, ``"G"`` = sum cos(theta),
        ``"residual"`` constraint residual (constrained systems only), and
        ``"cos_theta1"``, ``"theta_dot1"`` for spectra.

    Optional
    --------
    divergence(x, t) -> float
        The trace of the Jacobian of the vector field (mean divergence = sum of exponents).
    trajectory(x, t, dt, nsamples, every) -> (nsamples, n) array
        The states after every ``every`` steps, ``nsamples`` of them, in one compiled call
        (``sample_orbit`` uses it when present; it must equal repeated ``advance``).
    default_dt : float
        The step (time units) that tools use when the caller gives none (the command line's
        ``--dt`` default; 0.01 if absent).
    tangent_qr(x, t, dt, nsteps, nintervals, V, *, physical) -> (x, Q, R, div)
        The compiled fast path (:mod:`analysis.fast`): ``nintervals`` times ``advance_tangent``
        over ``nsteps`` steps, then (``physical``: after the orthogonal projection of the columns
        onto ``span(tangent_basis)`` at the interval's end) the QR factorisation ``V = Q R`` with
        diag R >= 0 and ``V <- Q``. Returns the state (n,), the frame Q (n, k), the triangles
        R (nintervals, k, k) and the divergence at each interval's end (nintervals,). It must equal
        that loop to round-off; ``lyapunov_spectrum``, ``hyperbolicity_angles`` and
        ``covariant_lyapunov_vectors`` use it when present (the reduced systems), else their
        generic loop of ``advance_tangent`` calls (the twin, the toy systems).
    """

    name: str
    dim: int
    phys_dim: int
    autonomous: bool
    params: dict[str, Any]

    def initial_state(self, seed: int | None = None) -> np.ndarray:
        """A valid state, deterministic in seed."""

    def advance(self, x: np.ndarray, t: float, dt: float, nsteps: int) -> np.ndarray:
        """The state after nsteps steps."""

    def advance_tangent(
        self, x: np.ndarray, t: float, dt: float, nsteps: int, V: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The state and the tangent vectors after nsteps steps."""

    def tangent_basis(self, x: np.ndarray) -> np.ndarray:
        """Orthonormal basis of the physical tangent space at x."""

    def observe(self, X: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
        """Named observables of states X."""


_REQUIRED = ("name", "dim", "phys_dim", "autonomous", "params", "initial_state", "advance",
             "advance_tangent", "tangent_basis", "observe")


def check_system(system: object) -> System:
    """Return ``system`` if it implements :class:`System`, else raise a ``TypeError`` naming what is missing."""
    missing = [a for a in _REQUIRED if not hasattr(system, a)]
    if missing:
        raise TypeError(
            f"{type(system).__name__} does not implement analysis.System: missing {', '.join(missing)}. "
            "See analysis/system.py for the interface."
        )
    if not (isinstance(system.dim, int) and system.dim > 0):
        raise TypeError(f"system.dim must be a positive int, got {system.dim!r}")
    if not (isinstance(system.phys_dim, int) and 0 < system.phys_dim <= system.dim):
        raise TypeError(f"system.phys_dim must be an int in 1..dim={system.dim}, got {system.phys_dim!r}")
    return system  # type: ignore[return-value]


def check_step(dt: float, nsteps: int) -> None:
    """Raise ``ValueError`` unless ``dt`` is a positive finite float and ``nsteps`` a positive int."""
    if not (isinstance(dt, (int, float, np.floating)) and np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive finite number, got {dt!r}")
    if not (isinstance(nsteps, (int, np.integer)) and nsteps >= 1):
        raise ValueError(f"nsteps must be a positive integer, got {nsteps!r}")


def check_state(system: System, x0: np.ndarray | None, seed: int | None) -> np.ndarray:
    """Return a float copy of ``x0`` (or ``system.initial_state(seed)``), checked to be finite, shape ``(n,)``."""
    x = system.initial_state(seed) if x0 is None else np.array(x0, dtype=float)
    x = np.asarray(x, dtype=float)
    if x.shape != (system.dim,) or not np.all(np.isfinite(x)):
        raise ValueError(f"x0 must be a finite array of shape ({system.dim},), got {x!r}")
    return x.copy()


def settle(system: System, x0: np.ndarray | None, seed: int | None, t0: float, transient: float,
           dt: float) -> tuple[np.ndarray, float, int]:
    """The checked start state advanced through ``transient`` (time units) in steps of ``dt``.

    Returns ``(x, t, n)``: the state (n,) after ``n = round(transient / dt)`` steps from ``t0``, and its
    time ``t = t0 + n * dt``. ``x0`` None takes ``system.initial_state(seed)``.
    """
    x = check_state(system, x0, seed)
    t = float(t0)
    n_tr = round(transient / dt)
    if n_tr:
        x = np.asarray(system.advance(x, t, dt, n_tr), dtype=float)
        t += n_tr * dt
    return x, t, n_tr
