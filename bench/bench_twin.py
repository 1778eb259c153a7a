"""Cost per engine step of the twin: in-engine torque law vs bare mj_step vs Python controllers (one run).

Run: .venv/bin/python bench/bench_twin.py [--steps N] [--repeats K]

Every variant steps the same mechanism from the same state; the variants are interleaved and the
best of K repeats is kept, so the ratios are measured side by side under the same machine load.
Target: in-engine law / bare <= 1.15.
"""

from __future__ import annotations

import argparse
import math
import time

import mujoco
import numpy as np

from linkage.twin import make_twin
from linkage.twin import reference as ref


def _state():
    s = make_twin(torque="none")
    x = s.initial_state(0)
    x = s.project(np.concatenate([x[:3], x[3:] * (0.35 / np.linalg.norm(x[3:]))]))
    return s.full_state(x)


def main() -> int:
    """Run the measurements and print the ratios (exit status 0)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000, help="engine steps per measurement (default 20000)")
    ap.add_argument("--repeats", type=int, default=5, help="interleaved repeats, best kept (default 5)")
    args = ap.parse_args()
    q0, v0 = _state()
    n = args.steps

    def engine(m):
        d = mujoco.MjData(m)

        def run():
            d.qpos[:], d.qvel[:] = q0, v0
            t0 = time.perf_counter()
            mujoco.mj_step(m, d, nstep=n)
            return time.perf_counter() - t0
        return run

    def python_loop(m, torque, mu, nu, k):
        d = mujoco.MjData(m)

        def run():
            d.qpos[:], d.qvel[:] = q0, v0
            t0 = time.perf_counter()
            ref.python_loop(m, d, k, torque, mu, nu)
            return (time.perf_counter() - t0) * n / k
        return run

    def callback(m, torque, mu, nu, k):
        d = mujoco.MjData(m)

        def run():
            d.qpos[:], d.qvel[:] = q0, v0
            with ref.passive_callback(torque, mu, nu):
                t0 = time.perf_counter()
                mujoco.mj_step(m, d, nstep=k)
                el = time.perf_counter() - t0
            return el * n / k
        return run

    def system_advance(s):
        x = s.initial_state(0)
        x = s.project(np.concatenate([x[:3], x[3:] * 35]))

        def run():
            t0 = time.perf_counter()
            s.advance(x, 0.0, s.timestep, n)
            return time.perf_counter() - t0
        return run

    rows = {}
    k_py = max(1000, n // 10)
    for torque, mu, nu in (("self", 0.06, 1.5), ("energy", 0.12, 1.5)):
        law = make_twin(torque=torque, mu=mu, nu=nu).model
        bare_same = make_twin(torque=torque, mu=mu, nu=nu).model
        bare_same.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_DAMPER
        none = make_twin(torque="none").model
        rows[torque] = {
            "in-engine law": engine(law),
            "bare mj_step (same model, damper off)": engine(bare_same),
            "bare mj_step (torque none model)": engine(none),
            "Python loop (qfrc_applied per step)": python_loop(none, torque, mu, nu, k_py),
            "Python mjcb_passive callback": callback(none, torque, mu, nu, k_py),
            "TwinSystem.advance (one call)": system_advance(make_twin(torque=torque, mu=mu, nu=nu)),
        }
    best = {t: {k: math.inf for k in r} for t, r in rows.items()}
    for _ in range(args.repeats):
        for t, r in rows.items():
            for k, fn in r.items():
                best[t][k] = min(best[t][k], fn())
    print(f"cost per engine step (best of {args.repeats} interleaved repeats of {n} steps; RK4, "
          f"dt = 1e-3; mujoco {mujoco.__version__})")
    for t, r in best.items():
        base = r["bare mj_step (same model, damper off)"]
        print(f"\ntorque law {t!r}:")
        for k, v in r.items():
            print(f"  {k:40s} {1e6 * v / n:8.2f} us/step   ratio to bare {v / base:6.3f}")
        ratio = r["in-engine law"] / base
        print(f"  => in-engine law / bare = {ratio:.3f} (target <= 1.15: {'met' if ratio <= 1.15 else 'NOT met'}); "
              f"Python loop / in-engine = {r['Python loop (qfrc_applied per step)'] / r['in-engine law']:.2f}; "
              f"callback / in-engine = {r['Python mjcb_passive callback'] / r['in-engine law']:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
