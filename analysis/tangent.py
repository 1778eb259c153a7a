"""Low-level tangent dynamics: restricted tangent maps and the Benettin QR stepper for hand-written loops."""

from __future__ import annotations

import math

import numba
import numpy as np

from analysis.system import System, check_state, check_step, check_system


def check_interval(name: str, every: object) -> int:
    """Raise ``ValueError`` unless ``every`` (steps per interval, named ``name``) is a positive int."""
    if not (isinstance(every, (int, np.integer)) and not isinstance(every, bool) and every >= 1):
        raise ValueError(f"{name} must be a positive int (steps per interval), got {every!r}")
    return int(every)


def check_duration(name: str, value: float, *, positive: bool = False) -> float:
    """Raise ``ValueError`` unless ``value`` is finite and >= 0 (> 0 if ``positive``); return it as float."""
    ok = isinstance(value, (int, float, np.integer, np.floating)) and math.isfinite(value)
    ok = ok and (value > 0 if positive else value >= 0)
    if not ok:
        rng = "> 0" if positive else ">= 0"
        raise ValueError(f"{name} must be a finite number {rng} (time units), got {value!r}")
    return float(value)


class TangentMap:
    """The tangent map of ``system`` over one interval, in coordinates of the physical tangent space or of R^n.

    With ``physical=True`` a tangent vector at state ``x`` is stored by its coordinates ``c`` (shape
    ``(p,)``) in the orthonormal basis ``B(x) = system.tangent_basis(x)`` (shape ``(n, p)``); the
    map over one interval is ``c -> B(x')^T M B(x) c`` (``A = B'^T M B``, a ``p x p`` matrix), i.e.
    the linearised step followed by the orthogonal projection back onto the physical tangent space
    at the new state. With ``physical=False`` the coordinates are those of R^n (``B = I``).

    Attributes
    ----------
    system, physical, q : the dimension of the coordinate space (p or n).
    """

    def __init__(self, system: System, *, physical: bool = True):
        self.system = check_system(system)
        self.physical = bool(physical)
        self.q = system.phys_dim if self.physical else system.dim
        # p = n: the physical space is R^n; any orthonormal basis of it gives the same exponents
        # and angles (an orthogonal change of coordinates), so the identity is used.
        self._identity = (not self.physical) or system.phys_dim == system.dim

    def basis(self, x: np.ndarray) -> np.ndarray | None:
        """``B(x)``, shape ``(n, q)``, or ``None`` meaning the identity of R^n."""
        if self._identity:
            return None
        B = np.asarray(self.system.tangent_basis(x), dtype=float)
        if B.shape != (self.system.dim, self.q):
            raise ValueError(
                f"{self.system.name}.tangent_basis(x) returned shape {B.shape}, expected "
                f"({self.system.dim}, {self.q}) (dim, phys_dim)"
            )
        return B

    def advance(self, x: np.ndarray, t: float, dt: float, nsteps: int, C: np.ndarray,
                B: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Carry coordinates ``C`` (shape ``(q, m)``) at ``x`` (basis ``B``) over ``nsteps`` steps.

        Returns ``(x_new, C_new, B_new)``: the new state, the new coordinates ``B_new^T M B C`` and the
        basis at the new state (``None`` for the identity). One ``advance_tangent`` call.
        """
        V = C if B is None else B @ C
        x1, V1 = self.system.advance_tangent(x, t, dt, nsteps, V)
        x1 = np.asarray(x1, dtype=float)
        V1 = np.asarray(V1, dtype=float)
        if not math.isfinite(float(x1.sum()) + float(V1.sum())):
            raise ValueError(
                f"{self.system.name}: non-finite state or tangent vectors at t = {t + nsteps * dt:g}; "
                "reduce dt or the re-orthonormalisation interval (ortho_every / every)"
            )
        B1 = self.basis(x1)
        return x1, (V1 if B1 is None else B1.T @ V1), B1

    def matrix(self, x: np.ndarray, t: float, dt: float, nsteps: int, B: np.ndarray | None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """The ``q x q`` matrix ``A = B'^T M B`` of the interval (q tangent columns); returns ``(x_new, A, B_new)``."""
        return self.advance(x, t, dt, nsteps, np.eye(self.q), B)

    def vectors(self, C: np.ndarray, B: np.ndarray | None) -> np.ndarray:
        """State-space vectors (shape ``(n, m)``) of coordinates ``C`` in basis ``B``."""
        return C if B is None else B @ C


@numba.njit(cache=True)
def _householder_qr(A):  # pragma: no cover (compiled)
    """Thin Householder QR of A (q, m), q >= m, with diag(R) >= 0; Q (q, m), R (m, m), all-finite flag."""
    q, m = A.shape
    R = A.copy()
    Vh = np.zeros((q, m))
    ok = True
    for i in range(q):
        for j in range(m):
            if not np.isfinite(R[i, j]):
                ok = False
    if not ok:
        return np.zeros((q, m)), np.zeros((m, m)), False
    for j in range(m):
        nrm = 0.0
        for i in range(j, q):
            nrm += R[i, j] * R[i, j]
        nrm = math.sqrt(nrm)
        a = R[j, j]
        alpha = -nrm if a >= 0 else nrm
        vn = 0.0
        for i in range(j, q):
            Vh[i, j] = R[i, j]
        Vh[j, j] -= alpha
        for i in range(j, q):
            vn += Vh[i, j] * Vh[i, j]
        if vn > 0:
            vn = math.sqrt(vn)
            for i in range(j, q):
                Vh[i, j] /= vn
            for c in range(j, m):
                d = 0.0
                for i in range(j, q):
                    d += Vh[i, j] * R[i, c]
                for i in range(j, q):
                    R[i, c] -= 2.0 * d * Vh[i, j]
    Q = np.zeros((q, m))
    for i in range(m):
        Q[i, i] = 1.0
    for j in range(m - 1, -1, -1):
        for c in range(m):
            d = 0.0
            for i in range(j, q):
                d += Vh[i, j] * Q[i, c]
            for i in range(j, q):
                Q[i, c] -= 2.0 * d * Vh[i, j]
    Rm = np.zeros((m, m))
    for i in range(m):
        sgn = -1.0 if R[i, i] < 0 else 1.0
        for c in range(i, m):
            Rm[i, c] = sgn * R[i, c]
        for r in range(q):
            Q[r, i] *= sgn
    return Q, Rm, True


def qr_positive(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Thin QR factorisation with a non-negative diagonal of R (shapes ``(q, m)`` -> ``(q, m)``, ``(m, m)``).

    Compiled Householder (a few microseconds for the small frames of these systems). Raises
    ``ValueError`` if ``A`` is not finite or has more columns than rows.
    """
    A = np.ascontiguousarray(A, dtype=float)
    if A.ndim != 2 or A.shape[1] > A.shape[0]:
        raise ValueError(f"qr_positive needs a (q, m) matrix with m <= q, got shape {A.shape}")
    Q, R, ok = _householder_qr(A)
    if not ok:
        raise ValueError("non-finite tangent vectors: reduce dt or the re-orthonormalisation interval")
    return Q, R


def random_frame(q: int, m: int, rng: np.random.Generator) -> np.ndarray:
    """An orthonormal ``(q, m)`` frame drawn from ``rng`` (Gaussian then QR)."""
    return qr_positive(rng.standard_normal((q, m)))[0]


class LyapunovStepper:
    """Benettin's algorithm as a stepper for hand-written loops (one ``advance_tangent`` per interval).

    Parameters
    ----------
    system : a :class:`analysis.System`.
    x0 : (n,) initial state, or ``None`` for ``system.initial_state(seed)``.
    dt : integration step (time units). ortho_every : steps per re-orthonormalisation interval.
    k : number of exponents (default: all of the chosen space, p or n).
    physical : restrict to the physical tangent space (re-projected at every interval) if True.
    seed : seeds the initial state and the random initial tangent frame.

    Attributes
    ----------
    x (n,), t : current state and time. C (q, k) : orthonormal tangent frame (coordinates).
    B (n, q) or None : basis of the coordinates at ``x``. log_sum (k,) : sum of log R_ii since the
    last :meth:`reset`; elapsed : time accumulated since then; intervals : interval count since then.

    Example
    -------
    >>> st = LyapunovStepper(sys, dt=0.01, ortho_every=10)
    >>> st.run(1000); st.reset()          # tangent transient, discarded
    >>> for _ in range(100): st.run(100)  # 100 x 100 intervals, inspect st.exponents as you go
    """

    def __init__(self, system: System, x0: np.ndarray | None = None, *, dt: float,
                 ortho_every: int = 10, k: int | None = None, physical: bool = True,
                 t0: float = 0.0, seed: int | None = 0):
        self.tmap = TangentMap(system, physical=physical)
        self.system = self.tmap.system
        check_interval("ortho_every", ortho_every)
        check_step(dt, ortho_every)
        q = self.tmap.q
        if k is None:
            k = q
        if not (isinstance(k, (int, np.integer)) and 1 <= k <= q):
            raise ValueError(f"k (number of exponents) must be an int in 1..{q} "
                             f"({'phys_dim' if self.tmap.physical else 'dim'}), got {k!r}")
        self.k = int(k)
        self.dt = float(dt)
        self.ortho_every = int(ortho_every)
        self.x = check_state(self.system, x0, seed)
        self.t = float(t0)
        rng = np.random.default_rng(seed)
        self.B = self.tmap.basis(self.x)
        self.C = random_frame(q, self.k, rng)
        self.reset()

    @property
    def physical(self) -> bool:
        """True if the frame lives in the physical tangent space."""
        return self.tmap.physical

    @property
    def tau(self) -> float:
        """Duration of one interval, ``dt * ortho_every``."""
        return self.dt * self.ortho_every

    def reset(self) -> None:
        """Restart the averages (keep state and frame): call after a tangent transient."""
        self.log_sum = np.zeros(self.k)
        self.elapsed = 0.0
        self.intervals = 0

    def step(self) -> np.ndarray:
        """Advance one interval, re-orthonormalise; return ``log R_ii`` of this interval, shape ``(k,)``."""
        self.x, W, self.B = self.tmap.advance(self.x, self.t, self.dt, self.ortho_every, self.C, self.B)
        self.C, R = qr_positive(W)
        d = R.diagonal()
        with np.errstate(divide="ignore"):
            # an exact 0 means the map annihilates that direction (e.g. a tangent map that
            # includes the projection onto a constraint, seen in the full space): exponent -inf
            logs = np.log(d)
        self.t = self.t + self.tau
        self.log_sum += logs
        self.elapsed += self.tau
        self.intervals += 1
        return logs

    def run(self, nintervals: int) -> np.ndarray:
        """Advance ``nintervals`` intervals; return the summed ``log R_ii`` over them, shape ``(k,)``."""
        acc = np.zeros(self.k)
        for _ in range(int(nintervals)):
            acc += self.step()
        return acc

    @property
    def exponents(self) -> np.ndarray:
        """Running estimate ``log_sum / elapsed`` (1/time units), shape ``(k,)``; NaN before the first step."""
        if self.elapsed == 0:
            return np.full(self.k, np.nan)
        return self.log_sum / self.elapsed

    @property
    def vectors(self) -> np.ndarray:
        """The current orthonormal Benettin (Gram-Schmidt) vectors in state coordinates, shape ``(n, k)``."""
        return self.tmap.vectors(self.C, self.B)
