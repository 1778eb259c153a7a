"""Cost of the electronic twin (ngspice) per normalised time unit against (27) in the project's kernel.

Prints, side by side in one run: the machine's load, then for ngspice (default settings tmax = 1 us,
reltol = 1e-3, and a finer tmax) the wall-clock and CPU seconds (of the ngspice child processes)
per unit of tau, its time points per tau, and for (27) the CPU seconds per tau of the compiled RK4
kernel at its default step (dt = 0.005, 200 steps per tau); then the ratios. Best of 3 runs each.
Then the Monte Carlo's throughput (``linkage.electronic.montecarlo.monte_carlo``, ±1 % parts, 100
tau per circuit, the same circuits) with 1 and 2 circuits classified at once (each runs its two
ngspice processes side by side), and their ratio.
Run: ``.venv/bin/python bench/bench_spice.py [--record FILE.json]`` (a few minutes; needs ngspice).
``--record`` writes every printed number (each run's times, the date, the machine, the load before
and after) to FILE.json, atomically; its folder must exist. ``docs/results/bench_spice.json`` is
written by ``--record`` of it.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import resource
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import cpu_model, write_atomic

from linkage.electronic import NgspiceNotFound, make_circuit_spice
from linkage.reduced import make_reduced

T_SPICE = 200.0  # tau per ngspice run
T_27 = 2000.0    # tau per (27) run
MC_N, MC_T = 8, 100.0  # circuits and tau per circuit of the Monte Carlo's throughput


def child_cpu() -> float:
    """CPU seconds (user + system) of the finished child processes (the ngspice runs)."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def spice_cost(tmax: float) -> dict[str, float]:
    """Best of 3: wall and child-CPU seconds per tau, time points per tau, of one ngspice run."""
    s = make_circuit_spice(tmax=tmax)
    x = s.initial_state(0)
    best = {"tmax": tmax, "reltol": 1e-3, "T": T_SPICE, "wall": math.inf, "cpu": math.inf, "points": 0.0,
            "wall_runs": [], "cpu_runs": []}
    for _ in range(3):
        c0, t0 = child_cpu(), time.perf_counter()
        s.run(x, 0.0, s.default_dt, round(T_SPICE / s.default_dt))
        wall, cpu = time.perf_counter() - t0, child_cpu() - c0
        best["wall_runs"].append(wall / T_SPICE)
        best["cpu_runs"].append(cpu / T_SPICE)
        best["wall"] = min(best["wall"], wall / T_SPICE)
        best["cpu"] = min(best["cpu"], cpu / T_SPICE)
        best["points"] = s.last_run["timepoints"] / T_SPICE
    return best


def kernel_cost() -> tuple[float, list[float]]:
    """Best of 3 and each run: CPU seconds per tau of (27)'s RK4 kernel at its default step."""
    c = make_reduced("circuit")
    x = c.advance(c.initial_state(0), 0.0, c.default_dt, 1000)  # compiled (or loaded) first
    n = round(T_27 / c.default_dt)
    runs = []
    for _ in range(3):
        t0 = time.process_time()
        c.advance(x, 0.0, c.default_dt, n)
        runs.append((time.process_time() - t0) / T_27)
    return min(runs), runs


def montecarlo_rate(workers: int) -> float:
    """Circuits per minute of :func:`linkage.electronic.montecarlo.monte_carlo` with ``workers``."""
    from linkage.electronic.montecarlo import monte_carlo

    t0 = time.perf_counter()
    r = monte_carlo(MC_N, tol_rc=0.01, T=MC_T, workers=workers, seed=5)
    assert len(r["circuits"]) == MC_N
    return MC_N / (time.perf_counter() - t0) * 60.0




def main(argv: list[str] | None = None) -> int:
    """Run the bench; 2 without ngspice."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--record", type=Path, default=None, metavar="FILE.json",
                    help="write every number to FILE.json (atomically; its folder must exist)")
    args = ap.parse_args(argv)
    if args.record is not None and not args.record.parent.resolve().is_dir():
        ap.error(f"--record: the folder {str(args.record.parent)!r} of {str(args.record)!r} does not exist")
    try:
        make_circuit_spice()
    except NgspiceNotFound as exc:
        print(exc, file=sys.stderr)
        return 2
    load = os.getloadavg()
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    print(f"machine: {os.cpu_count()} CPUs, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} "
          "(1, 5, 15 min; the other jobs share the cores)")
    k, k_runs = kernel_cost()
    rows = [(tm, spice_cost(tm)) for tm in (1e-6, 2.5e-7)]
    print(f"\n{'':40}{'wall s/tau':>12}{'CPU s/tau':>12}{'points/tau':>12}{'CPU ratio':>12}")
    print(f"{'(27), RK4 kernel, dt = 0.005':<40}{'':>12}{k:>12.2e}{200:>12}{1:>12}")
    for tm, r in rows:
        label = f"ngspice, tmax = {tm * 1e6:g} us, reltol 1e-3"
        print(f"{label:<40}{r['wall']:>12.2e}{r['cpu']:>12.2e}{r['points']:>12.0f}{r['cpu'] / k:>12.0f}")
    d = rows[0][1]
    print(f"\nngspice at the default setting costs {d['cpu'] / k:.0f}x the CPU of (27) per unit of tau "
          f"({d['cpu'] * 1e4:.0f} s of CPU per 1e4 tau against {k * 1e4:.2f} s); per time point "
          f"{d['cpu'] / d['points'] * 1e6:.0f} us against {k / 200 * 1e6:.2f} us per RK4 step")
    rates = {w: montecarlo_rate(w) for w in (1, 2)}
    print(f"\nMonte Carlo, {MC_N} circuits of {MC_T:g} tau (±1 % parts; those with every mu_k < 0 need "
          "no run): " + ", ".join(f"{w} worker(s) {r:.1f} circuits/min" for w, r in rates.items())
          + f"; ratio 2/1 = {rates[2] / rates[1]:.2f}")
    load_end = os.getloadavg()
    print(f"load average after: {load_end[0]:.2f}")
    if args.record is not None:
        dt27 = float(make_reduced("circuit").default_dt)
        write_atomic(args.record, {
            "meta": {"date": started, "machine": cpu_model(), "cpus": os.cpu_count(), "load_start": list(load),
                     "load_end": list(load_end), "python": platform.python_version()},
            "kernel_27": {"dt": dt27, "T": T_27, "points_per_tau": round(1 / dt27), "cpu": k,
                          "cpu_runs": k_runs},
            "ngspice": [r for _, r in rows],
            "montecarlo": {"n": MC_N, "T": MC_T, "tol_rc": 0.01, "seed": 5,
                           "per_minute": {str(w): r for w, r in rates.items()}}})
        print(f"recorded {args.record}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
