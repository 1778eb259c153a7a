"""Many twins in one process: a chunk of sweep points stepped together by mujoco.batch threads (in C)."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from linkage.sweep.spec import SweepSpec
from linkage.sweep.tasks import (
    build_system,
    check_point_settings,
    energy_output,
    make_record,
    quiet_engine,
    resolved_settings,
)

#: Engine steps per batch call between checks of the warning counters (as the twin's own CHUNK).
CHUNK = 20000
#: Most engine steps recorded by one rollout call (memory: nsim * ROLLOUT_STEPS * 12 floats).
ROLLOUT_STEPS = 20000
#: The engine warnings that make a twin run fail (those the twin's own stepping checks).
WARNINGS = ("mjWARN_BADQACC", "mjWARN_BADQVEL", "mjWARN_BADQPOS", "mjWARN_INERTIA",
            "mjWARN_CNSTRFULL", "mjWARN_CONTACTFULL", "mjWARN_BADCTRL")


def check_batchable(spec: SweepSpec) -> None:
    """Raise ``ValueError`` unless ``spec`` can run batched (the twin's energy statistics)."""
    if spec.system != "twin":
        raise ValueError(f"--batch runs many MuJoCo twins per process; it needs --system twin, "
                         f"got {spec.system!r} (drop --batch: the reduced systems run one per task)")
    if spec.quantity != "energy":
        raise ValueError(f"--batch supports --quantity energy, got {spec.quantity!r} "
                         "(drop --batch for lyapunov or angles)")


def run_batch(spec_dict: dict[str, Any], points: list[tuple[dict[str, float], int]],
              nthread: int = 0) -> list[dict[str, Any]]:
    """The energy statistics of the twin at several points, stepped together by ``mujoco.batch``.

    Parameters: ``spec_dict`` (:meth:`SweepSpec.to_dict`), ``points`` as ``(params, seed)`` pairs,
    ``nthread`` threads of the batch (0: all CPUs). Each point starts from its twin's
    ``initial_state(seed)`` and follows the engine exactly as :func:`analysis.sample_orbit` does
    through the twin's own ``advance``/``trajectory`` (``mujoco.batch`` is bit-identical to one
    MjData per simulation), so a point's record equals that of
    :func:`linkage.sweep.tasks.run_point`. Returns one dict per point, in order:
    ``{"record": ...}`` or ``{"error": "Type: message"}``; a failing point (bad parameters, an
    engine warning, a non-finite state) does not stop the others.
    """
    import mujoco
    from mujoco import batch as mjbatch

    from analysis.orbit import Orbit
    from analysis.stats import energy_statistics
    from linkage.twin import state as st

    spec = SweepSpec.from_dict(spec_dict)
    check_batchable(spec)
    t_start = time.perf_counter()
    results: list[dict[str, Any]] = [{} for _ in points]
    twins: dict[int, Any] = {}
    settings: dict[str, Any] | None = None
    for i, (params, _seed) in enumerate(points):
        try:
            tw = build_system(spec, params)
            s = resolved_settings(spec, tw)
            if settings is None:
                settings = s
            elif s["dt"] != settings["dt"]:
                raise ValueError(f"dt {s['dt']!r} differs from the batch's {settings['dt']!r}; give --dt")
            twins[i] = tw
        except Exception as exc:
            results[i] = {"error": f"{type(exc).__name__}: {exc}"}
    if not twins:
        return results
    assert settings is not None
    idx = sorted(twins)
    first = twins[idx[0]]
    quiet_engine()
    check_point_settings("energy", settings, first)
    dt = settings["dt"]
    k = round(dt / first.timestep)
    if k < 1 or abs(k * first.timestep - dt) > 1e-9 * dt:
        raise ValueError(f"dt = {dt!r} is not a positive integer multiple of the twin's timestep "
                         f"{first.timestep!r}; give --dt k*{first.timestep!r}")
    every, T, transient = settings["every"], settings["T"], settings["transient"]
    n_tr = round(transient / dt)
    m = int(T / (dt * every) + 1e-9) + 1
    per = k * every

    nsim = len(idx)
    b = mjbatch.Batch(first.model, nsim, nthread)
    b.set_models([twins[i].model for i in idx])
    b.reset(stage=mujoco.mjtStage.mjSTAGE_NONE)
    qpos, qvel, tt = b.bind("qpos"), b.bind("qvel"), b.bind("time")
    for j, i in enumerate(idx):
        q, v = twins[i].full_state(twins[i].initial_state(points[i][1]))
        qpos[j], qvel[j], tt[j] = q, v, 0.0
    alive = np.ones(nsim, dtype=bool)
    warn_ids = [int(getattr(mujoco.mjtWarning, w)) for w in WARNINGS]

    def fail(j: int, msg: str) -> None:
        alive[j] = False
        results[idx[j]] = {"error": msg}

    def check(done: int) -> None:
        for j in np.flatnonzero(alive):
            bad = [WARNINGS[n] for n, w in enumerate(warn_ids) if b.warning[j, w, 0] > 0]
            if bad or not (np.all(np.isfinite(qpos[j])) and np.all(np.isfinite(qvel[j]))):
                what = ", ".join(bad) if bad else "a non-finite state"
                fail(j, f"TwinInstabilityError: the engine reported {what} within {done} steps of "
                        f"{first.timestep:g}: the simulation is unstable; lower dt or raise rod_mass")

    def call(fn, ids: np.ndarray, done: int) -> None:
        """Run ``fn(ids)``; a simulation MuJoCo raised in fails alone (the others ran on)."""
        try:
            fn(ids)
        except mjbatch.SimulationError as exc:
            for j in exc.ids:
                fail(int(j), f"SimulationError: {b.error(int(j))}")
        check(done)

    done = 0
    while done < n_tr * k and alive.any():
        c = min(CHUNK, n_tr * k - done)
        call(lambda ids, c=c: b.step(ids=ids, nstep=c), np.flatnonzero(alive).astype(np.int32), done + c)
        done += c
    Q = np.empty((nsim, m, st.NQ))
    V = np.empty((nsim, m, st.NQ))
    Q[:, 0], V[:, 0] = qpos, qvel
    got = 1
    cap = max(1, ROLLOUT_STEPS // per)
    while got < m and alive.any():
        c = min(cap, m - got)
        ids = np.flatnonzero(alive).astype(np.int32)
        buf = {"qpos": np.empty((ids.size, c * per, st.NQ)), "qvel": np.empty((ids.size, c * per, st.NQ))}
        call(lambda ids, c=c, buf=buf: b.rollout(c * per, record=("qpos", "qvel"), ids=ids, out=buf),
             ids, done + c * per)
        Q[ids, got : got + c] = buf["qpos"][:, per - 1 :: per]
        V[ids, got : got + c] = buf["qvel"][:, per - 1 :: per]
        got += c
        done += c * per
    ts = (n_tr + np.arange(m) * every) * dt
    wall = (time.perf_counter() - t_start) / nsim
    for j in np.flatnonzero(alive):
        i = idx[j]
        try:
            # a fresh (m, n) array like the one sample_orbit fills: numpy's SIMD reductions in
            # observe/statistics round differently with the alignment of their input
            X = np.empty((m, twins[i].dim))
            X[:] = st.disk_state(Q[j], V[j])
            if not np.all(np.isfinite(X)):
                raise ValueError("the twin's state became non-finite; lower --dt")
            s = energy_statistics(twins[i], orbit=Orbit(ts, X), dt=dt, T=T, every=every,
                                  nbatch=settings["blocks"])
            results[i] = {"record": make_record(points[i][0], points[i][1], energy_output(s),
                                                settings, wall, batch=nsim)}
        except Exception as exc:
            results[i] = {"error": f"{type(exc).__name__}: {exc}"}
    return results


def bench_batch(ntwins: int = 8, T: float = 50.0, nthread: int = 0, repeats: int = 2) -> dict[str, Any]:
    """Time ``ntwins`` twin energy points one by one and batched; check they give the same numbers.

    One by one: the twin's own System path, one at a time; batched: on ``nthread`` threads (0: all
    cores); alternating, best of ``repeats``.

    Returns ``twins``, ``T``, ``steps`` (engine steps per twin), ``one_by_one_s``, ``batch_s``
    (wall), ``speedup``, ``one_by_one_cpu_s``, ``batch_cpu_s`` (CPU time of this process: equal
    when batching adds no work), ``nthread`` and ``max_abs_diff`` (largest difference of the W statistics, 0 when
    the two paths are bit-identical).
    """
    import os

    from linkage.sweep.tasks import run_point

    values = tuple(round(0.06 + 0.02 * i, 10) for i in range(ntwins))
    spec = SweepSpec("twin", "energy", ("mu",), (values,), fixed={"torque": "self", "nu": 1.5},
                     settings={"T": T, "transient": 0.0})
    pts = spec.points()
    warm = SweepSpec("twin", "energy", ("mu",), ((0.06,),), fixed=spec.fixed,
                     settings={"T": 0.1, "transient": 0.0})
    run_point(warm.to_dict(), {"mu": 0.06}, 0)
    run_batch(warm.to_dict(), [({"mu": 0.06}, 0)], 1)
    nthread = nthread or (os.cpu_count() or 1)
    t_one = t_batch = c_one = c_batch = math.inf
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        one = [run_point(spec.to_dict(), p.params, p.seed) for p in pts]
        t_one = min(t_one, time.perf_counter() - t0)
        c_one = min(c_one, time.process_time() - c0)
        t0, c0 = time.perf_counter(), time.process_time()
        batched = run_batch(spec.to_dict(), [(p.params, p.seed) for p in pts], nthread)
        t_batch = min(t_batch, time.perf_counter() - t0)
        c_batch = min(c_batch, time.process_time() - c0)
    diff = 0.0
    for a, r in zip(one, batched):
        if "record" not in r:
            raise RuntimeError(f"batched twin failed: {r['error']}")
        for name, d in a["data"].items():
            diff = max(diff, abs(float(d["values"]) - float(r["record"]["data"][name]["values"])))
    steps = round(T / one[0]["meta"]["dt"])
    return {"twins": ntwins, "T": T, "steps": steps, "one_by_one_s": t_one, "batch_s": t_batch,
            "speedup": t_one / t_batch, "one_by_one_cpu_s": c_one, "batch_cpu_s": c_batch,
            "nthread": nthread, "max_abs_diff": diff, "repeats": repeats}
