"""End-to-end times of the project's long jobs from a cold cache, with the machine, CPU time and peak memory.

Run: .venv/bin/python bench/bench_endtoend.py CASE [CASE ...] [--record FILE.json] [--warm-numba]

Cases (each runs as a child process of this script, in a fresh temporary folder, so nothing of an
earlier run is reused; numba's compiled kernels are cold too unless ``--warm-numba``):

* ``report-full``: ``linkage report --full`` (est. 30 min to hours on 2 cores; for the lead);
* ``report-quick``: ``linkage report`` (the quick report, a few minutes);
* ``compare-paper-full``: ``linkage compare --paper --full`` (the study of docs/compare.md);
* ``compare-paper``: ``linkage compare --paper`` (its quick mode, minutes: shows this script works);
* ``compare-paper-full-w2``, ``compare-paper-w2``: the same with ``--workers 2`` (the four
  parameter sets in two processes; peak RSS is then the largest process's, not their sum);
* ``angles-1e5``: ``linkage angles`` of the potential model (21), mu = 0.39, nu = 1.5, over
  T = 1e5 (the issue's peak-memory question for a long angle run; ``--angles-T`` changes T).

Printed per case: wall time, CPU time of the child and the descendants it waited for (user +
system; on 2 cores up to 2x the wall), peak resident memory (``ru_maxrss`` of ``os.wait4``: the
largest single process of the tree; the workers of a Dask cluster, which ``--full`` starts, are
separate processes, so their sum can be larger), exit status, and the machine: CPU model, cores,
memory, load average before and after (1 and 5 min), Python, MuJoCo and numba versions. Goals
(issue 14): the full report <= 30 min on 2 cores (stretch 15); peak memory <= 2 GB.
Ctrl-C stops the case's whole process group and prints what was measured so far.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LINKAGE = [sys.executable, "-m", "linkage.cli.main"]
GOAL_REPORT_S = 30 * 60
GOAL_MEMORY_MB = 2048.0


def cases(angles_T: float) -> dict[str, list[str]]:
    """The command line of each case (``{out}`` is the case's fresh temporary folder)."""
    return {
        "report-full": [*LINKAGE, "report", "--out", "{out}/report", "--full", "--quiet", "--json"],
        "report-quick": [*LINKAGE, "report", "--out", "{out}/report", "--quiet", "--json"],
        "compare-paper-full": [*LINKAGE, "compare", "--paper", "--full", "--out", "{out}/compare",
                               "--quiet", "--json"],
        "compare-paper": [*LINKAGE, "compare", "--paper", "--out", "{out}/compare", "--quiet", "--json"],
        # the same with its four parameter sets in two processes (--workers 2)
        "compare-paper-full-w2": [*LINKAGE, "compare", "--paper", "--full", "--workers", "2", "--out",
                                  "{out}/compare", "--quiet", "--json"],
        "compare-paper-w2": [*LINKAGE, "compare", "--paper", "--workers", "2", "--out", "{out}/compare",
                             "--quiet", "--json"],
        "angles-1e5": [*LINKAGE, "angles", "--system", "potential", "--mu", "0.39", "--nu", "1.5",
                       "--T", f"{angles_T:g}", "--max-steps", "1e10", "--quiet", "--json"],
    }


def machine() -> dict[str, object]:
    """The machine and the versions the times belong to."""
    model = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem_gb = None
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                mem_gb = round(int(line.split()[1]) / 1024 ** 2, 1)
    except OSError:
        pass
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count()
    versions = {}
    for mod in ("mujoco", "numba", "numpy"):
        try:
            versions[mod] = __import__(mod).__version__
        except ImportError:
            versions[mod] = None
    return {"cpu": model, "cores": cores, "memory_GB": mem_gb, "python": platform.python_version(),
            "host": platform.node(), **versions}


def load() -> list[float]:
    """Load average over 1 and 5 minutes."""
    one, five, _ = os.getloadavg()
    return [round(one, 2), round(five, 2)]


def run_case(name: str, argv: list[str], warm_numba: bool, keep: bool, verbose: bool) -> dict[str, object]:
    """Run one case in a fresh temporary folder; its wall and CPU time, peak memory and exit status."""
    tmp = Path(tempfile.mkdtemp(prefix=f"bench_endtoend_{name}_"))
    env = dict(os.environ)
    if not warm_numba:
        env["NUMBA_CACHE_DIR"] = str(tmp / "numba_cache")  # compiled kernels cold as well
    cmd = [a.replace("{out}", str(tmp)) for a in argv]
    rec: dict[str, object] = {"case": name, "command": " ".join(cmd[2:]), "load_before": load(),
                              "numba_cache": "warm" if warm_numba else "cold"}
    print(f"[{name}] {' '.join(cmd[2:])}", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=None if verbose else subprocess.DEVNULL, start_new_session=True)
    status = None
    try:
        out = proc.stdout.read() if proc.stdout else b""
        _pid, status, ru = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
    except KeyboardInterrupt:
        os.killpg(proc.pid, signal.SIGTERM)  # the case's own process group (its Dask workers too)
        _pid, status, ru = os.wait4(proc.pid, 0)
        rec["interrupted"] = True
        out = b""
    wall = time.perf_counter() - t0
    rec.update(wall_s=round(wall, 1), cpu_s=round(ru.ru_utime + ru.ru_stime, 1),
               peak_rss_MB=round(ru.ru_maxrss / 1024, 1), exit_status=proc.returncode,
               load_after=load())
    try:
        summary = json.loads(out.decode() or "null")
    except ValueError:
        summary = None
    if isinstance(summary, dict):
        rec["summary_keys"] = sorted(summary)[:20]
    if keep:
        rec["folder"] = str(tmp)
    else:
        shutil.rmtree(tmp, ignore_errors=True)
    return rec


def record(path: Path, info: dict[str, object], results: list[dict[str, object]]) -> None:
    """Write ``results`` into the record ``path``, keeping the cases of an earlier record not rerun.

    Each case carries its date; the machine is the latest run's (a record of another machine is
    replaced whole, so no file mixes machines).
    """
    today = time.strftime("%Y-%m-%d", time.gmtime())
    for r in results:
        r["date"] = today
    old: list[dict[str, object]] = []
    if path.is_file():
        try:
            prev = json.loads(path.read_text())
        except ValueError:
            prev = {}
        same = {k: v for k, v in prev.get("machine", {}).items() if k != "host"} == {
            k: v for k, v in info.items() if k != "host"}
        if same:
            new = {r["case"] for r in results}
            old = [{"date": prev.get("date"), **r} for r in prev.get("results", []) if r.get("case") not in new]
    data = {"machine": info, "date": today, "results": old + results}
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    os.replace(tmp, path)


def main(argv: list[str] | None = None) -> int:
    """Run the chosen cases one after the other and print (and optionally record) their numbers."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="+", metavar="CASE",
                    help=", ".join(cases(1.0)))
    ap.add_argument("--angles-T", type=float, default=1e5, help="T of the angles case (default 1e5)")
    ap.add_argument("--warm-numba", action="store_true",
                    help="keep numba's compiled kernels (default: a cold numba cache too)")
    ap.add_argument("--keep", action="store_true", help="keep each case's folder (printed)")
    ap.add_argument("--verbose", action="store_true", help="show the child's progress on stderr")
    ap.add_argument("--record", type=Path, default=None, metavar="FILE.json",
                    help="also write the numbers to FILE.json (its folder must exist; the cases of an "
                         "earlier record of the same machine that this run does not repeat are kept)")
    args = ap.parse_args(argv)
    table = cases(args.angles_T)
    bad = [c for c in args.cases if c not in table]
    if bad:
        ap.error(f"unknown case {bad[0]!r}; choose from {', '.join(table)}")
    if not (args.angles_T > 0 and args.angles_T < 1e9):
        ap.error(f"--angles-T must be in (0, 1e9), got {args.angles_T!r}")
    if args.record is not None and not args.record.parent.resolve().is_dir():
        ap.error(f"--record: folder {args.record.parent} does not exist")
    info = machine()
    print(f"machine: {info['cpu']}, {info['cores']} cores, {info['memory_GB']} GB; python "
          f"{info['python']}, mujoco {info['mujoco']}, numba {info['numba']}")
    results = []
    for name in args.cases:
        rec = run_case(name, table[name], args.warm_numba, args.keep, args.verbose)
        results.append(rec)
        goal = ""
        if name == "report-full":
            goal = f"; goal <= {GOAL_REPORT_S / 60:.0f} min: {'met' if rec['wall_s'] <= GOAL_REPORT_S else 'NOT met'}"
        mem_ok = "met" if rec["peak_rss_MB"] <= GOAL_MEMORY_MB else "NOT met"
        print(f"{name:20s} wall {rec['wall_s'] / 60:7.2f} min   CPU {rec['cpu_s'] / 60:7.2f} min   "
              f"peak RSS {rec['peak_rss_MB']:8.1f} MB (goal <= 2 GB: {mem_ok})   exit {rec['exit_status']}"
              f"   load {rec['load_before']} -> {rec['load_after']}{goal}"
              f"{'   INTERRUPTED' if rec.get('interrupted') else ''}")
        if rec.get("interrupted"):
            break
    if args.record is not None:
        record(args.record, info, results)
    return 0 if all(r["exit_status"] == 0 for r in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
