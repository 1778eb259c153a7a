"""The machine a benchmark ran on: CPU model, usable CPUs, the load average line, and the atomic write of a results file."""

from __future__ import annotations

import json
import os
import platform
from pathlib import Path


def ncpus() -> int:
    """The number of CPUs this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def load_line(tag: str) -> str:
    """The machine's load average line, e.g. ``load average (start): 1.20 1.05 0.90 (1/5/15 min) on 2 usable CPUs``."""
    la = os.getloadavg()
    return f"load average ({tag}): {la[0]:.2f} {la[1]:.2f} {la[2]:.2f} (1/5/15 min) on {ncpus()} usable CPUs"


def cpu_model() -> str:
    """The CPU's model name (from /proc/cpuinfo where there is one)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def write_atomic(path: Path, data: dict) -> None:
    """Write ``data`` as JSON to ``path`` through a temporary file in the same folder (no partial file)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")
    os.replace(tmp, path)
