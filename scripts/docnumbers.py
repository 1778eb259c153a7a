"""The measured numbers of the README and the docs, written from the results files in ``docs/results/``.

Every block of Markdown between ``<!-- numbers:NAME -->`` and ``<!-- /numbers:NAME -->`` is the
output of the generator ``NAME`` below, which reads only files in ``docs/results/``. Usage::

    .venv/bin/python scripts/docnumbers.py --from-report report   # take the numbers of a report run
    .venv/bin/python scripts/docnumbers.py --write                # rewrite every block
    .venv/bin/python scripts/docnumbers.py --check                # exit 1 if a block is stale

``tests/test_docnumbers.py`` runs the check, so a table that disagrees with its results fails.
Formatting stored numbers is deterministic, so the check compares text; the numbers themselves were
computed once, by the run that wrote the results file.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"
#: The files whose blocks are generated.
DOCUMENTS = ("README.md", "docs/report.md", "docs/robustness.md", "docs/electronic.md",
             "docs/compare.md", "docs/benchmarks.md", "docs/massive.md", "docs/systems.md",
             "docs/twin.md", "docs/analysis.md", "models/triple_linkage/README.md")
BLOCK = re.compile(r"(<!-- numbers:(?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /numbers:(?P=name) -->)",
                   re.S)
#: The report's results that the docs quote (``results.json`` -> ``docs/results/report_quick.json``).
REPORT_KEYS = ("lyap_stated", "fig05", "fig07", "fig09", "fig12", "fig13", "fig14", "fig24", "floquet")


def load(name: str) -> dict:
    """The results file ``docs/results/NAME.json``; ``FileNotFoundError`` naming how to make it."""
    path = RESULTS / f"{name}.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path.relative_to(ROOT)} is missing: run the command that writes it "
                                f"(see the docstring of scripts/docnumbers.py)")
    return json.loads(path.read_text())


def pm(x: float, err: float, digits: int | None = None) -> str:
    """``x ± err`` rounded to the error's first two significant digits (or ``digits`` decimals)."""
    if not math.isfinite(err) or err <= 0:
        raise ValueError(f"a measured number needs a positive finite error bar, got {x} ± {err}")
    if digits is None or err < 0.5 * 10.0 ** -digits:
        if digits is not None and abs(x) < 10.0 ** -digits:  # zero at this precision: say how small
            return f"{x:.1e} ± {err:.1e}".replace("-", "−")
        if digits is not None:  # the error is far below the digits shown: give its size
            return f"{x:.{digits}f} ± {err:.0e}".replace("-", "−")
        digits = max(0, 1 - math.floor(math.log10(err)))
    return f"{x:.{digits}f} ± {err:.{digits}f}".replace("-", "−")


def _num(x: float, digits: int) -> str:
    return f"{x:.{digits}f}".replace("-", "−")


def _angles(rep: dict, groups: tuple[str, ...]) -> list[tuple[str, dict]]:
    out = []
    for g in groups:
        for label, v in rep["numbers"][g].items():
            if isinstance(v, dict) and "phi_q001_deg" in v and "twin" not in label.lower():
                out.append((label, v))
    return out


def _range(rows: list[tuple[str, dict]], key: str = "phi_q001") -> str:
    lo = min(rows, key=lambda r: r[1][f"{key}_deg"])[1]
    hi = max(rows, key=lambda r: r[1][f"{key}_deg"])[1]
    return f"{pm(lo[f'{key}_deg'], lo[f'{key}_err_deg'], 1)}° to {pm(hi[f'{key}_deg'], hi[f'{key}_err_deg'], 1)}°"


def report_findings() -> str:
    """The README's table "What the report finds", from the quick report."""
    rep = load("report_quick")
    n = rep["numbers"]
    geo, en = n["lyap_stated"]["geodesic"], n["lyap_stated"]["energy_law"]
    twin = n["lyap_stated"].get("twin_geodesic")
    exps = ", ".join(pm(x, e, 3) for x, e in zip(en["exponents"], en["stderr"], strict=True))
    f07h, f07t = n["fig07"]["hinge"], n["fig07"]["twin"]
    i_h, i_t = f07h["mu"].index(0.06), f07t["mu"].index(0.06)
    hyp = _angles(rep, ("fig05", "fig09"))
    low = [r for r in _angles(rep, ("fig14", "fig24")) if r[1]["verdict"] == "reaches zero"]
    rows = [
        "| | paper | measured |",
        "|---|---|---|",
        f"| κ = λ1/√W, geodesic flow (8) at W = {geo['W']:g} | 0.70 | {pm(geo['kappa'], geo['kappa_err'], 3)} "
        f"(T = {geo['T']:g})" + (f"; the twin: {pm(twin['kappa'], twin['kappa_err'], 3)} (T = {twin['T']:g})"
                                 if twin else "") + " |",
        f"| exponents of (16) at μ = {en['mu']:g}, ν = 1.5 | κ√W, 0, −κ√W, −2μ = "
        + ", ".join(_num(x, 2) for x in en["stated"]) + f" | {exps} |",
        f"| end of chaos of the potential model (21) | μ ≈ 0.54 | μ_c = {n['floquet']['mu_c']:.6f} from the "
        f"Floquet exponents of the uniform rotation (closed form 4μ² + μ/ν = 3/2: "
        f"{n['floquet']['mu_c_closed_form']:.6f}); λ1 of Fig. 13 falls below {n['fig13']['transition_threshold']:g} "
        f"at μ = {n['fig13']['transition_mu']:g} (grid step {_step(rep['resolution']['lyap_mu_potential']):g}) |",
        f"| twin beside (19): ⟨W⟩ at μ = 0.06 | — | {pm(f07t['W_mean'][i_t], f07t['W_mean_err'][i_t], 4)} "
        f"(hinge model {pm(f07h['W_mean'][i_h], f07h['W_mean_err'][i_h], 4)}) |",
        f"| angle histograms of the hinge models (16), (19) | away from zero | 0.1 % quantile of φ from "
        f"{_range(hyp)} ({len(hyp)} cases) |",
        f"| potential (21) at μ = 0.39, circuits at μ = 0.4544 | reach zero | 0.1 % quantile of φ from "
        f"{_range(low)} ({len(low)} cases) |",
    ]
    return "\n".join(rows) + "\n"


def _step(values: list[float]) -> float:
    return round(values[1] - values[0], 12)


def report_time() -> str:
    """The quick report's wall time and machine."""
    rep = load("report_quick")
    mins = rep["wall_s"] / 60.0
    hits = rep.get("cache", {}).get("hits", 0)
    cold = "with an empty result cache" if hits == 0 else f"with {hits} results read from an earlier run's cache"
    la = rep.get("load_avg")
    where = (f"load average {la[0]:.1f} at its end" if la else
             "beside the test suite on the same cores; the load was not recorded")
    return (f"The quick report of this table took {mins:.1f} min of wall time {cold} on "
            f"{rep['cpu_count']} cores ({where}; {rep['started'][:10]}, mujoco "
            f"{rep['versions'].get('mujoco', '?')}).\n")


def report_angles() -> str:
    """The docs/report.md table of every angle histogram's quantiles, with block-bootstrap errors."""
    rep = load("report_quick")
    rows = ["| case | n | min φ | 0.1 % quantile | 1 % quantile | median | reading |",
            "|---|---|---|---|---|---|---|"]
    for g in ("fig05", "fig09", "fig14", "fig24"):
        for label, v in rep["numbers"][g].items():
            if not (isinstance(v, dict) and "phi_q001_deg" in v):
                continue
            q01 = (pm(v["phi_q01_deg"], v["phi_q01_err_deg"], 2) + "°") if "phi_q01_deg" in v else "—"
            rows.append(f"| {g[:3].title()}. {int(g[3:])}: {label} | {v['n']} | {v['phi_min_deg']:.2f}° | "
                        f"{pm(v['phi_q001_deg'], v['phi_q001_err_deg'], 2)}° | {q01} | "
                        f"{v['phi_median_deg']:.1f}° | {v['verdict']} |")
    return "\n".join(rows) + "\n"


def bench_peers() -> str:
    """The README's peer table: the Markdown that ``bench/bench_peers.py`` wrote beside its JSON."""
    path = RESULTS / "bench_peers.md"
    if not path.is_file():
        raise FileNotFoundError("docs/results/bench_peers.md is missing: run bench/bench_peers.py")
    return path.read_text()


def robustness() -> str:
    """The robustness study's block (README, docs/robustness.md): :func:`linkage.robustness.results.block`."""
    sys.path.insert(0, str(ROOT))
    from linkage.robustness.results import BEGIN, END, block, check

    data = load("robustness")
    check(data)
    return block(data).removeprefix(BEGIN + "\n").removesuffix(END) + "\n"


def robustness_devices() -> str:
    """docs/robustness.md's table of every one-at-a-time device: :func:`linkage.robustness.results.devices_block`."""
    sys.path.insert(0, str(ROOT))
    from linkage.robustness.results import devices_block

    return devices_block(load("robustness"))


def robustness_findings() -> str:
    """docs/robustness.md's findings of the one-at-a-time sweep: :func:`linkage.robustness.results.findings`."""
    sys.path.insert(0, str(ROOT))
    from linkage.robustness.results import findings

    return findings(load("robustness"))


def _pct(x: float) -> str:
    v = 100.0 * x
    return f"{v:.0f}" if v >= 20 or v == 0 or v == 100 else f"{v:.2g}"


def electronic_montecarlo() -> str:
    """docs/electronic.md's Monte Carlo table: each configuration's fates with 95 % Wilson intervals."""
    data = load("electronic_montecarlo")
    fates = ("chaotic, near the surface", "chaotic, off the surface", "regular", "decays")
    rows = ["| configuration | μ_k: 5 / 50 / 95 % | ν_k: 5 / 95 % | " + " | ".join(
        f.replace("off the surface", "off it") for f in fates) + " |", "|---" * (3 + len(fates)) + "|"]
    for cfg in data["configs"].values():
        sm = cfg["summary"]
        mq, nq = sm["mu_quantiles"], sm["nu_quantiles"]
        mu = (f"{mq[1]:.3g} (all)" if abs(mq[2] - mq[0]) < 1e-9 else
              " / ".join(_num(v, 2) for v in mq))
        cells = []
        for f in fates:
            k, lo, hi = sm["counts"][f], *sm["wilson95"][f]
            cells.append(f"{k}/{sm['n']}: {_pct(k / sm['n'])} % [{_pct(lo)}, {_pct(hi)}]")
        rows.append(f"| {cfg['label']} | {mu} | {nq[0]:.2f} / {nq[2]:.2f} | " + " | ".join(cells) + " |")
    failed = sum(c["summary"]["counts"].get("failed", 0) for c in data["configs"].values())
    return "\n".join(rows) + f"\n\n(seed {data['seed']}, {data['n']} circuits per configuration, T = " \
        f"{data['T']:g} τ each; {failed} runs failed.)\n"


def electronic_answer() -> str:
    """docs/electronic.md's answer: the fraction of circuits chaotic near the surface per configuration, with intervals."""
    data = load("electronic_montecarlo")
    near = "chaotic, near the surface"

    def frac(key: str) -> str:
        sm = data["configs"][key]["summary"]
        k, n, (lo, hi) = sm["counts"][near], sm["n"], sm["wilson95"][near]
        return (f"{k} of {n} [{_pct(lo)} %, {_pct(hi)} %]" if k in (0, n)
                else f"{_pct(k / n)} % [{_pct(lo)} %, {_pct(hi)} %]")

    cfg = data["configs"]
    nq = cfg["all_trim"]["summary"]["nu_quantiles"]
    return (f"**The answer.** The attractor is rough against mismatch but not against the size of μ: with "
            f"±1 % resistors and capacitors {frac('rc1')} of the circuits stay chaotic near the Schwarz "
            f"surface, with ±5 % parts {frac('rc5')}, with nominal parts over 20–35 °C {frac('temp')} "
            f"({data['n']} circuits each, 95 % Wilson intervals). Trimming each subsystem's R1, R4, R7 so "
            f"that every μ_k is (30)'s μ restores it: {frac('rc5_trim')} with ±5 % parts, and "
            f"{frac('all_trim')} with ±5 % parts, spread diodes and 20–35 °C when the trim follows the "
            f"temperature (a compensated g), although ν_k then ranges over {nq[0]:.2f}–{nq[2]:.2f} "
            f"(5–95 %).\n")


def bench_endtoend() -> str:
    """The end-to-end times of ``bench/bench_endtoend.py --record docs/results/bench_endtoend.json``, one line per case."""
    data = load("bench_endtoend")
    m = data["machine"]
    lines = [f"End to end (`bench/bench_endtoend.py`, cold caches, {data.get('date', 'date not recorded')}; "
             f"{m['cpu']}, {m['cores']} cores, {m['memory_GB']:g} GB, Python {m['python']}, MuJoCo "
             f"{m['mujoco']}):", ""]
    for r in data["results"]:
        cmd = r["command"].replace("linkage.cli.main", "linkage").replace(" --quiet --json", "")
        when = f"{r['date']}, " if r.get("date") and r.get("date") != data.get("date") else ""
        lines.append(f"- `{cmd}`: {r['wall_s'] / 60:.1f} min wall, {r['cpu_s'] / 60:.1f} min CPU, peak resident "
                     f"memory {r['peak_rss_MB']:.0f} MB, exit status {r['exit_status']} ({when}load average "
                     f"{r['load_before'][0]:.1f} before, {r['load_after'][0]:.1f} after).")
    return "\n".join(lines) + "\n"


def bench_twin() -> str:
    """docs/twin.md's idle-machine twin Lyapunov benchmark: the output of bench_twin_lyapunov.py, verbatim."""
    path = RESULTS / "bench_twin_lyapunov.txt"
    if not path.is_file():
        raise FileNotFoundError("docs/results/bench_twin_lyapunov.txt is missing: run "
                                "`bench/bench_twin_lyapunov.py --T 5 --repeats 5 > docs/results/bench_twin_lyapunov.txt`")
    return "```text\n" + path.read_text().strip("\n") + "\n```\n"


#: Every generator, by block name.
GENERATORS: dict[str, Callable[[], str]] = {
    "report-findings": report_findings,
    "report-time": report_time,
    "report-angles": report_angles,
    "bench-peers": bench_peers,
    "robustness": robustness,
    "robustness-devices": robustness_devices,
    "robustness-findings": robustness_findings,
    "electronic-montecarlo": electronic_montecarlo,
    "electronic-answer": electronic_answer,
    "bench-twin": bench_twin,
    "bench-endtoend": bench_endtoend,
}


def _plugin_generators() -> None:
    """Add the generators of each ``scripts/docnumbers_*.py``: its ``GENERATORS``, functions of the results folder.

    Each plugin function takes the results folder (``RESULTS``, read when the block is rendered, so
    a test can point it elsewhere) and returns the block's Markdown.
    """
    import importlib.util

    for path in sorted(Path(__file__).resolve().parent.glob("docnumbers_*.py")):
        spec = importlib.util.spec_from_file_location(path.stem, path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        for name, fn in mod.GENERATORS.items():
            if name in GENERATORS:
                raise KeyError(f"{path.name}: numbers block {name!r} is already generated elsewhere")
            GENERATORS[name] = (lambda f: lambda: f(RESULTS))(fn)


_plugin_generators()


def render(text: str) -> tuple[str, list[str]]:
    """``text`` with every block regenerated, and the names of the blocks that changed."""
    changed: list[str] = []

    def sub(m: re.Match) -> str:
        name = m["name"]
        if name not in GENERATORS:
            raise KeyError(f"unknown numbers block {name!r}: add a generator to scripts/docnumbers.py "
                           f"(known: {', '.join(GENERATORS)})")
        body = GENERATORS[name]()
        if body != m["body"]:
            changed.append(name)
        return m.group(1) + body + m.group(4)

    return BLOCK.sub(sub, text), changed


def blocks_used() -> dict[str, list[str]]:
    """For each generator, the documents that carry its block."""
    used: dict[str, list[str]] = {k: [] for k in GENERATORS}
    for doc in DOCUMENTS:
        path = ROOT / doc
        if path.is_file():
            for m in BLOCK.finditer(path.read_text()):
                used.setdefault(m["name"], []).append(doc)
    return used


def from_report(folder: Path) -> Path:
    """Copy the quoted numbers of a report run (``folder/results.json``) to ``docs/results/``."""
    res = json.loads((folder / "results.json").read_text())
    if not res.get("complete"):
        raise SystemExit(f"{folder}/results.json is from an incomplete run: rerun the report")
    out = {k: res.get(k) for k in ("format", "resolution", "started", "wall_s", "cpu_count", "load_avg",
                                   "versions", "cache")}
    out["numbers"] = {k: res["numbers"][k] for k in REPORT_KEYS if k in res["numbers"]}
    name = f"report_{res['resolution']['name']}"
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / f"{name}.json"
    path.write_text(json.dumps(out, indent=1, ensure_ascii=False) + "\n")
    return path


def main(argv: list[str] | None = None) -> int:
    """The command line (see the module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", action="store_true", help="rewrite every generated block")
    g.add_argument("--check", action="store_true", help="exit 1 if a block differs from its results")
    g.add_argument("--from-report", type=Path, metavar="DIR", help="copy a report's numbers, then write")
    a = ap.parse_args(argv)
    if a.from_report:
        print(f"wrote {from_report(a.from_report).relative_to(ROOT)}")
    stale = []
    for doc in DOCUMENTS:
        path = ROOT / doc
        if not path.is_file():
            continue
        text, changed = render(path.read_text())
        if changed:
            stale.append(f"{doc}: {', '.join(changed)}")
            if not a.check:
                path.write_text(text)
    if a.check and stale:
        print("stale generated numbers (run scripts/docnumbers.py --write):\n  " + "\n  ".join(stale))
        return 1
    print("\n".join(f"rewrote {s}" for s in stale) if stale and not a.check else "all blocks up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
