"""One compiled twin model stepping qpos, qvel (6,) with checks: MuJoCo warnings, non-finite states, open loops raise TwinInstabilityError."""

from __future__ import annotations

import math
import os
import sys
import threading
from concurrent import futures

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
_WARN_IDX = np.array([int(w) for w in _WARN_CAUSE])
_FIX = ("lower the timestep (make_twin(dt=...)), raise rod_mass, or soften the loop closure "
        "(make_twin(solref=(timeconst, 1.0)) with a larger timeconst); and start on the closure "
        "surface (system.initial_state or system.project)")
#: Engine steps per call of mj_step(nstep=...) between checks of the warning counters.
CHUNK = 20000
#: Environment variable setting the twin's engine threads when ``make_twin(threads=...)`` is not given.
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
    """Engine threads of the tangent map when none are given.

    ``$LINKAGE_TWIN_THREADS``, else 1 inside a Dask worker (the workers already share the
    cores), else min(2, cores available to this process).
    """
    env = os.environ.get(THREADS_ENV, "").strip()
    if env:
        try:
            n = int(env)
        except ValueError:
            n = 0
        if n < 1:
            raise ValueError(f"{THREADS_ENV} must be a positive integer (engine threads of the twin), "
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
        raise ValueError(f"threads must be a positive integer (engine threads of the tangent map) or "
                         f"None (default: ${THREADS_ENV}, else 1 in a Dask worker, else min(2, cores)), "
                         f"got {threads!r}")
    return int(threads)


class TwinInstabilityError(ValueError):
    """The engine reported a warning (instability, bad inertia) or produced a non-finite state."""


# --------------------------------------------------------------------------- engine


class _Engine:
    """One compiled model with its MjData, a recording rollout and a pool of threads; steps with checks.

    ``threads``: threads of the tangent map's runs (``final_states``, ``run_lists``; None: :func:`default_threads`,
    resolved at the first batch). Results do not depend on it (each state runs on its own MjData).
    """

    def __init__(self, p: TwinParams, gap_tol: float = 1e-4, threads: int | None = None):
        self.p = p
        self._threads = check_threads(threads)
        self._datas: list[mujoco.MjData] = []
        self._executor: futures.ThreadPoolExecutor | None = None
        self._executor_size = 0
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
        """Threads of the tangent map's engine runs (resolved from the default at first use)."""
        if self._threads is None:
            self._threads = default_threads()
        return self._threads

    def substeps(self, dt: float, nsteps: int = 1) -> int:
        """Engine steps per step ``dt``.

        ``dt`` must be a positive integer multiple of the timestep (and ``nsteps`` such steps at
        most :data:`linkage.reduced.checks.MAX_STEPS` engine steps).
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

    # ---------------------------------------------------------------- runs on the thread pool

    def _data(self, i: int) -> mujoco.MjData:
        """The MjData of pool thread i (0: the calling thread), made at first use."""
        while len(self._datas) <= i:
            self._datas.append(mujoco.MjData(self.model))
        return self._datas[i]

    def run1(self, i: int, q: np.ndarray, v: np.ndarray, warm: np.ndarray, t: float,
             n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(qpos, qvel, qacc_warmstart) after n engine steps from (q, v) at time t, on pool thread i's MjData.

        The same numbers on every thread (the MjData is reset first, so nothing of an earlier run
        is left; MuJoCo releases the GIL while it steps). Warnings and non-finite states raise
        :class:`TwinInstabilityError`; the caller counts the steps and checks the closure gap.
        """
        m, d = self.model, self._data(i)
        mujoco.mj_resetData(m, d)
        d.qpos[:] = q
        d.qvel[:] = v
        d.qacc_warmstart[:] = warm
        d.time = t
        mujoco.mj_step(m, d, nstep=n)
        if d.warning.number[_WARN_IDX].any():  # (the counters of one array: the cheap check first)
            for w, cause in _WARN_CAUSE.items():
                if d.warning[w].number:
                    self._fail(cause, t, float(d.time))
        q1, v1 = d.qpos.copy(), d.qvel.copy()
        if not math.isfinite(float(q1.sum() + v1.sum())):
            self._fail("a non-finite state", t, float(d.time))
        return q1, v1, d.qacc_warmstart.copy()

    def run_lists(self, lists: list[list], fn) -> None:
        """Run ``fn(i, task)`` for the tasks of ``lists[i]`` in order on pool thread i, all lists at once.

        List 0 runs in the calling thread, the others on a persistent pool of ``threads - 1``
        worker threads. The first exception of any thread is raised here after all have stopped.
        """
        lists = [lst for lst in lists if lst] or [[]]
        if len(lists) == 1:
            for task in lists[0]:
                fn(0, task)
            return
        if self._executor is None or self._executor_size < len(lists) - 1:
            if self._executor is not None:
                self._executor.shutdown(wait=True)
            self._executor = futures.ThreadPoolExecutor(max_workers=self.threads - 1,
                                                        thread_name_prefix="twin-fd")
            self._executor_size = self.threads - 1
        failed = threading.Event()

        def work(i: int) -> None:
            try:
                for task in lists[i]:
                    if failed.is_set():
                        return
                    fn(i, task)
            except BaseException:
                failed.set()
                raise

        jobs = [self._executor.submit(work, i) for i in range(1, len(lists))]
        first: BaseException | None = None
        try:
            work(0)
        except BaseException as exc:
            first = exc
        for job in jobs:
            try:
                job.result()
            except BaseException as exc:
                first = first or exc
        if first is not None:
            raise first

    def final_states(self, Q: np.ndarray, V: np.ndarray, warm: np.ndarray, t: float,
                     n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(qpos (k, 6), qvel (k, 6)) after ``n`` steps from each of k initial states, at once.

        All start from the warmstart ``warm`` (nv,). Returns also the final warmstart of the last
        state. The runs are shared out over the pool (``threads``, one MjData each, the calling
        thread included); the numbers do not depend on the number of threads.
        """
        k = Q.shape[0]
        Qo = np.empty((k, st.NQ))
        Vo = np.empty((k, st.NQ))
        wl: list[np.ndarray] = [warm]
        nt = min(self.threads, k)
        lists = [list(range(i, k, nt)) for i in range(nt)]

        def one(i: int, j: int) -> None:
            Qo[j], Vo[j], wj = self.run1(i, Q[j], V[j], warm, t, n)
            if j == k - 1:
                wl[0] = wj

        self.run_lists(lists, one)
        self.steps_taken += n * k
        return Qo, Vo, wl[0]
