"""Cost of the twin's finite-difference tangent map as a ratio to one engine step (one run).

Run: .venv/bin/python bench/bench_twin_tangent.py [--repeats K]

advance_tangent(x, t, dt, nsteps, V) per step of dt, divided by the cost of one mj_step of the
same model measured in the same run (best of K interleaved repeats, 1 thread, CPU time of the
process: on a shared machine waiting for a core does not count; the machine's load is printed). The physical map along the p = 4 basis directions needs 4 perturbed engine steps and the
nominal one per step with forward differences (5, the default), 8 + 1 with central ones (9); one
column needs 2 / 3; the 12-D unrestricted map along all 12 directions 13 / 25 (central is the
12-D default). The counted engine steps per step are printed next to the times. For comparison,
mjd_transitionFD (centred, full 12-D state; it does not support RK4, so timed on the Euler model).
The Lyapunov spectrum's cost, 1 and 2 threads: bench/bench_twin_lyapunov.py.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import mujoco
import numpy as np

from linkage.twin import make_twin


def main() -> int:
    """Run the measurements and print the ratios (exit status 0)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="interleaved repeats, best kept (default 3)")
    args = ap.parse_args()
    s = make_twin(threads=1)
    sc = make_twin(fd_scheme="central", threads=1)
    f = make_twin(full_state=True, threads=1)
    ff = make_twin(full_state=True, fd_scheme="forward", threads=1)
    x = s.initial_state(0)
    x = s.project(s.advance(s.project(np.concatenate([x[:3], x[3:] * 35])), 0.0, s.timestep, 10))
    # (on the surface exactly: every twin below lifts it alike, with no constraint-violating part)
    z = f.lift(s.project(x))
    B = s.tangent_basis(x)
    dt = s.timestep
    m = s.model
    d = mujoco.MjData(m)
    q, v = s.full_state(x)

    def one_step():
        d.qpos[:], d.qvel[:] = q, v
        n = 20000
        t0 = time.process_time()
        mujoco.mj_step(m, d, nstep=n)
        return (time.process_time() - t0) / n

    counted = {}

    def tangent(name, system, state, V, nsteps, reps):
        n0 = system.engine_steps
        system.advance_tangent(state, 0.0, dt, nsteps, V)
        counted[name] = (system.engine_steps - n0) / nsteps

        def run():
            t0 = time.process_time()
            for _ in range(reps):
                system.advance_tangent(state, 0.0, dt, nsteps, V)
            return (time.process_time() - t0) / (reps * nsteps)
        return run

    me = make_twin(integrator="Euler").model
    de = mujoco.MjData(me)
    de.qpos[:], de.qvel[:] = q, v
    A = np.zeros((2 * me.nv, 2 * me.nv))
    Bm = np.zeros((2 * me.nv, me.nu))

    def euler_step():
        n = 20000
        de.qpos[:], de.qvel[:] = q, v
        t0 = time.process_time()
        mujoco.mj_step(me, de, nstep=n)
        return (time.process_time() - t0) / n

    def transition_fd():
        reps = 200
        t0 = time.process_time()
        for _ in range(reps):
            mujoco.mjd_transitionFD(me, de, 1e-6, True, A, Bm, None, None)
        return (time.process_time() - t0) / reps

    cases = {"one engine step (RK4)": one_step}
    for nsteps, reps in ((1, 200), (10, 40), (100, 6), (1000, 1)):
        for tag, system in (("forward", s), ("central", sc)):
            name = f"physical, 4 columns, {tag}, nsteps={nsteps}"
            cases[name] = tangent(name, system, x, B, nsteps, reps)
    for nsteps, reps in ((10, 40), (100, 6)):
        for tag, system in (("forward", s), ("central", sc)):
            name = f"physical, 1 column, {tag}, nsteps={nsteps}"
            cases[name] = tangent(name, system, x, B[:, :1], nsteps, reps)
        for tag, system in (("central", f), ("forward", ff)):
            name = f"full 12-D, 12 columns, {tag}, nsteps={nsteps}"
            cases[name] = tangent(name, system, z, np.eye(12), nsteps, reps)
    cases["one engine step (Euler)"] = euler_step
    cases["mjd_transitionFD (Euler, centred)"] = transition_fd
    best = {k: math.inf for k in cases}
    for _ in range(args.repeats):
        for k, fn in cases.items():
            best[k] = min(best[k], fn())
    step = best["one engine step (RK4)"]
    one, five, _ = os.getloadavg()
    print(f"finite-difference tangent map of the twin, cost per step of dt = {dt:g} "
          f"(best of {args.repeats}; one RK4 engine step = {1e6 * step:.2f} us; load average "
          f"{one:.2f} / {five:.2f} (1 / 5 min) on {os.cpu_count()} cores)")
    for k, v in best.items():
        if "Euler" in k:
            continue
        c = f"  ({counted[k]:g} counted)" if k in counted else ""
        print(f"  {k:48s} {1e6 * v:9.2f} us   = {v / step:6.2f} engine steps{c}")
    e = best["one engine step (Euler)"]
    print(f"  {'mjd_transitionFD (Euler, centred)':48s} {1e6 * best['mjd_transitionFD (Euler, centred)']:9.2f} us"
          f"   = {best['mjd_transitionFD (Euler, centred)'] / e:6.2f} Euler engine steps")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
