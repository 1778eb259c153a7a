"""The generated numbers of docs/benchmarks.md: the peers, the default path and the electronic twin.

A plugin of ``scripts/docnumbers.py``: each function of ``GENERATORS`` takes the results folder
(``docs/results/``) and returns the Markdown of its block. The results files and what writes them:

- ``bench_peers.json``: ``.venv/bin/python bench/bench_peers.py --readme``;
- ``bench_analysis.json``: ``.venv/bin/python bench/bench_analysis.py --T 1000 --runs 5 --record
  docs/results/bench_analysis.json``;
- ``bench_spice.json``: ``.venv/bin/python bench/bench_spice.py --record docs/results/bench_spice.json``.
"""

from __future__ import annotations

import json
import math
import statistics
from collections.abc import Callable
from pathlib import Path

#: The command that writes each results file.
COMMANDS = {
    "bench_peers": ".venv/bin/python bench/bench_peers.py --readme",
    "bench_analysis": ".venv/bin/python bench/bench_analysis.py --T 1000 --runs 5 "
                      "--record docs/results/bench_analysis.json",
    "bench_spice": ".venv/bin/python bench/bench_spice.py --record docs/results/bench_spice.json",
}
PEER_SYSTEMS = {"potential": "potential (21)", "hinge": "hinge (19)"}
#: Stages per step of the 8th-order Dormand-Prince method (its function evaluations).
DOP853_STAGES = 12
JITCODE_GOAL, SCIPY_GOAL = 5.0, 100.0


def _load(folder: Path, name: str) -> dict:
    """The results file ``folder/NAME.json``; ``FileNotFoundError`` naming the command that writes it."""
    path = Path(folder) / f"{name}.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `{COMMANDS[name]}`")
    return json.loads(path.read_text())


def _pm(x: float, err: float) -> str:
    """``x ± err`` rounded to the error's first two significant digits."""
    if not math.isfinite(err) or err <= 0:
        raise ValueError(f"a measured number needs a positive finite error bar, got {x} ± {err}")
    d = max(0, 1 - math.floor(math.log10(err)))
    return f"{x:+.{d}f} ± {err:.{d}f}".replace("-", "−")


def _e(x: float) -> str:
    """``x`` as ``2.6e-9`` (two significant digits, no padded exponent)."""
    m, ex = f"{x:.1e}".split("e")
    return f"{m}e{int(ex)}"


def _e3(x: float) -> str:
    """A grid value or class as ``3.16e-8`` or ``1e-11`` (three significant digits at most)."""
    m, ex = f"{x:.3g}".split("e") if "e" in f"{x:.3g}" else (f"{x:.3g}", "0")
    return f"{m}e{int(ex)}" if ex != "0" else m


def _pow10(ex: int) -> str:
    return "10" + str(ex).translate(str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹"))


def _sup(x: float) -> str:
    """``x`` as ``4.61·10⁻⁵``."""
    m, ex = f"{x:.2e}".split("e")
    return f"{m}·{_pow10(int(ex))}"


def _date(meta: dict) -> str:
    return meta["date"][:10]


# --- bench_peers.json ---------------------------------------------------------------------------

def _cases(data: dict) -> list[tuple[str, float, dict[str, dict]]]:
    """Each (system, class, {role: row}) of the peers' results; roles: default, rk4, dop853, jitcode, scipy."""
    out = []
    for system in PEER_SYSTEMS:
        rows = data["rows"].get(system)
        if not rows:
            raise KeyError(f"bench_peers.json has no rows for {system!r}")
        for cls in sorted({r["class"] for r in rows}, reverse=True):
            rs = [r for r in rows if r["class"] == cls]
            rk4 = sorted((r for r in rs if r["method"].startswith("project tangent_qr (")),
                         key=lambda r: r["method"])
            pick = {"default": [r for r in rs if r["method"] == "project lyapunov_spectrum"],
                    "rk4": rk4[:1],
                    "dop853": [r for r in rs if r["method"].startswith("project tangent_qr DOP853")],
                    "jitcode": sorted((r for r in rs if r["method"].startswith("jitcode_lyap")),
                                      key=lambda r: r["ms_per_tu"])[:1],
                    "scipy": [r for r in rs if r["method"].startswith("scipy")]}
            missing = [k for k, v in pick.items() if not v]
            if missing:
                raise KeyError(f"bench_peers.json: {system} class {cls:g} has no row for {missing}")
            case = {k: v[0] for k, v in pick.items()}
            case["fastest"] = min((r for r in rs if r["method"].startswith("project")),
                                  key=lambda r: r["ms_per_tu"])
            out.append((system, cls, case))
    return out


def _setting(row: dict) -> str:
    """A row's setting as ``dt = 1/80`` or ``rtol = 3.16e-8``."""
    key, val = row["setting"].split("=", 1)
    return f"{key} = {_e3(float(val)) if key == 'rtol' else val}"


def _steps(row: dict) -> int:
    """Steps per time unit of a fixed-step row (``dt=1/n``)."""
    return int(row["setting"].split("/", 1)[1])


def _k(row: dict) -> str:
    """`` (k = 4)`` for a row that carries fewer than 6 tangent vectors."""
    return " (k = 4)" if "(k=4)" in row["method"] else ""


def _g(x: float) -> str:
    return f"{x:.3g}"


def peers_run(folder: Path) -> str:
    """The run line of the peers' comparison."""
    m = _load(folder, "bench_peers")["meta"]
    jit = "with jitcode" if m["jitcode"] else "without jitcode"
    sci = "" if m["T_scipy"] == m["T"] else f" (scipy: {m['T_scipy']:g})"
    return (f"Run of {m['date']} (`.venv/bin/python bench/bench_peers.py --readme`, {jit}), on the "
            f"{m['cpus']}-core shared {m['machine']} machine, load average {m['load_end']:.1f} at the end "
            f"(the start's load and the library versions are not in the results "
            f"file). T = {m['T']:g} for every method{sci}, QR every {m['tau']:g} "
            f"time units, best of {m['repeat']} interleaved rounds under the same load.\n")


def peers_settings(folder: Path) -> str:
    """The settings chosen for each class, with the state error of the timed run at T = 10 (T = 50)."""
    rows = ["| system | class | project RK4 | project DOP853 (fixed step) | jitcode (best) | scipy DOP853 |",
            "|---|---|---|---|---|---|"]
    for system, cls, c in _cases(_load(folder, "bench_peers")):
        cell = [f"{_setting(c[r])}: {_e(c[r]['err_T10'])} ({_e(c[r]['err_T50'])})"
                for r in ("rk4", "dop853", "scipy")]
        jit = c["jitcode"]
        jcell = f"{jit['method'].split()[-1]}, {_setting(jit)}: {_e(jit['err_T10'])} ({_e(jit['err_T50'])})"
        rows.append(f"| {PEER_SYSTEMS[system]} | {_e3(cls)} | {cell[0]} | {cell[1]} | {jcell} | {cell[2]} |")
    return "\n".join(rows) + "\n"


def peers_cpu(folder: Path) -> str:
    """The CPU milliseconds per time unit of every method at its chosen setting."""
    rows = ["| system | class | `lyapunov_spectrum` | `tangent_qr` RK4 | `tangent_qr` DOP853 | jitcode_lyap | "
            "scipy DOP853 |", "|---|---|---|---|---|---|---|"]
    for system, cls, c in _cases(_load(folder, "bench_peers")):
        cells = [_g(c[r]["ms_per_tu"]) + _k(c[r]) for r in ("default", "rk4", "dop853", "jitcode", "scipy")]
        rows.append(f"| {PEER_SYSTEMS[system]} | {_e3(cls)} | " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def _ratio(peer: dict, project: dict) -> float:
    return peer["ms_per_tu"] / project["ms_per_tu"]


def _per_case(cases, fmt, peer: str, project: str) -> str:
    """``×a and ×b (potential, 1e-8 and 1e-11), ×c and ×d (hinge)``."""
    parts = []
    for i, system in enumerate(PEER_SYSTEMS):
        mine = [c for s, _, c in cases if s == system]
        vals = " and ".join(f"×{fmt(_ratio(c[peer], c[project]))}" for c in mine)
        classes = " and ".join(_e3(cl) for s, cl, _ in cases if s == system)
        parts.append(f"{vals} ({system}, {classes})" if i == 0 else f"{vals} ({system})")
    return ", ".join(parts)


def peers_ratios(folder: Path) -> str:
    """The ratios of the fastest project path and of the default path to the peers, and jitcode's compile times."""
    data = _load(folder, "bench_peers")
    cases = _cases(data)
    paths = {c["fastest"]["method"].removeprefix("project ").split(" (")[0] for _, _, c in cases}
    which = (f"`{paths.pop()}` in all {len(cases)} cases" if len(paths) == 1 else
             "; ".join(f"{s} {_e3(cl)}: `{c['fastest']['method']}`" for s, cl, c in cases))
    over = [_ratio(c["default"], c["rk4"]) for _, _, c in cases]
    comp = data["meta"].get("jitcode_compile_s", {})
    text = (f"Ratios of the fastest project path ({which}; peer time over project time): **against "
            f"jitcode {_per_case(cases, lambda x: f'{x:.2f}', 'jitcode', 'fastest')}; against scipy "
            + ", ".join(f"×{_ratio(c['scipy'], c['fastest']):.0f}" for _, _, c in cases)
            + f".** The default path `lyapunov_spectrum` (RK4, QR every 10 steps) takes "
            f"{min(over):.2f}-{max(over):.2f}× the time of `tangent_qr` RK4 at the same step; against "
            f"jitcode it stands at {_per_case(cases, lambda x: f'{x:.2f}', 'jitcode', 'default')}.")
    if comp:
        text += (" jitcode's code generation and C compile, timed apart from the runs: "
                 + " and ".join(f"{v:.1f} s ({k})" for k, v in comp.items()) + " wall.")
    return text + "\n"


def peers_dop853_step(folder: Path) -> str:
    """The sentence naming the potential model's fixed DOP853 steps and the ratio to quote."""
    cases = [(cl, c) for s, cl, c in _cases(_load(folder, "bench_peers")) if s == "potential"]
    (cl_lo, lo), (cl_hi, hi) = cases[0], cases[-1]
    return (f"The exception is the fixed-step DOP853 at {_setting(lo['dop853'])} (the {_e3(cl_lo)} class): its "
            f"λ3 lies several standard errors from the other methods', while at {_setting(hi['dop853'])} "
            f"(the {_e3(cl_hi)} class) it agrees. The class is measured on the first 10 time units from "
            f"one point only; somewhere on the attractor {_setting(lo['dop853'])} is too coarse for the "
            f"tangent map. So the potential model's {_e3(cl_lo)} row of the DOP853 path is the speed at a "
            f"step that meets the class there but is not accurate enough for the spectrum; its "
            f"{_e3(cl_hi)} row (×{_ratio(hi['jitcode'], hi['dop853']):.2f} against jitcode) is the one to "
            f"quote.\n")


def peers_goals(folder: Path) -> str:
    """The goals of issue 14 against jitcode and scipy, met or not, from the ratios."""
    cases = _cases(_load(folder, "bench_peers"))
    jit = [(_ratio(c["jitcode"], c["fastest"]), s, cl) for s, cl, c in cases]
    sci = [_ratio(c["scipy"], c["fastest"]) for _, _, c in cases]
    rk4 = [(s, cl) for s, cl, c in cases if _ratio(c["scipy"], c["rk4"]) >= SCIPY_GOAL]
    (w, ws, wc), (b, bs, bc) = min(jit), max(jit)
    jmet = "met" if w >= JITCODE_GOAL else "not met"
    smet = sum(r >= SCIPY_GOAL for r in sci)
    stxt = (f"met in all {len(sci)} cases" if smet == len(sci) else f"met in {smet} of {len(sci)} cases")
    rk4txt = ("in no case" if not rk4 else
              "in all cases" if len(rk4) == len(cases) else
              "only for " + " and ".join(f"the {s} model in the {_e3(cl)} class" for s, cl in rk4))
    return (f"- **≥ {JITCODE_GOAL:g}× faster than jitcode at equal accuracy in both classes: {jmet}, ×{w:.1f} at "
            f"worst** (the {ws} model's {_e3(wc)} class), best ×{b:.1f} ({bs}, {_e3(bc)}).\n"
            f"- **≥ {SCIPY_GOAL:g}× faster than scipy: {stxt}** with the fastest path "
            f"(×{min(sci):.0f}-{max(sci):.0f}). With `tangent_qr` RK4 it is met {rk4txt}.\n")


def peers_why(folder: Path) -> str:
    """The method-order and cost-per-stage bullets: steps, evaluations and µs per stage from the rows."""
    tight = [c for s, cl, c in _cases(_load(folder, "bench_peers")) if s == "potential"][-1]
    n_rk4, n_dop = _steps(tight["rk4"]), _steps(tight["dop853"])
    stages = DOP853_STAGES * n_dop
    us_stage = tight["dop853"]["ms_per_tu"] * 1e3 / stages
    need = tight["jitcode"]["ms_per_tu"] * 1e3 / JITCODE_GOAL / stages
    return (f"- **Method order.** In the tight class RK4 needs {n_rk4} steps per time unit on the potential "
            f"model ({4 * n_rk4} evaluations of the field with 6 tangent vectors); the fixed-step DOP853 "
            f"needs {n_dop} ({stages} evaluations). That takes the project from "
            f"×{_ratio(tight['jitcode'], tight['rk4']):.2f} to ×{_ratio(tight['jitcode'], tight['dop853']):.2f} "
            f"of jitcode there.\n"
            f"- **What is left is the cost of a stage.** {_g(tight['dop853']['ms_per_tu'])} ms per time unit "
            f"over {stages} stages is {us_stage:.2f} µs per stage with 6 vectors; jitcode's compiled 42-D "
            f"right-hand side in Fortran DOP853 takes {_g(tight['jitcode']['ms_per_tu'])} ms per time unit "
            f"(the results file does not count its evaluations). A ×{JITCODE_GOAL:g} needs ≤ {need:.2f} µs "
            f"per stage: the stage sums Σ_j a_sj K_j of the 42 components (about 50 nonzero coefficients "
            f"per step, 2100 multiply-adds) and the dense 3×6 Jacobian rows applied to each vector (108 "
            f"per stage) are the bulk; a structured product (the hand kernel of `bench/bench_analysis.py` "
            f"uses the rank-one form of (21)'s Jacobian) and fewer stages (a pair of lower order is not "
            f"accurate enough) are what is left. Not done here.\n")


# --- bench_analysis.json ------------------------------------------------------------------------

ANALYSIS_SYSTEMS = {"hinge-energy": "hinge (15)", "potential": "potential (21)"}


def _spread(vals: list[float], fmt: str = ".2f") -> str:
    """``median (N runs: min-max)``, or the single value."""
    if len(vals) == 1:
        return f"{vals[0]:{fmt}}"
    return f"{statistics.median(vals):{fmt}} ({len(vals)} runs: {min(vals):{fmt}}-{max(vals):{fmt}})"


def analysis_run(folder: Path) -> str:
    """The run line of the default path's bench."""
    d = _load(folder, "bench_analysis")
    m, h = d["meta"], d["hinge-energy"]
    return (f"Systems: hinge with law (15) (μ = {h['params']['mu']:g}, ν = {h['params']['nu']:g}, k = {h['k']}) "
            f"and the potential model (21) (k = {d['potential']['k']}), dt = {h['dt']:g}, T = {m['T']:g}. "
            f"Run of {m['date']} (`{COMMANDS['bench_analysis']}`, {m['wall_s']:.0f} s wall) on the "
            f"{m['cpus']}-core {m['machine']} machine, load average {m['load_start'][0]:.1f} at the start "
            f"and {m['load_end'][0]:.1f} at the end; Python {m['python']}, numpy {m['numpy']}, numba "
            f"{m['numba']}:\n")


def analysis_table(folder: Path) -> str:
    """The default path's table: overheads, the generic loop, angles, CLVs and the kernel against the goals."""
    d = _load(folder, "bench_analysis")
    goals, keys = d["meta"]["goals"], list(ANALYSIS_SYSTEMS)
    rows = ["| | " + " | ".join(ANALYSIS_SYSTEMS.values()) + " | goal |", "|---|---|---|---|"]

    def row(label, part, goal):
        vals = [d[k][part] for k in keys]
        g = (f"≤ {goals[goal]:g}: {'met' if max(vals) <= goals[goal] else 'not met'}" if goal else "")
        fmt = (lambda v: f"{v:.1f}×") if goal is None else (lambda v: f"{v:.2f}")
        rows.append(f"| {label} | " + " | ".join(fmt(v) for v in vals) + f" | {g} |")

    rows.append("| `lyapunov_spectrum`, µs per RK4 step | "
                + " | ".join(f"{d[k]['lyapunov_us']:.3f}" for k in keys) + " | |")
    row("`lyapunov_spectrum` / kernel's own cost", "overhead", "overhead")
    row(f"generic loop (the path before, timed over T = {d[keys[0]]['T_generic']:g}) / `lyapunov_spectrum`",
        "generic_over_fast", None)
    row("angles / Lyapunov run", "angles", "angles")
    row("CLVs / Lyapunov run", "clv", "clv")
    ratios = [r["ratio"] for r in d["kernel_runs"]]
    n_ok = sum(r <= goals["kernel"] for r in ratios)
    verdict = ("met" if n_ok == len(ratios) else "not met" if n_ok == 0 else f"met in {n_ok} of {len(ratios)}")
    rows.append(f"| RK4 step vs hand kernel (potential) | | {_spread(ratios)} | ≤ {goals['kernel']:g}: {verdict} |")
    return "\n".join(rows) + "\n"


def analysis_text(folder: Path) -> str:
    """The default path's kernel costs over the runs and the exponents with their error bars."""
    d = _load(folder, "bench_analysis")
    runs = d["kernel_runs"]
    ratios = ", ".join(f"{r['ratio']:.2f}" for r in runs)
    goal = d["meta"]["goals"]["kernel"]
    n_ok = sum(r["ratio"] <= goal for r in runs)
    out = (f"The kernel part ran {len(runs)} times in that run (best of {runs[0]['rounds']} rounds of "
           f"{runs[0]['nsteps']} steps each): the kernel ratio was {ratios}, within {goal:g}× in {n_ok} of "
           f"{len(runs)}; the project's step costs {_spread([r['kernel_us'] for r in runs], '.3f')} µs "
           f"against the hand kernel's {_spread([r['hand_us'] for r in runs], '.3f')} µs. ")
    ex = []
    for key, label in ANALYSIS_SYSTEMS.items():
        s = d[key]
        lam = ", ".join(_pm(x, e) for x, e in zip(s["exponents"], s["stderr"], strict=True))
        note = (f" (the last at −2μ = {_num(-2 * s['params']['mu'])})" if s["torque"] == "energy" else "")
        ex.append(f"{label} {lam}{note}; the angle criterion's λ1 forward/adjoint "
                  f"{s['lambda1_forward']:.4f}/{s['lambda1_adjoint']:.4f}")
    return out + f"Exponents of the fast path over T = {d['meta']['T']:g}: " + "; ".join(ex) + ".\n"


def _num(x: float) -> str:
    return f"{x:g}".replace("-", "−")


# --- bench_spice.json ---------------------------------------------------------------------------

def spice_run(folder: Path) -> str:
    """The run line of the electronic twin's bench."""
    m = _load(folder, "bench_spice")["meta"]
    return (f"Measured on {m['date']} (`{COMMANDS['bench_spice']}`) on the {m['cpus']}-core {m['machine']} "
            f"machine shared with other jobs (load average {m['load_start'][0]:.1f} at the start, "
            f"{m['load_end'][0]:.1f} at the end; CPU times are the meaningful ones there, wall times are "
            f"not). Each CPU time is the best of 3 runs, with the range of the 3 in the same unit:\n")


def _us(x: float) -> str:
    return f"{x * 1e6:g} µs"


def spice_tables(folder: Path) -> str:
    """The electronic twin's CPU per τ against (27), and the Monte Carlo's throughput."""
    d = _load(folder, "bench_spice")
    k = d["kernel_27"]
    rows = ["| what | CPU s per τ: best (the runs' range) | time points per τ | CPU ratio to (27) |",
            "|---|---|---|---|"]

    def cell(best, runs):
        ex = math.floor(math.log10(best))
        return f"{best / 10 ** ex:.2f}·{_pow10(ex)} ({min(runs) / 10 ** ex:.2f}-{max(runs) / 10 ** ex:.2f})"

    rows.append(f"| (27), RK4 kernel, dt = {k['dt']:g} | {cell(k['cpu'], k['cpu_runs'])} | {k['points_per_tau']} | 1 |")
    for i, r in enumerate(d["ngspice"]):
        label = f"ngspice, tmax = {_us(r['tmax'])}, reltol {_sup(r['reltol']).removeprefix('1.00·')}"
        rows.append(f"| {label}{' (default)' if i == 0 else ''} | {cell(r['cpu'], r['cpu_runs'])} | "
                    f"{r['points']:.0f} | {r['cpu'] / k['cpu']:.0f} |")
    mc = d["montecarlo"]
    pm_ = mc["per_minute"]
    rows += ["", f"| Monte Carlo, {mc['n']} circuits × {mc['T']:g} τ | circuits per minute |", "|---|---|",
             f"| 1 worker (2 ngspice processes at a time) | {pm_['1']:.1f} |",
             f"| 2 workers (4 at a time) | {pm_['2']:.1f} (× {pm_['2'] / pm_['1']:.2f}) |"]
    return "\n".join(rows) + "\n"


def spice_per_point(folder: Path) -> str:
    """The default setting's ratio to (27), per ngspice time point against per RK4 step."""
    d = _load(folder, "bench_spice")
    k, r = d["kernel_27"], d["ngspice"][0]
    return (f"At the default setting ngspice costs {r['cpu'] / k['cpu']:.0f}× the CPU of (27) per unit of τ: "
            f"{r['cpu'] / r['points'] * 1e6:.0f} µs of CPU per ngspice time point against "
            f"{k['cpu'] / k['points_per_tau'] * 1e6:.2f} µs per RK4 step. How far the ratio moves with the "
            f"load was not measured. A second worker helps only by overlapping the processes' start-up and "
            f"the Python side of each circuit: on {d['meta']['cpus']} cores the ngspice runs of one worker "
            f"already fill both.\n")


#: The blocks of docs/benchmarks.md, by name; each function takes the results folder.
GENERATORS: dict[str, Callable[[Path], str]] = {
    "bench-peers-run": peers_run,
    "bench-peers-settings": peers_settings,
    "bench-peers-cpu": peers_cpu,
    "bench-peers-ratios": peers_ratios,
    "bench-peers-dop853-step": peers_dop853_step,
    "bench-peers-goals": peers_goals,
    "bench-peers-why": peers_why,
    "bench-analysis-run": analysis_run,
    "bench-analysis-table": analysis_table,
    "bench-analysis-text": analysis_text,
    "bench-spice-run": spice_run,
    "bench-spice-tables": spice_tables,
    "bench-spice-per-point": spice_per_point,
}
