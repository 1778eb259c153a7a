"""Sweep throughput with 1 and 2 Dask workers (target >= 1.8x on 2 cores), and batched versus one-by-one twins.

Run: ``.venv/bin/python bench/bench_sweep.py [--points 16] [--T 20000] [--repeats 2] [--twins 8]
[--twin-T 20]``. Both measurements are made side by side in this one run and printed as ratios.
Cluster start-up and the first (compiling, importing) point of each worker are excluded: they are
paid once per sweep, not per point. The 1-minute load average is printed with the numbers: on a
machine busy with other work the ratios understate.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from linkage.sweep.runner import local_cluster, run_sweep
from linkage.sweep.spec import SweepSpec, parse_values
from linkage.sweep.store import PointStore, parts_dir
from linkage.sweep.tasks import run_point


def _spec(system: str, npts: int, T: float) -> SweepSpec:
    values = parse_values(f"0.05:{0.05 + 0.02 * (npts - 1):.4f}:0.02")
    return SweepSpec(system, "energy", ("mu",), (values,), fixed={"torque": "self", "nu": 1.5},
                     settings={"T": T, "transient": 100.0})


def _run(client: Any, workers: int, spec: SweepSpec, out: Path) -> tuple[float, float]:
    """(points per second, busy fraction) of one run of ``spec`` into ``out`` on ``client``.

    Busy fraction: the points' own compute time over ``workers`` x the elapsed time (1 = no time
    lost to scheduling, persisting or idle workers; it stays near 1 on a loaded machine, where
    the points themselves slow down).
    """
    t0 = time.perf_counter()
    res = run_sweep(spec, out, client=client, progress=False)
    dt = time.perf_counter() - t0
    if not res.ok:
        raise RuntimeError(f"bench sweep failed: {res.failed}")
    with PointStore(parts_dir(res.out)) as store:
        busy = sum(r["meta"]["wall_s"] for r in store.load(spec.points()).values())
    return len(res.computed) / dt, busy / (workers * dt)


def throughput(spec: SweepSpec, tmp: Path, repeats: int) -> dict[int, tuple[float, float]]:
    """Best (points/s, busy fraction) of ``repeats`` runs of ``spec`` on 1- and 2-worker clusters.

    The runs alternate between the local clusters of 1 and 2 workers, so that a burst of outside
    load hits both alike.

    Start-up is excluded: the clusters are started first, every worker and this process run one
    short point of the same sweep (imports, compiled kernels), then the runs are timed.
    """
    from distributed import Client

    warm = SweepSpec(spec.system, spec.quantity, spec.params, ((spec.values[0][0],),),
                     fixed=spec.fixed, settings={**spec.settings, "T": 10.0})
    best: dict[int, tuple[float, float]] = {}
    with local_cluster(1) as c1, Client(c1) as k1, local_cluster(2) as c2, Client(c2) as k2:
        clients = {1: k1, 2: k2}
        for k in clients.values():
            k.run(run_point, warm.to_dict(), warm.points()[0].params, 0)
        run_sweep(warm, tmp / "warm.nc", client=k1, progress=False)  # imports of this process
        for rep in range(repeats):
            for w, k in clients.items():
                r = _run(k, w, spec, tmp / f"w{w}_{rep}.nc")
                if w not in best or r[0] > best[w][0]:
                    best[w] = r
    return best


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark with the command-line arguments ``argv``, print the results, return 0."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--system", default="hinge", help="system of the throughput sweep (default: hinge)")
    p.add_argument("--points", type=int, default=16, help="points of the throughput sweep")
    p.add_argument("--T", type=float, default=20000.0, help="time units per point")
    p.add_argument("--repeats", type=int, default=2, help="runs per worker count (best is kept)")
    p.add_argument("--twins", type=int, default=8, help="twins in the batch comparison")
    p.add_argument("--twin-T", type=float, default=20.0, help="time units per twin")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args(argv)

    spec = _spec(args.system, args.points, args.T)
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as d:
        best = throughput(spec, Path(d), args.repeats)
    (r1, b1), (r2, b2) = best[1], best[2]
    res = {"system": args.system, "points": args.points, "T": args.T, "repeats": args.repeats,
           "points_per_s_1_worker": r1, "points_per_s_2_workers": r2, "ratio_2_over_1": r2 / r1,
           "busy_fraction_1_worker": b1, "busy_fraction_2_workers": b2, "target_ratio": 1.8}
    try:
        from linkage.sweep.batch import bench_batch
    except ImportError as exc:  # the twin is not there yet
        res["batch"] = f"unavailable: {exc}"
    else:
        res["batch"] = bench_batch(args.twins, args.twin_T, repeats=args.repeats)
    res["cores"] = os.cpu_count()
    res["load_average"] = [load0, os.getloadavg()[0]]
    if args.json:
        print(json.dumps(res))
        return 0
    print(f"{res['cores']} cores; 1-minute load average {load0:.1f} before, "
          f"{res['load_average'][1]:.1f} after" + ("  (busy machine: the ratios understate)"
                                                   if max(res["load_average"]) > 1.5 else ""))
    print(f"sweep throughput, {args.system}, {args.points} points of T = {args.T:g}, "
          f"best of {args.repeats}:")
    print(f"  1 worker : {r1:7.3f} points/s   workers busy {100 * b1:.0f} % of the time")
    print(f"  2 workers: {r2:7.3f} points/s   workers busy {100 * b2:.0f} % of the time   "
          f"ratio {r2 / r1:.2f}x (target >= 1.8x on 2 cores)")
    b = res["batch"]
    if isinstance(b, str):
        print(f"twin batch vs one-by-one: {b}")
    else:
        print(f"twin, {b['twins']} twins of T = {b['T']:g} ({b['steps']} MuJoCo steps each):")
        print(f"  one twin at a time    : {b['one_by_one_s']:7.3f} s  (CPU {b['one_by_one_cpu_s']:.3f} s)")
        print(f"  mujoco.batch ({b['nthread']} thr.) : {b['batch_s']:7.3f} s  (CPU {b['batch_cpu_s']:.3f} s)   "
              f"speed-up {b['speedup']:.2f}x   max |difference| {b['max_abs_diff']:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
