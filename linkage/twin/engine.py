"""One compiled twin model stepping qpos, qvel (6,) with checks: MuJoCo warnings, non-finite states, open loops raise TwinInstabilityError."""

from __future__ import annotations

import os
import sys

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from linkage.reduced import checks
from linkage.twin import state as st
from linkage.twin.builder import TwinParams, build_model

_WARN_CAUSE = {
    mujoco.mjtWarning.mjWARN_BADQACC: "non-finite or huge accelerations (bad qacc)",
    mujoco.mjtWarning.mjWARN_BADQVEL: "non-finite or huge velocities (bad qvel)",
    mujoco.mjtWarning.mjWARN_BADQPOS: "non-finite or huge positions (bad qpos)",
    mujoco.mjtWarning.mjWARN_INERTIA: "a mass matrix that is not positive definite (bad inertia)",
    mujoco.mjtWarning.mjWARN_CNSTRFULL: "the constraint buffer ran out (cnstrfull)",
    mujoco.mjtWarning.mjWARN_CONTACTFULL: "the contact buffer ran out (contactfull)",
    mujoco.mjtWarning.mjWARN_BADCTRL: "non-finite controls (bad ctrl)",
}
_FIX = ("lower the timestep (make_twin(dt=...)), raise rod_mass, or soften the loop closure "
        "(make_twin(solref=(timeconst, 1.0)) with a larger timeconst); and start on the closure "
        "surface (system.initial_state or system.project)")
#: Engine steps per call of mj_step(nstep=...) between checks of the warning counters.
CHUNK = 20000
#: Environment variable setting the twin's rollout threads when ``make_twin(threads=...)`` is not given.
THREADS_ENV = "LINKAGE_TWIN_THREADS"


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover (not Linux)
        return os.cpu_count() or 1


def _in_dask_worker() -> bool:
    """True inside a Dask ``distributed`` worker (``get_worker()`` raises ValueError outside one)."""
    mod = sys.modules.get("distributed")  # a worker has imported it; nothing imported otherwise
    if mod is None:
        return False
    try:
        mod.get_worker()
    except ValueError:
        return False
    return True


def default_threads() -> int:
    """Rollout threads when none are given: ``$LINKAGE_TWIN_THREADS``, else 1 inside a Dask worker
    (the workers already share the cores), else min(2, cores available to this process).
    """
    env = os.environ.get(THREADS_ENV, "").strip()
    if env:
        try:
            n = int(env)
        except ValueError:
            n = 0
        if n < 1:
            raise ValueError(f"{THREADS_ENV} must be a positive integer (rollout threads of the twin), "
                             f"got {env!r}")
        return n
    if _in_dask_worker():
        return 1
    return max(1, min(2, _cpu_count()))


def check_threads(threads) -> int | None:
    """``threads`` (None: :func:`default_threads` at first use) as a positive int; ValueError otherwise."""
    if threads is None:
        return None
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads must be a positive integer (rollout threads of the tangent map) or "
                         f"None (default: ${THREADS_ENV}, else 1 in a Dask worker, else min(2, cores)), "
                         f"got {threads!r}")
    return int(threads)


class TwinInstabilityError(ValueError):
    """The engine reported a warning (instability, bad inertia) or produced a non-finite state."""


# --------------------------------------------------------------------------- engine


class _Engine:
    """One compiled model with its MjData and rollout pools; steps with checks.

    ``threads``: threads of the batched rollouts (``final_states``; None: :func:`default_threads`,
    resolved at the first batch). Results do not depend on it (each state runs on its own MjData).
    """

    def __init__(self, p: TwinParams, gap_tol: float = 1e-4, threads: int | None = None):
        self.p = p
        self._threads = check_threads(threads)
        self._pool: tuple[mj_rollout.Rollout, list[mujoco.MjData]] | None = None
        self._buffers: dict[tuple[int, int], tuple] = {}
        self.gap_tol = float(gap_tol)
        self.model = build_model(p)
        # no silent reset of the state after an instability: we detect it and raise
        self.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        self.data = mujoco.MjData(self.model)
        self.timestep = float(self.model.opt.timestep)
        self.nv = int(self.model.nv)
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.nstate = mujoco.mj_stateSize(self.model, self._spec)
        if self.nstate != 1 + 2 * st.NQ:  # time, qpos, qvel: the layout _pack writes
            raise RuntimeError(f"unexpected full-physics state size {self.nstate} of the twin model")
        self._rollout = mj_rollout.Rollout(nthread=0)
        self._rdata = mujoco.MjData(self.model)
        self.steps_taken = 0

    @property
    def threads(self) -> int:
        """Threads of the batched rollouts (resolved from the default at first use)."""
        if self._threads is None:
            self._threads = default_threads()
        return self._threads

    def _batch_pool(self) -> tuple[mj_rollout.Rollout, list[mujoco.MjData]]:
        """The persistent rollout pool of ``final_states`` and its MjData, one per thread."""
        if self._pool is None:
            n = self.threads
            if n == 1:
                self._pool = (self._rollout, [self._rdata])
            else:
                self._pool = (mj_rollout.Rollout(nthread=n), [mujoco.MjData(self.model) for _ in range(n)])
        return self._pool

    def substeps(self, dt: float, nsteps: int = 1) -> int:
        """Engine steps per step ``dt``: dt must be a positive integer multiple of the timestep (and
        ``nsteps`` such steps at most :data:`linkage.reduced.checks.MAX_STEPS` engine steps).
        """
        k = round(dt / self.timestep)
        if k < 1 or abs(k * self.timestep - dt) > 1e-9 * dt:
            raise ValueError(
                f"dt = {dt!r} is not a positive integer multiple of the twin's timestep "
                f"{self.timestep!r}: pass dt = k * {self.timestep!r} (k = 1, 2, ...), or build the twin "
                f"with that timestep, make_twin(dt={dt!r})")
        checks.step_total(nsteps, k, dt)
        return int(k)

    def _fail(self, what: str, t0: float, t1: float) -> None:
        p = self.p
        raise TwinInstabilityError(
            f"twin: the engine reported {what} between t = {t0:.6g} and t = {t1:.6g} (timestep "
            f"{self.timestep:g}, integrator {p.integrator}, rod_mass {p.rod_mass:g}, solref "
            f"{list(p.solref)}, solimp {list(p.solimp)}): the simulation is unstable or the loops are "
            f"not held closed; {_FIX}")

    def _check(self, d: mujoco.MjData, t0: float) -> None:
        for w, cause in _WARN_CAUSE.items():
            if d.warning[w].number:
                self._fail(cause, t0, float(d.time))
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            self._fail("a non-finite state", t0, float(d.time))
        self._check_gap(d.qpos, t0, float(d.time))

    def _check_gap(self, Q: np.ndarray, t0: float, t1: float) -> float:
        """The largest closure gap of the qpos Q (6,) or (m, 6); refused above gap_tol."""
        gap = float(np.max(st.closure_gap(Q, self.p.r, self.p.R)))
        if not gap <= self.gap_tol:
            self._fail(f"a closure residual (rod-end gap / R) of {gap:.3g} > gap_tol = {self.gap_tol:g}",
                       t0, t1)
        return gap

    def step(self, qpos: np.ndarray, qvel: np.ndarray, warm: np.ndarray | None, t: float,
             n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(qpos, qvel, qacc_warmstart) after ``n`` engine steps from the given state at time t."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)  # also clears the warning counters
        d.qpos[:] = qpos
        d.qvel[:] = qvel
        d.qacc_warmstart[:] = 0.0 if warm is None else warm
        d.time = t
        done = 0
        while done < n:
            c = min(CHUNK, n - done)
            t0 = float(d.time)
            mujoco.mj_step(m, d, nstep=c)
            done += c
            self._check(d, t0)
        self.steps_taken += n
        return d.qpos.copy(), d.qvel.copy(), d.qacc_warmstart.copy()

    def states(self, qpos: np.ndarray, qvel: np.ndarray, warm: np.ndarray | None, t: float,
               n: int, nrec: int, every: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Recorded (qpos (nrec, 6), qvel (nrec, 6)) after every ``every`` steps, and the final warmstart.

        One rollout per initial state (no Python per step); ``n`` must be ``nrec * every``.
        """
        assert n == nrec * every
        s0 = self._pack(qpos[None, :], qvel[None, :], t)
        out = np.empty((nrec, 2 * st.NQ))
        k = 0
        step_cap = max(every, 50000 // every * every)
        while k < nrec:
            c = min(nrec - k, step_cap // every)
            S, _ = self._rollout.rollout(self.model, self._rdata, s0, nstep=c * every,
                                         initial_warmstart=np.zeros((1, self.nv)) if warm is None
                                         else warm[None, :])
            rec = S[0, every - 1 :: every]
            self._check_rollout(S, float(s0[0, 0]))
            self._check_gap(rec[:, 1 : 1 + st.NQ], float(s0[0, 0]), float(rec[-1, 0]))
            out[k : k + c] = rec[:, 1:]
            s0 = S[:, -1, :].copy()
            warm = self._rdata.qacc_warmstart.copy()
            k += c
        self.steps_taken += n
        return out[:, : st.NQ], out[:, st.NQ :], warm

    def _pack(self, Q: np.ndarray, V: np.ndarray, t: float) -> np.ndarray:
        S = np.empty((Q.shape[0], self.nstate))
        S[:, 0] = t
        S[:, 1 : 1 + st.NQ] = Q
        S[:, 1 + st.NQ : 1 + 2 * st.NQ] = V
        return S

    def _check_rollout(self, S: np.ndarray, t0: float) -> None:
        """Rollouts stop stepping when MuJoCo warns (time stalls) and keep NaNs: both are refused."""
        times = S[:, :, 0]
        stalled = S.shape[1] > 1 and not np.all(np.diff(times, axis=1) > 0)
        if stalled or not np.all(np.isfinite(S)):
            self._fail("a diverged rollout (a warning stopped it, or a non-finite state)", t0,
                       float(np.nanmax(times)))

    def final_states(self, Q: np.ndarray, V: np.ndarray, warm: np.ndarray, t: float,
                     n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(qpos (k, 6), qvel (k, 6)) after ``n`` steps from each of k initial states, in one rollout.

        All start from the warmstart ``warm`` (nv,). Returns also the final warmstart of the last
        state. The batch runs on the persistent pool (``threads``, one MjData each) into reused
        buffers; the numbers do not depend on the number of threads.
        """
        k = Q.shape[0]
        buf = self._buffers.get((k, n))
        if buf is None:
            if len(self._buffers) >= 8:
                self._buffers.clear()
            buf = ([self.model] * k, np.empty((k, self.nstate)), np.empty((k, self.nv)),
                   np.empty((k, n, self.nstate)), np.empty((k, n, 0)))
            self._buffers[(k, n)] = buf
        models, S0, W, S, sens = buf
        S0[:, 0] = t
        S0[:, 1 : 1 + st.NQ] = Q
        S0[:, 1 + st.NQ :] = V
        W[:] = warm
        pool, datas = self._batch_pool()
        pool.rollout(models, datas, S0, None, skip_checks=True, nstep=n, initial_warmstart=W,
                     state=S, sensordata=sens)
        last = S[:, -1, :]
        # a warning stops a rollout (its time stalls) and NaNs propagate: the final rows tell both
        t_end = t + n * self.timestep
        if not (np.all(np.abs(last[:, 0] - t_end) <= 0.5 * self.timestep) and np.all(np.isfinite(last))):
            self._check_rollout(S, t)
            self._fail("a diverged rollout (a warning stopped it, or a non-finite state)", t, t_end)
        self.steps_taken += n * k
        Qo = last[:, 1 : 1 + st.NQ].copy()
        Vo = last[:, 1 + st.NQ :].copy()
        return Qo, Vo, self._warmstart_of(datas, Qo[-1], Vo[-1])

    def _warmstart_of(self, datas: list[mujoco.MjData], q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The warmstart left by the rollout that ended at (q, v): the MjData that ran it last holds it."""
        if len(datas) == 1:
            return datas[0].qacc_warmstart.copy()
        for d in datas:
            if np.array_equal(d.qpos, q) and np.array_equal(d.qvel, v):
                return d.qacc_warmstart.copy()
        raise RuntimeError("twin: no rollout thread holds the last state's warmstart")  # pragma: no cover
