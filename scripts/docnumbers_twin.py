"""The generated numbers of docs/twin.md (closure, tangent map, costs) and of docs/compare.md's method remarks.

A plugin of ``scripts/docnumbers.py``: each function of ``GENERATORS`` takes the results folder
(``docs/results/``) and returns the Markdown of its block. The results files and what writes them:

- ``twin_checks.json``: the parts of ``scripts/docresults_twin.py`` (``--only PART``);
- ``bench_twin_lyapunov.txt``: ``bench/bench_twin_lyapunov.py --T 5 --repeats 5`` on a quiet machine;
- ``bench_endtoend.json``: ``bench/bench_endtoend.py --record docs/results/bench_endtoend.json``.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable
from pathlib import Path

MAKE_CHECKS = ".venv/bin/python scripts/docresults_twin.py"
#: The command that writes each results file.
COMMANDS = {
    "twin_checks.json": MAKE_CHECKS,
    "bench_twin_lyapunov.txt": ".venv/bin/python bench/bench_twin_lyapunov.py --T 5 --repeats 5 "
                               "> docs/results/bench_twin_lyapunov.txt",
    "bench_endtoend.json": ".venv/bin/python bench/bench_endtoend.py angles-1e5 compare-paper-full "
                           "--record docs/results/bench_endtoend.json",
}


def _read(folder: Path, name: str) -> str:
    """The text of ``folder/NAME``; ``FileNotFoundError`` naming the command that writes it."""
    path = Path(folder) / name
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `{COMMANDS[name]}`")
    return path.read_text()


def _part(folder: Path, name: str) -> dict:
    """One part of ``twin_checks.json``; ``KeyError`` naming the command that computes it."""
    parts = json.loads(_read(folder, "twin_checks.json"))["parts"]
    if name not in parts:
        raise KeyError(f"twin_checks.json has no part {name!r}: run `{MAKE_CHECKS} --only {name}`")
    return parts[name]


def _e(x: float, digits: int = 2) -> str:
    """``x`` as ``4.3e-5`` (``digits`` significant digits, no padded exponent)."""
    m, ex = f"{x:.{digits - 1}e}".split("e")
    return f"{m}e{int(ex)}"


def _g(x: float, digits: int = 2) -> str:
    """``x`` to ``digits`` significant digits, plainly below 1e4 and above 1e-3, else as ``_e``."""
    return f"{x:.{digits}g}" if 1e-3 <= abs(x) < 1e4 else _e(x, digits)


def _pm(x: float, err: float) -> str:
    """``x ± err`` rounded to the error's first two significant digits."""
    if not math.isfinite(err) or err <= 0:
        raise ValueError(f"a measured number needs a positive finite error bar, got {x} ± {err}")
    d = max(0, 1 - math.floor(math.log10(err)))
    return f"{x:.{d}f} ± {err:.{d}f}".replace("-", "−")


def _src(p: dict) -> str:
    """``scripts/docresults_twin.py --only PART``, date, load at the start."""
    m = p["meta"]
    return (f"`{m['command']}`, {m['date'][:10]}, load {m['load_start'][0]:.1f} on {m['cpus']} cores")


def _rng(v: list[float], f=_g) -> str:
    return f"{f(v[0])}–{f(v[1])}"


# --- the soft loop closure -------------------------------------------------------------------------

def closure_attractor(folder: Path) -> str:
    """A_min, d_eff and the slowest mode's damping ratio along the attractor of law (18) at the defaults."""
    p = _part(folder, "closure")
    return (f"(Â = R d/(1 − d) = {_g(p['A_hat'][0], 3)} at rod mass 0.01, R = {_g(p['R'])}. d_eff depends on "
            f"the pose through A: along the self-rotators' attractor at the defaults ({p['n']} states, one per "
            f"{p['every']:g} time units over {p['T']:g}) A_min ranges over {_rng(p['A_min'])}, d_eff over "
            f"{_rng(p['d_eff'])} and the slowest mode's damping ratio over {_rng(p['damping_ratio'])}; "
            f"{_src(p)}.)\n")


def _r2(x: float) -> str:
    """A large ratio to two significant digits, written out (3307 -> 3300)."""
    return f"{round(x, 1 - math.floor(math.log10(x))):.0f}"


def _leak(d: float) -> float:
    return (1 - d) / d


def leak_ratio(folder: Path) -> str:
    """The expected ratio of the leak to the compliance from the d_eff range along the attractor."""
    p = _part(folder, "closure")
    lo, hi = p["d_eff"]
    nom = _leak(p["nominal_impedance"])
    return (f"The leak and the compliance should differ by the ratio of the two regularisers' (1 − d)/d: "
            f"{_e(nom, 1)} calibrated against {_g(_leak(hi))}–{_g(_leak(lo))} for MuJoCo's d_eff = "
            f"{_rng(p['d_eff'])} along the attractor, a factor {_r2(_leak(hi) / nom)}–{_r2(_leak(lo) / nom)} "
            f"(`{p['meta']['command']}`; compare.md's leak / compliance column is the measured one).\n")


# --- the tangent map ---------------------------------------------------------------------------------

def fd_study(folder: Path) -> str:
    """The forward and central errors of the tangent map, the fitted a, b, c, and the table over 5 twins."""
    p = _part(folder, "fd")
    tw = p["twins"]
    nocal = [r for lab, t in tw.items() if "calibrated" not in lab for r in t["intervals"].values()]
    cal = next(t for lab, t in tw.items() if "calibrated" in lab)["intervals"]

    def span(key, rs=nocal, f=_g):
        v = [r[key] for r in rs]
        return f"{f(min(v))}–{f(max(v))}"

    a01 = [t["intervals"]["0.1"]["a"] for lab, t in tw.items() if "calibrated" not in lab]
    a1 = [t["intervals"]["1"]["a"] for lab, t in tw.items() if "calibrated" not in lab]
    ratio = [r["forward_0.0001"] / r["forward_1e-05"] for r in nocal]
    text = [
        f"* a (half the second derivative over the first): {_g(min(a01))}–{_g(max(a01))} over 0.1 time units, "
        f"{_g(min(a1))}–{_g(max(a1))} over 1 (the forward errors at h = 1e-4 and 1e-5 are a h: they fall "
        f"{min(ratio):.2f}–{max(ratio):.2f}× per decade; at dt = 1e-4 the round-off below already shows at 1e-5); "
        f"c ≈ {span('c')}.",
        f"* b, the round-off in the engine's final state (from forward differences at h = 1e-8): **{span('b', f=_e)}, "
        "some 10²–10³ ε |x|, not ε |x|**. The stiff closure (τ = 2 dt, stiffness 1/τ²) turns position round-off "
        "into force (as in [massive.md](massive.md), \"What is left of the 1e-12\"). The textbook h ≈ √ε |x| ≈ "
        "1.5e-8 would give E ≈ b / h ≈ " + span("forward_1e-08", f=_e) + " here (measured at h = 1e-8).",
        f"* Forward: h* = √(b/a) ≈ {span('h_forward', f=_e)}, E* = 2√(ab) ≈ {span('E_forward', f=_e)}. **Default "
        f"`fd_eps` = 1e-6.** Central: h* = (b/2c)^⅓ ≈ {span('h_central', f=_e)}, E* ≈ {span('E_central', f=_e)}; "
        f"its default stays 1e-5 (E ≈ {span('central_1e-05', f=_e)}).",
        "", f"Measured ({len(tw)} twins on their attractors, intervals 0.1 and 1 time unit; {_src(p)}):", "",
        "| twin | forward, h = 1e-6 | central, h = 1e-5 |", "|---|---|---|"]
    for lab, t in tw.items():
        i = t["intervals"]
        fw = f"{_e(i['0.1']['forward_1e-06'])}, {_e(i['1']['forward_1e-06'])}"
        if "calibrated" in lab:
            fw += f" (h = 3e-6: {_e(i['0.1']['forward_3e-06'])}, {_e(i['1']['forward_3e-06'])})"
        text.append(f"| {lab} | {fw} | {_e(i['0.1']['central_1e-05'])}, {_e(i['1']['central_1e-05'])} |")
    m = p["massive"]
    text += ["", f"A stiffer closure raises b (≈ {span('b', list(cal.values()), _e)} at dt = 1e-4): pass "
             "`fd_eps=3e-6` there. Against the mechanism itself, the `massive` model's analytic tangent map "
             f"(law (18) on its attractor, the state continued by the twin, intervals 0.1 and 1): central {_e(m['central_0.1']['all'])}, "
             f"{_e(m['central_1']['all'])} (the twin–massive model difference, mostly normal to the surface; "
             f"{_e(m['central_0.1']['physical'])} and {_e(m['central_1']['physical'])} on the physical directions "
             f"at the end, what the analysis keeps), forward {_e(m['forward_0.1']['all'])}, "
             f"{_e(m['forward_1']['all'])} ({_e(m['forward_0.1']['physical'])} and {_e(m['forward_1']['physical'])} "
             "on the physical directions), all relative to max |J|. Against `exact` both agree to ~1e-5 (the rods' "
             "inertia); a test checks it."]
    return "\n".join(text) + "\n"


def large_angles(folder: Path) -> str:
    """The forward error at large joint angles, differenced from the reduced angles."""
    p = _part(folder, "fd")
    a = p["large_angles"]
    return ("Differenced from the reduced angles the error does not grow with |θ|: forward at h = "
            f"{_e(a['h'], 1)} over {a['steps']} steps errs " + ", ".join(f"{_e(v)} at |θ| ≈ {k}" for k, v in a["err"].items())
            + f" (relative to max |J|; {_src(p)}).\n")


def full_state_fd(folder: Path) -> str:
    """The 12-D twin's forward and central errors."""
    p = _part(folder, "fd")
    f = p["full_state"]
    return (f"`TwinFullSystem` keeps **central** by default: differenced along the stiff rod directions, forward "
            f"errs {_e(f['forward'])} of |J| over {f['T']:g} time units (central {_e(f['central'])}; the tests' "
            f"state, {_src(p)}), and its 8 strongly negative exponents need the accuracy; `fd_scheme=\"forward\"` "
            "is there (13 engine runs per step instead of 25).\n")


def _exps(d: dict) -> str:
    return ", ".join(f"{v:.6f}".replace("-", "−") for v in d["exponents"])


def _se(d: dict) -> str:
    return f"{min(d['stderr']):.2g}–{max(d['stderr']):.2g}"


def _diff(a: dict, b: dict) -> float:
    return max(abs(x - y) for x, y in zip(a["exponents"], b["exponents"], strict=True))


def lyapunov_fd(folder: Path) -> str:
    """Forward against central Lyapunov exponents of the tests' state, T = 10 and 100."""
    p = _part(folder, "lyapunov")
    t10, t100, ns = p["T10"], p["T100"], p["T10_no_stretches"]["forward"]
    rows = ["| T | forward | central | stderr |", "|---|---|---|---|",
            f"| 10 | {_exps(t10['forward'])} | {_exps(t10['central'])} (max diff {_e(_diff(t10['forward'], t10['central']))}) "
            f"| {_se(t10['forward'])} |",
            f"| 10, without the stretches (`MIN_STRETCH` set huge) | {_exps(ns)} (max diff to the forward run with "
            f"them {_e(_diff(ns, t10['forward']))}) | | {_se(ns)} |",
            f"| 100 | {_exps(t100['forward'])} | {_exps(t100['central'])} (max diff "
            f"{_e(_diff(t100['forward'], t100['central']))}) | {_se(t100['forward'])} |",
            f"| 100, central with QR every 10 steps (before) | | {_exps(t100['central_qr10'])} (max diff to forward "
            f"{_e(_diff(t100['forward'], t100['central_qr10']))}) | {_se(t100['central_qr10'])} |"]
    se = [math.hypot(a, b) for a, b in zip(t100["forward"]["stderr"], t100["central_qr10"]["stderr"], strict=True)]
    z = max(abs(a - b) / s for a, b, s in zip(t100["forward"]["exponents"], t100["central_qr10"]["exponents"], se,
                                               strict=True))
    d = p["stretch_map_diff"]
    return ("\n".join(rows) + f"\n\n({_src(p)}.) The tests hold the T = 10 difference below 2e-5 and (slow) the "
            f"T = 100 one, against central with QR every 10 steps, within 2 combined standard errors (here "
            f"{_e(z)} of them). One interval's forward map with and without the stretches differs by {_e(d['100'], 1)} "
            f"(100 steps) and {_e(d['1000'], 1)} (1000 steps) of |J|, the forward differences' error.\n")


def composed(folder: Path) -> str:
    """A 1.5-time-unit map in one call against the same map composed of two calls."""
    p = _part(folder, "lyapunov")
    c = p["composed"]
    return (f"Measured: {_e(c['max_abs_diff'])} over {c['T']:g} time units (|J| up to {c['max_abs_J']:.2g}; the "
            f"test holds 3e-6; {_src(p)}).\n")


def compiled_cost(folder: Path) -> str:
    """The physical basis and the lift's derivative per call: numpy against compiled."""
    p = _part(folder, "cost")

    def us(k):
        v = p[k]
        return _pm(v["mean_us"], v["se_us"])

    step = p["mj_step"]["mean_us"]
    numpy_ = (p["basis_np"]["mean_us"] + p["lift_np"]["mean_us"]) / step
    compiled = (p["basis_nb"]["mean_us"] + p["lift_nb"]["mean_us"]) / step
    return (f"CPU time per call (mean over {p['basis_np']['repeats']} batches of {p['basis_np']['calls']}–"
            f"{p['basis_nb']['calls']} calls ± their standard error; {_src(p)}): the physical basis {us('basis_np')} µs "
            f"in numpy against {us('basis_nb')} µs compiled, the lift's derivative along it {us('lift_np')} µs "
            f"against {us('lift_nb')} µs; a bare engine step of the same run {us('mj_step')} µs, so one basis and one "
            f"lift derivative per QR interval cost {numpy_:.1f} engine steps in numpy and {compiled:.2f} compiled.\n")


# --- speed -----------------------------------------------------------------------------------------

def _bench(folder: Path) -> dict:
    """The numbers of ``bench_twin_lyapunov.txt`` that the prose quotes."""
    text = _read(folder, "bench_twin_lyapunov.txt")

    def grab(pattern):
        m = re.search(pattern, text)
        if not m:
            raise ValueError(f"bench_twin_lyapunov.txt has no line matching {pattern!r}: rerun `"
                             f"{COMMANDS['bench_twin_lyapunov.txt']}`")
        return m.groups()

    bare = grab(r"bare mj_step .*?: ([\d.]+) us wall, ([\d.]+) us CPU")
    load = grab(r"before: load average ([\d.]+) \(1 min\)")
    f1 = grab(r"engine floor: batch of 5 x 100 steps, 1 thread\s+[\d.]+ us wall =\s*([\d.]+) x")
    f2 = grab(r"engine floor: batch of 5 x 100 steps, 2 threads\s+[\d.]+ us wall =\s*([\d.]+) x")
    one = grab(r"Lyapunov <= 6x bare on one core:\s+([\d.]+)x CPU")
    two = grab(r"Lyapunov <= 3.5x bare, 2 threads \(wall\):\s+([\d.]+)x")
    return {"bare_cpu": float(bare[1]), "load": float(load[0]), "floor1": float(f1[0]), "floor2": float(f2[0]),
            "one": float(one[0]), "two": float(two[0])}


def speed(folder: Path) -> str:
    """The in-engine law's cost over the bare step, and the bare engine step of the idle-machine benchmark."""
    b = _bench(folder)
    c = _part(folder, "cost")
    law = c["law_over_bare"]
    return (f"Measured here ({_src(c)}): the law's step over the bare step {_pm(law['mean'], law['se'])} (mean ± "
            f"standard error of {law['pairs']} interleaved pairs of 5000 steps; target ≤ 1.15). RK4 at dt = 1e-3: {b['bare_cpu']:.1f} µs per engine step (best of 40 × 5000 steps at load "
            f"{b['load']:.2f}, `bench/bench_twin_lyapunov.py` below; ≈ {b['bare_cpu']:.0f} s per 10⁶ steps).\n")


def idle_bench(folder: Path) -> str:
    """The idle-machine benchmark's answer to the two goals."""
    b = _bench(folder)
    met1 = "met" if b["one"] <= 6 else "not met"
    met2 = "met" if b["two"] <= 3.5 else "not met"
    return (f"**On a nearly idle machine** (load {b['load']:.2f} at the start; `{COMMANDS['bench_twin_lyapunov.txt']}`, "
            f"shown here verbatim by `scripts/docnumbers.py`): one thread {b['one']:.2f}× (goal ≤ 6×: {met1}); two "
            f"threads {b['two']:.2f}× wall (goal ≤ 3.5×: {met2}). The engine floor itself, a batch of 5 × 100 plain "
            f"steps, takes {b['floor2']:.2f}× on 2 threads against {b['floor1']:.2f}× on one: the VM's two vCPUs give "
            f"only {b['floor1'] / b['floor2']:.1f}× on pure `mj_step` work, so no schedule of the tangent map's runs "
            "can reach 3.5× here; on a machine with two real cores the floor would be ~2.5×.\n")


def endtoend(folder: Path) -> str:
    """The angle run of ``bench/bench_endtoend.py`` and the full comparison's time."""
    d = json.loads(_read(folder, "bench_endtoend.json"))
    cases = {r["case"]: r for r in d["results"]}
    missing = [c for c in ("angles-1e5", "compare-paper-full") if c not in cases]
    if missing:
        raise KeyError(f"bench_endtoend.json has no case {', '.join(missing)}: run `{COMMANDS['bench_endtoend.json']}`")
    a, c = cases["angles-1e5"], cases["compare-paper-full"]
    return (f"An angle run of (21) at μ = 0.39 over T = 10⁵ (500 000 angles, dt = 0.02, checkpoint 1024; "
            f"`{a['command'].replace('linkage.cli.main', 'linkage')}`, numba's cache {a['numba_cache']}): peak RSS "
            f"{a['peak_rss_MB']:.0f} MB (the algorithm's own storage is `memory_bytes` of its JSON, the rest the "
            f"interpreter and its libraries), {a['cpu_s']:.0f} s of CPU ({a['wall_s']:.0f} s wall); "
            f"`linkage compare --paper --full`: {c['wall_s'] / 3600:.1f} h wall, "
            f"{c['cpu_s'] / 3600:.1f} h CPU, peak RSS {c['peak_rss_MB']:.0f} MB ({d['date']}, {d['machine']['cpu']}, "
            f"{d['machine']['cores']} cores). The time of `linkage report --full` is the lead's to take "
            "(`bench/bench_endtoend.py report-full --record FILE.json`, hours on 2 cores).\n")


# --- docs/compare.md: the method's remarks and the cost ---------------------------------------------

def _wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The 95 % Wilson interval of a proportion k / n."""
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, c - h), min(1.0, c + h)


def _rate(k: int, n: int) -> str:
    lo, hi = _wilson(k, n)
    return f"{100 * k / n:.2g} % [{100 * lo:.2g}, {100 * hi:.2g}]"


def compare_method(folder: Path) -> str:
    """The level of the z-test against Welch's with 10 segments, and of the naive KS test against the block test."""
    p = _part(folder, "compare_method")
    w, k = p["welch"], p["ks"]
    n = w["runs"]
    return (f"Measured for the remarks above ({_src(p)}; rejection rates of a true equality with 95 % Wilson "
            f"intervals): with {w['segments']} segments per estimate (equal means, spreads 1 and 3, {n} pairs) a "
            f"z-test rejects at 5 % in {_rate(w['z_5'], n)} of the pairs and at the Holm threshold 0.05/11 in "
            f"{_rate(w['z_holm'], n)} ({w['z_holm'] / max(1, w['t_holm']):.1f}× Welch's t, {_rate(w['t_holm'], n)}; "
            f"Welch at 5 %: {_rate(w['t_5'], n)}); on pairs of AR(1) series of one process ({k['n']} samples, "
            f"φ = {k['phi']:g}, {k['trials']} trials) the naive KS test rejects at 5 % in "
            f"{_rate(k['naive'], k['trials'])}, the block-permutation test ({k['n_perm']} relabellings) in "
            f"{_rate(k['block'], k['trials'])}." + _angle_errors(p.get("angle_errors")) + "\n")


def _angle_errors(a: dict | None) -> str:
    """The batch-means errors of the mean angle against the scatter of independent repeats."""
    if a is None:
        return ""
    rel = 1 / math.sqrt(2 * (a["repeats"] - 1))      # the relative standard error of a standard deviation
    r10, rb = a["err_10_batches"] / a["scatter"], a["err_blocked"] / a["scatter"]
    return (f" The mean angle φ of the {a['model']} model (law (18), μ = {a['mu']:g}, {a['T']:g} time units; "
            f"{a['repeats']} independent repeats): 10 batches give an error of {_pm(r10, r10 * rel)} times the repeats' "
            f"scatter, the blocked error {_pm(rb, rb * rel)} times (medians over the repeats; ± the scatter's own "
            f"relative error 1/√(2·{a['repeats'] - 1})).")


def compare_cost(folder: Path) -> str:
    """The wall time of the full comparison, from the end-to-end benchmark."""
    d = json.loads(_read(folder, "bench_endtoend.json"))
    c = next((r for r in d["results"] if r["case"] == "compare-paper-full"), None)
    if c is None:
        raise KeyError(f"bench_endtoend.json has no case compare-paper-full: run `{COMMANDS['bench_endtoend.json']}`")
    return (f"The convergence part has 7 studies, 36 twin runs of 10 time units plus their references; the full "
            f"study (`linkage compare --paper --full --out out/compare-full`) took {c['wall_s'] / 3600:.1f} h of wall "
            f"time and {c['cpu_s'] / 3600:.1f} h of CPU with a cold cache (`bench/bench_endtoend.py`, {d['date']}, "
            f"{d['machine']['cores']} cores, load {c['load_before'][0]:.1f} before), twin runs dominating; `--quick` "
            "(one parameter set, shorter runs, twin at r = 0.1 and 0.05, a 5-point softness sweep and 2 calibrated "
            "points) takes minutes.\n")


#: The blocks of docs/twin.md and docs/compare.md, by name; each function takes the results folder.
GENERATORS: dict[str, Callable[[Path], str]] = {
    "twin-closure-attractor": closure_attractor, "twin-leak-ratio": leak_ratio, "twin-fd-study": fd_study,
    "twin-large-angles": large_angles, "twin-full-fd": full_state_fd, "twin-lyapunov-fd": lyapunov_fd,
    "twin-compiled-cost": compiled_cost, "twin-composed": composed, "twin-speed": speed, "twin-idle-bench": idle_bench,
    "twin-endtoend": endtoend, "compare-method": compare_method, "compare-cost": compare_cost,
}
