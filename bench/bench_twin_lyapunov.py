"""Cost of the twin's Lyapunov spectrum per step as a multiple of one bare engine step (one run, side by side).

Run: .venv/bin/python bench/bench_twin_lyapunov.py [--T 5] [--repeats 5]

Measured in one run, interleaved, each case paired with a bare run just before it (the median over
K repeats of the pair's ratio is printed), with the machine's load before and after. The ratios are
comparable within one run only; on a shared machine the 2-thread wall time needs a second idle
core to mean anything.

* the bare engine step (mj_step of the shipped model, RK4, dt = 1e-3), in us;
* engine steps per step of the physical tangent map (4 columns), counted: central vs forward;
* the forward map's engine work alone (one batch of 5 runs of 100 steps: _Engine.final_states,
  the runs shared out over the threads without the stretches' pipeline), on 1 and 2 threads;
* analysis.lyapunov_spectrum of the twin (law (18), on its attractor, T time units) per step of
  dt, as a multiple of the bare step: before issue 14 (central, QR every 10 steps, 1 thread) and
  now (forward, QR every 0.1 time units = 100 steps, each call cut in 2 stretches whose runs the
  threads share as their starts become known: 2.5 runs of wall time on 2 threads instead of the 3
  of one batch of 5) on 1 and 2 threads; wall time and CPU time
  (the process's, all threads). On a loaded machine the CPU-time ratio is the fair "one core"
  number (waiting for a core does not count); the 2-thread goal is a wall-time one.

Goals (issue 14): <= 5 engine steps per step; Lyapunov <= 6x a bare step on one core; <= 3.5x in
wall time with 2 threads on an idle machine.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import mujoco
import numpy as np

from analysis import lyapunov_spectrum
from linkage.twin import make_twin

DT = 1e-3
LAW = {"torque": "self", "mu": 0.06, "nu": 1.5}


def _load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


def main() -> int:
    """Run the measurements and print the ratios (exit status 0)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--T", type=float, default=5.0, help="time units of each Lyapunov run (default 5)")
    ap.add_argument("--repeats", type=int, default=5, help="interleaved repeats (default 5)")
    args = ap.parse_args()
    print(f"before: {_load()}; mujoco {mujoco.__version__}")
    s = make_twin(**LAW)
    x0 = s.initial_state(3)
    x = s.advance(s.project(np.concatenate([x0[:3], 30 * x0[3:]])), 0.0, DT, 20_000)  # attractor
    x = s.project(x)
    m = s.model
    d = mujoco.MjData(m)
    q, v = s.full_state(x)
    nsteps = round(args.T / DT)

    def timed(fn) -> tuple[float, float]:
        """(wall, CPU) seconds per step of ``fn()``."""
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        return (time.perf_counter() - t0) / nsteps, (time.process_time() - c0) / nsteps

    def bare():
        d.qpos[:], d.qvel[:] = q, v
        mujoco.mj_forward(m, d)
        return timed(lambda: mujoco.mj_step(m, d, nstep=nsteps))

    counted = {}
    for scheme in ("central", "forward"):
        tw = make_twin(**LAW, fd_scheme=scheme, threads=1)
        n0 = tw.engine_steps
        tw.advance_tangent(x, 0.0, DT, 100, tw.tangent_basis(x))
        counted[scheme] = (tw.engine_steps - n0) / 100

    def floor(threads: int):
        """The forward map's engine work alone: one batch of 5 runs of 100 steps per 100 steps."""
        tw = make_twin(**LAW, threads=threads)
        Q = np.tile(q, (5, 1))
        V = np.tile(v, (5, 1))
        w = np.zeros(tw.model.nv)

        def run():
            def go():
                for _ in range(nsteps // 100):
                    tw._engine.final_states(Q, V, w, 0.0, 100)
            return timed(go)
        return run

    def lyap(scheme: str, every: int, threads: int):
        tw = make_twin(**LAW, fd_scheme=scheme, threads=threads)

        def run():
            out = []
            w, c = timed(lambda: out.append(lyapunov_spectrum(tw, x, dt=DT, T=args.T, ortho_every=every,
                                                              nseg=2, tangent_transient=0.0)))
            f = nsteps / round(out[0].T / DT)  # T rounded to whole intervals: per step actually run
            return w * f, c * f
        return run

    cases = {
        "bare mj_step": bare,
        "engine floor: batch of 5 x 100 steps, 1 thread": floor(1),
        "engine floor: batch of 5 x 100 steps, 2 threads": floor(2),
        "before: central, QR every 10 steps, 1 thread": lyap("central", 10, 1),
        "central, QR every 0.1 (100 steps), 1 thread": lyap("central", 100, 1),
        "now: forward, QR every 0.1 (100 steps), 1 thread": lyap("forward", 100, 1),
        "now: forward, QR every 0.1 (100 steps), 2 threads": lyap("forward", 100, 2),
        "forward, QR every 1.0 (1000 steps), 1 thread": lyap("forward", 1000, 1),
        "forward, QR every 1.0 (1000 steps), 2 threads": lyap("forward", 1000, 2),
    }
    # each case is paired with a bare run just before it: the ratios of the pairs cancel the slow
    # changes of a shared machine's load; the median over the repeats is printed (and best times)
    ratios: dict[str, list[tuple[float, float]]] = {k: [] for k in cases if k != "bare mj_step"}
    wall = {k: math.inf for k in cases}
    cpu = {k: math.inf for k in cases}
    for _ in range(args.repeats):
        for k, fn in cases.items():
            if k == "bare mj_step":
                continue
            bw_, bc_ = bare()
            w, c = fn()
            ratios[k].append((w / bw_, c / bc_))
            wall["bare mj_step"], cpu["bare mj_step"] = min(wall["bare mj_step"], bw_), min(cpu["bare mj_step"], bc_)
            wall[k], cpu[k] = min(wall[k], w), min(cpu[k], c)
    med = {k: (float(np.median([r[0] for r in v])), float(np.median([r[1] for r in v]))) for k, v in ratios.items()}
    bw, bc = wall["bare mj_step"], cpu["bare mj_step"]
    print(f"after:  {_load()}")
    print(f"\nbare mj_step (shipped model, RK4, dt = {DT:g}): {1e6 * bw:.2f} us wall, {1e6 * bc:.2f} us CPU "
          f"(best of {args.repeats * (len(cases) - 1)} x {nsteps} steps)")
    print(f"engine steps per step of the physical tangent map (4 columns, counted): central "
          f"{counted['central']:g}, forward {counted['forward']:g}")
    print(f"\nengine floor and Lyapunov spectrum of the twin (law (18), T = {args.T:g}), cost per step of dt: "
          f"best time, and x bare = median over {args.repeats} repeats of (case / the bare run just before it)")
    for k in ratios:
        print(f"  {k:56s} {1e6 * wall[k]:7.1f} us wall = {med[k][0]:5.2f} x   "
              f"{1e6 * cpu[k]:7.1f} us CPU = {med[k][1]:5.2f} x")
    k1 = "now: forward, QR every 0.1 (100 steps), 1 thread"
    k2 = "now: forward, QR every 0.1 (100 steps), 2 threads"
    one_wall, one_cpu = med[k1]
    two = med[k2][0]

    def verdict(ok: bool) -> str:
        return "met" if ok else "NOT met"
    print("\ngoals (issue 14):")
    print(f"  tangent map <= 5 engine steps per step: forward {counted['forward']:g} -> "
          f"{verdict(counted['forward'] <= 5)}")
    print(f"  Lyapunov <= 6x bare on one core:         {one_cpu:.2f}x CPU ({one_wall:.2f}x wall) -> "
          f"{verdict(one_cpu <= 6.0)}")
    print(f"  Lyapunov <= 3.5x bare, 2 threads (wall): {two:.2f}x -> {verdict(two <= 3.5)} "
          f"(needs an idle second core; see the load above)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
