"""Cost of the analysis tools on the reduced systems, measured side by side in one run (issue 14, goal 2).

  .venv/bin/python bench/bench_analysis.py [--T 400] [--repeat 3] [--runs 1] [--quick] [--record FILE.json]

Prints, with the machine's load at the start and the end (CPU time of this process, best of
``--repeat`` interleaved rounds):

1. The kernel: CPU microseconds per RK4 step of the potential model (21) (self law, mu = 0.39,
   nu = 1.5) with 6 tangent vectors, the project's compiled step (``advance_tangent``) against a
   structured hand-written numba step of the same equations in this file (the same orbit and
   tangent vectors, checked). Goal: within 1.5x.
2. The default path: ``analysis.lyapunov_spectrum`` (QR every 10 steps, the default) per step
   against the kernel's own cost per step for the same work (``tangent_qr``: the same steps,
   projections and QR in one compiled call), and against the generic loop (the same system with
   ``tangent_qr`` hidden: one ``advance_tangent`` call per interval). Goal: overhead <= 1.3x.
3. ``hyperbolicity_angles`` and ``covariant_lyapunov_vectors`` (every = 10) as multiples of the
   Lyapunov run over the same T. Goals: <= 2x and <= 3x.

Systems: the hinge model with law (15) (mu = 0.12, nu = 1.5; 4 physical vectors, the projection
after every step) and the potential model (21) (6 vectors).

``--runs N`` measures part 1 N times (a few seconds each) and prints each ratio and their spread.
``--record FILE.json`` writes every printed number (with the date, the machine, the load at the start
and the end, the versions) to FILE.json, atomically; its folder must exist.
``docs/results/bench_analysis.json`` is written by ``--T 1000 --runs 5 --record`` of it.
"""

from __future__ import annotations

import os

if __name__ == "__main__":  # one BLAS thread (numpy's small batched QR/SVD); not when imported
    for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_v, "1")

import argparse
import math
import platform
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import cpu_model, load_line, ncpus, write_atomic

CPU = time.process_time
GOALS = {"kernel": 1.5, "overhead": 1.3, "angles": 2.0, "clv": 3.0}
SYSTEMS = {"hinge-energy": ("hinge", {"torque": "energy", "mu": 0.12, "nu": 1.5}),
           "potential": ("potential", {"torque": "self", "mu": 0.39, "nu": 1.5})}


@numba.njit(cache=True, error_model="numpy")
def hand_potential_rk4(x0, V0, dt, nsteps, mu, nu):  # pragma: no cover (compiled)
    """Structured RK4 of (21), self law, with the tangent vectors V (6, k): the reference hand kernel.

    dtheta' = dw;  dw_i' = -s_i (s . dtheta) + G c_i dtheta_i + (mu - 3 nu w_i^2) dw_i.
    """
    k = V0.shape[1]
    x = x0.copy()
    V = V0.copy()
    xs = np.empty(6)
    f = np.empty(6)
    acc = np.empty(6)
    KV = np.empty((6, k))
    accV = np.empty((6, k))
    Vs = np.empty((6, k))
    s = np.empty(3)
    c = np.empty(3)
    for _ in range(nsteps):
        for i in range(6):
            xs[i] = x[i]
        for j in range(k):
            for i in range(6):
                Vs[i, j] = V[i, j]
        for st in range(4):
            for i in range(3):
                s[i] = math.sin(xs[i])
                c[i] = math.cos(xs[i])
            G = c[0] + c[1] + c[2]
            for i in range(3):
                w = xs[3 + i]
                f[i] = w
                f[3 + i] = (mu - nu * w * w) * w + G * s[i]
            for j in range(k):
                sd = s[0] * Vs[0, j] + s[1] * Vs[1, j] + s[2] * Vs[2, j]
                for i in range(3):
                    w = xs[3 + i]
                    KV[i, j] = Vs[3 + i, j]
                    KV[3 + i, j] = -s[i] * sd + G * c[i] * Vs[i, j] + (mu - 3.0 * nu * w * w) * Vs[3 + i, j]
            wgt = 1.0 if (st == 0 or st == 3) else 2.0
            a = 0.5 * dt if st < 2 else dt
            for i in range(6):
                if st == 0:
                    acc[i] = f[i]
                else:
                    acc[i] += wgt * f[i]
                xs[i] = x[i] + a * f[i]
            for j in range(k):
                for i in range(6):
                    if st == 0:
                        accV[i, j] = KV[i, j]
                    else:
                        accV[i, j] += wgt * KV[i, j]
                    Vs[i, j] = V[i, j] + a * KV[i, j]
        h6 = dt / 6.0
        for i in range(6):
            x[i] += h6 * acc[i]
        for j in range(k):
            for i in range(6):
                V[i, j] += h6 * accV[i, j]
    return x, V


class Generic:
    """The same system without ``tangent_qr``: the analysis takes its generic loop."""

    def __init__(self, s):
        self._s = s

    def __getattr__(self, name):
        if name == "tangent_qr":
            raise AttributeError(name)
        return getattr(self._s, name)


def best(jobs, repeat):
    """CPU seconds (best of ``repeat`` interleaved rounds) and the last result of each thunk."""
    t = [math.inf] * len(jobs)
    out = [None] * len(jobs)
    for _ in range(repeat):
        for i, fn in enumerate(jobs):
            c = CPU()
            out[i] = fn()
            t[i] = min(t[i], CPU() - c)
    return t, out






def verdict(name, value):
    """'met' or 'not met' against the goal of ``name``."""
    g = GOALS[name]
    return f"goal <= {g:g}x: {'met' if value <= g else 'NOT met'}"


def kernel_section(make_system, repeat, nsteps):
    """Part 1: the project's RK4 tangent step of (21) against the hand kernel."""
    s = make_system("potential", torque="self", mu=0.39, nu=1.5)
    x = s.advance(s.initial_state(0), 0.0, 0.02, 5000)
    V = np.eye(6)
    dt = 0.01
    hand_potential_rk4(x, V, dt, 2, 0.39, 1.5)
    s.advance_tangent(x, 0.0, dt, 2, V)
    rp, rh = s.advance_tangent(x, 0.0, dt, 500, V), hand_potential_rk4(x, V, dt, 500, 0.39, 1.5)
    ex = float(np.max(np.abs(rp[0] - rh[0])))
    ev = float(np.max(np.abs(rp[1] - rh[1])) / np.max(np.abs(rh[1])))
    assert ex < 1e-9 and ev < 1e-9, (ex, ev)   # the same step (500 steps: before chaos parts them)
    rounds = max(5, 2 * repeat)
    (tp, th), _ = best([lambda: s.advance_tangent(x, 0.0, dt, nsteps, V),
                        lambda: hand_potential_rk4(x, V, dt, nsteps, 0.39, 1.5)], rounds)
    r = tp / th
    print(f"\n1. kernel: RK4 step of (21) with 6 tangent vectors, dt = {dt}, {nsteps} steps "
          f"(same step: after 500 steps state {ex:.0e}, vectors {ev:.0e} relative)")
    print(f"   project advance_tangent {tp / nsteps * 1e6:6.3f} us/step, hand kernel "
          f"{th / nsteps * 1e6:6.3f} us/step: ratio {r:.2f} ({verdict('kernel', r)})")
    return {"kernel_us": tp / nsteps * 1e6, "hand_us": th / nsteps * 1e6, "ratio": r, "dt": dt,
            "nsteps": nsteps, "rounds": rounds, "check_state": ex, "check_vectors": ev}


def tools_section(key, make_system, analysis, T, repeat):
    """Parts 2 and 3 for one system."""
    name, kw = SYSTEMS[key]
    s = make_system(name, **kw)
    g = Generic(s)
    dt = float(s.default_dt)
    every = 10
    x = s.advance(s.initial_state(0), 0.0, dt, round(200 / dt))
    V0 = s.tangent_basis(x)
    nint = round(T / (dt * every))
    steps = nint * every
    lya = dict(dt=dt, T=T, tangent_transient=0.0, nseg=10)
    ang = dict(dt=dt, T=T, every=every, forward_transient=0.0, backward_transient=0.0)
    analysis.lyapunov_spectrum(s, x, dt=dt, T=20 * dt * every, nseg=2)  # compile / load
    analysis.hyperbolicity_angles(s, x, dt=dt, T=5 * dt * every, every=every)
    analysis.covariant_lyapunov_vectors(s, x, dt=dt, T=5 * dt * every, every=every)
    jobs = [lambda: s.tangent_qr(x, 0.0, dt, every, nint, V0, physical=True),
            lambda: analysis.lyapunov_spectrum(s, x, **lya),
            lambda: analysis.hyperbolicity_angles(s, x, **ang),
            lambda: analysis.covariant_lyapunov_vectors(s, x, **ang)]
    (tk, tl, ta, tc), (_k, rl, ra, _rc) = best(jobs, repeat)
    Tg = min(T, 40.0)
    (tg,), (rg,) = best([lambda: analysis.lyapunov_spectrum(g, x, **{**lya, "T": Tg})], 1)
    tg *= T / Tg
    us = 1e6 / steps
    ov, ra_, rc_ = tl / tk, ta / tl, tc / tl
    print(f"\n2./3. {key}: {s.name} {s.params}, dt = {dt}, QR every {every} steps, T = {T:g} "
          f"({steps} steps, k = {V0.shape[1]})")
    print(f"   kernel's own cost (tangent_qr, one call) {tk * us:7.3f} us/step")
    print(f"   lyapunov_spectrum (default = fast path)  {tl * us:7.3f} us/step: overhead {ov:.2f} "
          f"({verdict('overhead', ov)})")
    print(f"   generic loop (advance_tangent per interval, T = {Tg:g}) {tg * us:7.3f} us/step: "
          f"{tg / tl:.1f}x the fast path")
    print(f"   hyperbolicity_angles {ta:7.3f} s = {ra_:.2f}x the Lyapunov run ({verdict('angles', ra_)})")
    print(f"   covariant_lyapunov_vectors {tc:7.3f} s = {rc_:.2f}x the Lyapunov run ({verdict('clv', rc_)})")
    print(f"   exponents {np.array2string(rl.exponents, precision=4)} +- "
          f"{np.array2string(rl.stderr, precision=4)}; generic (T = {Tg:g}) "
          f"{np.array2string(rg.exponents, precision=3)}; phi_min {ra.stats['phi_min']:.3f}, "
          f"lambda1 forward/adjoint {ra.lambda1_forward:.4f}/{ra.lambda1_adjoint:.4f}")
    return {"system": s.name, "params": {k: float(v) for k, v in kw.items() if k != "torque"},
            "torque": kw["torque"], "dt": dt, "every": every, "T": T, "steps": steps, "k": int(V0.shape[1]),
            "T_generic": Tg, "kernel_us": tk * us, "lyapunov_us": tl * us, "generic_us": tg * us,
            "angles_s": ta, "clv_s": tc, "overhead": ov, "angles": ra_, "clv": rc_,
            "generic_over_fast": tg / tl, "exponents": [float(v) for v in rl.exponents],
            "stderr": [float(v) for v in rl.stderr], "phi_min": float(ra.stats["phi_min"]),
            "lambda1_forward": float(ra.lambda1_forward), "lambda1_adjoint": float(ra.lambda1_adjoint)}


def main(argv=None) -> int:
    """Run the three parts and print the goals."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--T", type=float, default=400.0, help="time of the timed runs (default 400)")
    ap.add_argument("--repeat", type=int, default=3, help="best of N interleaved rounds (default 3)")
    ap.add_argument("--runs", type=int, default=1,
                    help="measure part 1 (the kernel, a few seconds) N times and give the spread (default 1)")
    ap.add_argument("--quick", action="store_true", help="T = 100, repeat 2")
    ap.add_argument("--record", type=Path, default=None, metavar="FILE.json",
                    help="write every number to FILE.json (atomically; its folder must exist)")
    args = ap.parse_args(argv)
    if args.quick:
        args.T, args.repeat = 100.0, 2
    if not (math.isfinite(args.T) and args.T >= 10) or args.repeat < 1 or args.runs < 1:
        ap.error("--T must be >= 10, --repeat >= 1 and --runs >= 1")
    if args.record is not None and not args.record.parent.resolve().is_dir():
        ap.error(f"--record: the folder {str(args.record.parent)!r} of {str(args.record)!r} does not exist")
    import analysis
    from linkage.registry import make_system

    w0 = time.perf_counter()
    print("bench_analysis (issue 14, goal 2): CPU time of this process, best of "
          f"{args.repeat} interleaved rounds")
    print(load_line("start"))
    load_start = list(os.getloadavg())
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    runs = [kernel_section(make_system, args.repeat, 200_000) for _ in range(args.runs)]
    if args.runs > 1:
        rs = [k["ratio"] for k in runs]
        print(f"   kernel ratio over {args.runs} runs: " + ", ".join(f"{r:.2f}" for r in rs)
              + f"; min {min(rs):.2f}, median {float(np.median(rs)):.2f}, max {max(rs):.2f}; "
              f"within {GOALS['kernel']:g}x in {sum(r <= GOALS['kernel'] for r in rs)} of {args.runs}")
    res = {}
    for key in SYSTEMS:
        res[key] = tools_section(key, make_system, analysis, args.T, args.repeat)
    print("\n=== goals (issue 14, goal 2)")
    kr = float(np.median([k["ratio"] for k in runs]))
    print(f"  kernel within {GOALS['kernel']:g}x of the hand kernel: {kr:.2f}x"
          + (f" (median of {args.runs} runs)" if args.runs > 1 else "")
          + f" -> {'met' if kr <= GOALS['kernel'] else 'NOT met'}")
    for part in ("overhead", "angles", "clv"):
        vals = {k: res[k][part] for k in SYSTEMS}
        worst = max(vals.values())
        print(f"  {part:<8} <= {GOALS[part]:g}x: " + ", ".join(f"{k} {v:.2f}x" for k, v in vals.items())
              + f" -> {'met' if worst <= GOALS[part] else 'NOT met'}")
    print(load_line("end"))
    wall = time.perf_counter() - w0
    print(f"total wall {wall:.0f} s")
    if args.record is not None:
        write_atomic(args.record, {
            "meta": {"date": started, "machine": cpu_model(), "cpus": ncpus(), "load_start": load_start,
                     "load_end": list(os.getloadavg()), "wall_s": wall, "T": args.T, "repeat": args.repeat,
                     "runs": args.runs, "python": platform.python_version(), "numpy": np.__version__,
                     "numba": numba.__version__, "goals": GOALS},
            "kernel_runs": runs, **{k: res[k] for k in SYSTEMS}})
        print(f"recorded {args.record}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
