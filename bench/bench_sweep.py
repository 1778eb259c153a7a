"""Sweep throughput with 1 and 2 Dask workers (target >= 1.8x on 2 cores), and batched versus one-by-one twins.

Run: ``.venv/bin/python bench/bench_sweep.py [--points 16] [--T 1500] [--twins 4] [--twin-T 20]``. Both
measurements are made side by side in this one run and printed as ratios. Cluster start-up and
the first (compiling, importing) point of each worker are excluded: they are paid once per sweep,
not per point.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from linkage.sweep.runner import local_cluster, run_sweep
from linkage.sweep.spec import SweepSpec, parse_values
from linkage.sweep.tasks import run_point


def _spec(system: str, npts: int, T: float) -> SweepSpec:
    values = parse_values(f"0.05:{0.05 + 0.02 * (npts - 1):.4f}:0.02")
    return SweepSpec(system, "energy", ("mu",), (values,), fixed={"torque": "self", "nu": 1.5},
                     settings={"T": T, "transient": 100.0})


def throughput(workers: int, spec: SweepSpec, tmp: Path) -> float:
    """Points per second of ``spec`` on a local cluster of ``workers`` processes (warm workers)."""
    from distributed import Client

    warm = SweepSpec(spec.system, "energy", spec.params, ((0.3,),), fixed=spec.fixed,
                     settings={"T": 10.0, "transient": 0.0})
    with local_cluster(workers) as cluster, Client(cluster) as client:
        client.run(run_point, warm.to_dict(), warm.points()[0].params, 0)  # imports, kernels
        t0 = time.perf_counter()
        out = run_sweep(spec, tmp / f"w{workers}.nc", client=client, progress=False)
        dt = time.perf_counter() - t0
    if not out.ok:
        raise RuntimeError(f"bench sweep failed: {out.failed}")
    return len(out.computed) / dt


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--system", default="hinge", help="system of the throughput sweep (default: hinge)")
    p.add_argument("--points", type=int, default=16, help="points of the throughput sweep")
    p.add_argument("--T", type=float, default=1500.0, help="time units per point")
    p.add_argument("--twins", type=int, default=4, help="twins in the batch comparison")
    p.add_argument("--twin-T", type=float, default=20.0, help="time units per twin")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args(argv)

    spec = _spec(args.system, args.points, args.T)
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as d:
        r1 = throughput(1, spec, Path(d))
        r2 = throughput(2, spec, Path(d))
    res = {"system": args.system, "points": args.points, "T": args.T,
           "points_per_s_1_worker": r1, "points_per_s_2_workers": r2, "ratio_2_over_1": r2 / r1,
           "target_ratio": 1.8}
    try:
        from linkage.sweep.batch import bench_batch
    except ImportError as exc:  # the twin is not there yet
        res["batch"] = f"unavailable: {exc}"
    else:
        res["batch"] = bench_batch(args.twins, args.twin_T)
    res["cores"] = os.cpu_count()
    res["load_average"] = [load0, os.getloadavg()[0]]
    if args.json:
        print(json.dumps(res))
        return 0
    print(f"{res['cores']} cores; 1-minute load average {load0:.1f} before, "
          f"{res['load_average'][1]:.1f} after" + ("  (busy machine: the ratios understate)"
                                                   if max(res["load_average"]) > 1.5 else ""))
    print(f"sweep throughput, {args.system}, {args.points} points of T = {args.T:g}:")
    print(f"  1 worker : {r1:7.3f} points/s")
    print(f"  2 workers: {r2:7.3f} points/s   ratio {r2 / r1:.2f}x (target >= 1.8x on 2 cores)")
    b = res["batch"]
    if isinstance(b, str):
        print(f"twin batch vs one-by-one: {b}")
    else:
        print(f"twin, {b['twins']} twins of T = {b['T']:g} ({b['steps']} MuJoCo steps each):")
        print(f"  one by one (1 thread) : {b['one_by_one_s']:7.3f} s")
        print(f"  mujoco.batch ({b['nthread']} thr.) : {b['batch_s']:7.3f} s   "
              f"speed-up {b['speedup']:.2f}x   max |difference| {b['max_abs_diff']:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
