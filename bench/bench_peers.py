"""Lyapunov runs of the project beside jitcode's ``jitcode_lyap`` and scipy's DOP853, at equal accuracy.

  .venv/bin/python bench/bench_peers.py [--quick] [--T 2000] [--T-scipy 2000] [--repeat 3] [--tau 10]
                                       [--case potential|hinge] [--no-jitcode] [--no-cse]

Two systems, each from one initial point on its attractor (200 time units of RK4 from
``initial_state(0)``), all methods from that point with the identity frame:

* the potential model (21), self law (18), mu = 0.39, nu = 1.5 (6-D, 6 exponents);
* the self-rotators (19): the hinge model (13)/(14) with law (18), mu = 0.06, nu = 1.5. The project
  projects onto the Schwarz surface after every step and carries 4 physical tangent vectors; the
  peers integrate the multiplier form as a plain 6-D ODE and so need all 6 vectors (the spectrum
  then holds two neutral non-physical exponents besides the 4 physical ones).

Methods: the project's default path ``analysis.lyapunov_spectrum`` (QR every 10 RK4 steps, its
default) and its compiled Benettin loop ``system.tangent_qr`` (RK4); jitcode's ``jitcode_lyap``
(symbolic RHS in symengine, C code compiled by jitcode; integrators ``dop853`` and ``dopri5`` of
scipy's ``ode``; it re-orthonormalises at every ``integrate`` call); scipy's ``solve_ivp(DOP853)``
on the state plus the variational equations with the analytic Jacobian, a numpy right-hand side.
The peers and the compiled loop re-orthonormalise every ``--tau`` = 10 time units: every QR
restarts an adaptive integrator (new first step, last step cut short), which at 1 time unit costs
jitcode 1.5-6x (measured), so the long interval is the peers' favourable setting. Every peer RHS
is first checked against the project's field and Jacobian at random states (assert).

Accuracy classes: state error at T = 10 below 1e-8 and below 1e-11, measured against a DOP853
reference (scipy, rtol = atol = 1e-13, state only). For each method the coarsest RK4 step
(dt = 1/n) or loosest tolerance (rtol = atol) is chosen for which it and the next two finer grid
values meet the class (so a lucky cancellation is not picked); every run is timed at that setting
(CPU time of this process, best of ``--repeat`` interleaved rounds) and reports ms per time
unit, the exponents and the state error at T = 10 and T = 50 of the timed run itself. Ratios
are peer time over project time (above 1: the project is faster). jitcode's code generation and C
compile are timed apart (wall clock: the compiler is a child process). The machine's load
(os.getloadavg, usable CPUs) is printed at the start and at the end.

jitcode runs at its best setting found: helpers for the sines, cosines and G or Lambda, and
common-subexpression elimination (``generate_f_C(do_cse=True)``, 2-3.5x faster), which needs sympy;
without sympy the bench says so and runs jitcode without it (``--no-cse`` forces that).
"""

from __future__ import annotations

import os

if __name__ == "__main__":  # one BLAS thread (numpy's QR of 6x6 frames); not when imported by the tests
    for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_v, "1")

import argparse
import math
import platform
import shutil
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from machine import cpu_model, load_line
from peers_rhs import (  # bench/ is no package: found by the path above
    CONFIRM,
    angle_error,
    choose,
    compile_jitcode,
    have_sympy,
    jit_layout,
    make_jitcode_lyap,
    peer_field_jac,
    peer_rhs,
    qr_pos,
    random_states,
    rhs_mismatch,
    symbolic_field,
)
from peers_rhs import write_results as _write_results

__all__ = ["choose", "compile_jitcode", "have_sympy", "jit_layout", "make_jitcode_lyap", "peer_field_jac",
           "peer_rhs", "random_states", "rhs_mismatch", "symbolic_field"]

CPU = time.process_time

#: The two cases of the issue: registry name, parameters, title.
CASES = {
    "potential": ("potential", {"torque": "self", "mu": 0.39, "nu": 1.5},
                  "potential model (21), self law (18), mu = 0.39, nu = 1.5"),
    "hinge": ("hinge", {"torque": "self", "mu": 0.06, "nu": 1.5},
              "self-rotators (19): hinge (13)/(14) + law (18), mu = 0.06, nu = 1.5"),
}
TAU = 10.0                      # QR interval of the peers and of the compiled loop (time units; --tau)
T_ACC = (10.0, 50.0)            # times of the state errors
CLASSES = (1e-8, 1e-11)         # state error at T = 10
REF_RTOL = 1e-13
#: RK4 steps per time unit searched (dt = 1/n; the error changes by about 4x from one to the next).
STEPS = (1, 2, 3, 4, 5, 7, 10, 14, 20, 28, 40, 57, 80, 113, 160, 226, 320, 453, 640, 905, 1280, 1810,
         2560, 3620)
#: Fixed-step DOP853 steps per time unit searched (dt = 1/n; about 2^8 x from one to the double).
STEPS_8 = tuple(n for n in STEPS if n <= 160)
#: rtol = atol searched (half decades, the error changes by about 3x from one to the next).
RTOLS = tuple(float(f"{10 ** (-k / 2):.3g}") for k in range(4, 26))


# ------------------------------------------------------------------ runs

class Run:
    """Result of one Lyapunov run: exponents over [0, T], CPU and wall seconds, states at T_ACC."""

    def __init__(self, lam, cpu, wall, T, states, extra=""):
        self.lam, self.cpu, self.wall, self.T, self.states, self.extra = lam, cpu, wall, T, states, extra

    @property
    def ms(self):
        """CPU milliseconds per time unit."""
        return self.cpu / self.T * 1e3


def _times(T):
    """Interval ends (multiples of TAU) at which states are recorded, and the end."""
    return sorted({t for t in T_ACC if t <= T} | {T})


def run_qr(system, x0, V0, n, T, scheme="rk4"):
    """The project's compiled loop: tangent_qr with dt = 1/n (RK4 or fixed-step DOP853), QR every TAU."""
    x, V, t, logs, states = x0, V0, 0.0, np.zeros(V0.shape[1]), {}
    c0, w0 = CPU(), time.perf_counter()
    for b in _times(T):
        x, V, R, _div = system.tangent_qr(x, t, 1.0 / n, round(n * TAU), round((b - t) / TAU), V,
                                          scheme=scheme)
        logs += np.log(np.diagonal(R, axis1=1, axis2=2)).sum(axis=0)
        t = b
        states[b] = x.copy()
    return Run(logs / T, CPU() - c0, time.perf_counter() - w0, T, states)


def run_default(analysis, system, x0, n, T):
    """The project's default path: analysis.lyapunov_spectrum (QR every 10 steps), dt = 1/n."""
    c0, w0 = CPU(), time.perf_counter()
    r = analysis.lyapunov_spectrum(system, x0, dt=1.0 / n, T=T, tangent_transient=0.0)
    cpu, wall = CPU() - c0, time.perf_counter() - w0
    states = {T: r.x_final}
    for ta in T_ACC:  # the state at T_ACC of the same run: short runs of the same path
        if ta < T:
            states[ta] = analysis.lyapunov_spectrum(system, x0, dt=1.0 / n, T=ta, nseg=1,
                                                    tangent_transient=0.0).x_final
    return Run(r.exponents, cpu, wall, T, states, extra=r.stderr)


def run_jitcode(ode, integrator, rtol, x0, T):
    """jitcode_lyap with scipy's ode integrator ``integrator``, rtol = atol, QR at each integrate (TAU)."""
    from jitcode import jitcode
    from jitcode.integrator_tools import empty_integrator

    ode.integrator = empty_integrator()  # set_integrator would restore the old state in the wrong shape
    ode.set_integrator(integrator, rtol=rtol, atol=rtol)
    jitcode.set_initial_value(ode, np.concatenate([x0, np.eye(6).ravel()]), 0.0)  # frame = identity
    logs, states, rec = np.zeros(6), {}, set(_times(T))
    c0, w0 = CPU(), time.perf_counter()
    for k in range(1, round(T / TAU) + 1):
        x, lyaps, _ = ode.integrate(k * TAU)
        logs += lyaps * TAU
        if k * TAU in rec:
            states[k * TAU] = np.array(x, dtype=float)
    return Run(logs / T, CPU() - c0, time.perf_counter() - w0, T, states)


def run_scipy(rhs_var, rtol, x0, T):
    """solve_ivp(DOP853) on state + variational equations, rtol = atol, QR every TAU."""
    from scipy.integrate import solve_ivp

    y = np.concatenate([x0, np.eye(6).ravel()])
    logs, states, rec, nfev = np.zeros(6), {}, set(_times(T)), 0
    c0, w0 = CPU(), time.perf_counter()
    for k in range(round(T / TAU)):
        sol = solve_ivp(rhs_var, (k * TAU, (k + 1) * TAU), y, method="DOP853", rtol=rtol, atol=rtol)
        if sol.status != 0:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
        nfev += sol.nfev
        y = sol.y[:, -1]
        Q, d = qr_pos(y[6:].reshape(6, 6))
        logs += np.log(d)
        y = np.concatenate([y[:6], Q.ravel()])
        if (k + 1) * TAU in rec:
            states[(k + 1) * TAU] = y[:6].copy()
    return Run(logs / T, CPU() - c0, time.perf_counter() - w0, T, states, extra=f"{nfev / T:.0f} rhs/tu")


# ------------------------------------------------------------------ report helpers



def fmt_lam(lam):
    """Exponents as a short string."""
    return "[" + " ".join(f"{v:+.3f}" for v in lam) + "]"


def fmt_setting(kind, g):
    """An RK4 step or a tolerance as a short string."""
    return f"dt=1/{g}" if kind == "rk4" else f"rtol={g:.3g}"


def jitcode_available():
    """(True, '') or (False, reason)."""
    try:
        import jitcode  # noqa: F401
        import symengine  # noqa: F401
    except ImportError as exc:
        return False, (f"not installed (no module {exc.name!r}; it is the optional extra: "
                       f"pip install -e '.[bench]', and needs a C compiler)")
    cc = os.environ.get("CC") or "cc"
    if shutil.which(cc) is None and shutil.which("gcc") is None:
        return False, "no C compiler (cc/gcc) on PATH: jitcode cannot compile"
    return True, ""


# ------------------------------------------------------------------ one case

def bench_case(key, args, have_jit, analysis, make_system, summary):
    """Search, time and print one case (system) of the bench."""
    from scipy.integrate import solve_ivp

    sysname, kw, title = CASES[key]
    mu, nu = kw["mu"], kw["nu"]
    s = make_system(sysname, **kw)
    print(f"\n=== {title}")
    c0 = CPU()
    x0 = s.advance(s.initial_state(0), 0.0, 0.02, 10_000)  # onto the attractor (200 time units)
    V4 = s.tangent_basis(x0) if s.constrained else np.eye(6)
    s.tangent_qr(x0, 0.0, 0.01, 2, 1, V4)
    print(f"x0 = {np.array2string(x0, precision=6, separator=', ')} (state after 200 time units from "
          f"initial_state(0)); project kernels ready in {CPU() - c0:.1f} s CPU (numba cache or compile)")
    s6 = make_system(sysname, **kw, project_tangent=False) if s.constrained else None

    rng = np.random.default_rng(1)
    states = random_states(rng, 50)
    f_state, f_var = peer_rhs(key, mu, nu)

    e_np = rhs_mismatch(s, jit_layout(f_var), states, rng)
    print(f"RHS check at 50 random states (field and J @ V, relative to max(1, |value|)): scipy numpy RHS "
          f"{e_np:.1e}", end="")
    assert e_np < 1e-13, f"numpy peer RHS differs from the project's field: {e_np:.3g}"

    ode = None
    if have_jit:
        w0 = time.perf_counter()
        ode = make_jitcode_lyap(key, mu, nu)
        compile_jitcode(ode, args.cse)
        compile_s = time.perf_counter() - w0
        e_jit = rhs_mismatch(s, lambda yv: ode.f(0.0, yv), states, rng)
        print(f", jitcode compiled RHS {e_jit:.1e}")
        assert e_jit < 1e-12, f"jitcode's RHS differs from the project's field: {e_jit:.3g}"
        summary["compile"][key] = compile_s
        print(f"jitcode: code generation + C compile {compile_s:.1f} s wall (not in the timings below)")
    else:
        print()

    # reference
    ref = solve_ivp(f_state, (0.0, max(T_ACC)), x0, method="DOP853", rtol=REF_RTOL, atol=REF_RTOL,
                    t_eval=list(T_ACC)).y.T
    ref = {t: ref[i] for i, t in enumerate(T_ACC)}
    chk = solve_ivp(f_state, (0.0, max(T_ACC)), x0, method="DOP853", rtol=10 * REF_RTOL, atol=10 * REF_RTOL,
                    t_eval=list(T_ACC)).y.T
    own = s.solve(x0, list(T_ACC), rtol=REF_RTOL, atol=REF_RTOL)[0]
    print("reference: scipy DOP853 rtol = atol = 1e-13 (state only). Its distance to rtol 1e-12: "
          + ", ".join(f"{angle_error(chk[i], ref[t]):.0e} (T={t:g})" for i, t in enumerate(T_ACC))
          + "; to the project's DOP853 (solve, rtol 1e-13): "
          + ", ".join(f"{angle_error(own[i], ref[t]):.0e} (T={t:g})" for i, t in enumerate(T_ACC)))

    def err10(run):
        return angle_error(run.states[T_ACC[0]], ref[T_ACC[0]])

    # -------- search
    methods = [("project RK4", "rk4", STEPS, lambda g: err10(run_qr(s, x0, V4, g, T_ACC[0]))),
               ("project DOP853", "rk4", STEPS_8,
                lambda g: err10(run_qr(s, x0, V4, g, T_ACC[0], scheme="dop853")))]
    if have_jit:
        for integ in ("dop853", "dopri5"):
            methods.append((f"jitcode {integ}", "tol", RTOLS,
                            lambda g, integ=integ: err10(run_jitcode(ode, integ, g, x0, T_ACC[0]))))
    methods.append(("scipy DOP853", "tol", RTOLS, lambda g: err10(run_scipy(f_var, g, x0, T_ACC[0]))))
    print(f"\nsearch: state error at T = {T_ACC[0]:g} (Lyapunov configuration: tangent vectors, QR every "
          f"{TAU:g}); chosen: coarsest value meeting the class with the next {CONFIRM} finer ones")
    chosen = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for label, kind, grid, fn in methods:
            ch, seen = choose(grid, fn, CLASSES)
            chosen[label] = (kind, ch)
            scan = " ".join(f"{fmt_setting(kind, g).split('=')[1]}:{e:.0e}" for g, e in seen)
            picks = ", ".join(f"<= {t:.0e}: "
                              + (f"{fmt_setting(kind, c[0])} ({c[1]:.1e})" if c else "not reached")
                              for t, c in ch.items())
            print(f"  {label:<15} {picks}")
            print(f"  {'':<15} scan {scan}")

    # -------- timed runs
    T, Ts = args.T, args.T_scipy
    print(f"\ntimed Lyapunov runs: T = {T:g} (scipy T = {Ts:g}); CPU ms per time unit, best of {args.repeat} "
          f"interleaved rounds; state error of the timed run at T = 10 / 50")
    print(f"  {'class':<7} {'method':<30} {'setting':<12} {'ms/tu':>7} {'err T=10':>9} {'err T=50':>9}"
          "  exponents")
    rows = {}

    def show(cls, label, setting, run):
        e = [angle_error(run.states[t], ref[t]) if t in run.states else math.nan for t in T_ACC]
        extra = ""
        if isinstance(run.extra, np.ndarray):
            extra = " +- " + fmt_lam(run.extra).replace("+", "")
        elif run.extra:
            extra = f" ({run.extra})"
        print(f"  {cls:<7.0e} {label:<30} {setting:<12} {run.ms:>7.3f} {e[0]:>9.1e} {e[1]:>9.1e}  "
              f"{fmt_lam(run.lam)}{extra}")
        rows[(cls, label)] = (setting, run.ms, e)

    for cls in CLASSES:
        jobs = []  # (label, setting, thunk, repeats): timed in interleaved rounds, so all see the same load
        pick = chosen["project RK4"][1][cls]
        if pick is not None:
            n, st = pick[0], fmt_setting("rk4", pick[0])
            jobs.append((f"project tangent_qr (k={V4.shape[1]})", st,
                         lambda n=n: run_qr(s, x0, V4, n, T), args.repeat))
            if s6 is not None:
                jobs.append(("project tangent_qr (k=6)", st,
                             lambda n=n: run_qr(s6, x0, np.eye(6), n, T), args.repeat))
            jobs.append(("project lyapunov_spectrum", st,
                         lambda n=n: run_default(analysis, s, x0, n, T), args.repeat))
        pick = chosen["project DOP853"][1][cls]
        if pick is not None:
            n, st = pick[0], fmt_setting("rk4", pick[0])
            jobs.append((f"project tangent_qr DOP853 (k={V4.shape[1]})", st,
                         lambda n=n: run_qr(s, x0, V4, n, T, scheme="dop853"), args.repeat))
        for integ in ("dop853", "dopri5") if have_jit else ():
            pick = chosen[f"jitcode {integ}"][1][cls]
            if pick is not None:
                jobs.append((f"jitcode_lyap {integ}", fmt_setting("tol", pick[0]),
                             lambda i=integ, r=pick[0]: run_jitcode(ode, i, r, x0, T), args.repeat))
        pick = chosen["scipy DOP853"][1][cls]
        if pick is not None:
            jobs.append(("scipy solve_ivp DOP853", fmt_setting("tol", pick[0]),
                         lambda r=pick[0]: run_scipy(f_var, r, x0, Ts), args.repeat))
        best = [None] * len(jobs)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for rnd in range(max((j[3] for j in jobs), default=0)):
                for i, (_label, _setting, thunk, reps) in enumerate(jobs):
                    if rnd < reps:
                        run = thunk()
                        if best[i] is None or run.cpu < best[i].cpu:
                            best[i] = run
        for (label, setting, _thunk, _reps), run in zip(jobs, best):
            show(cls, label, setting, run)
    summary["rows"][key] = rows
    summary["constrained"][key] = s.constrained


# ------------------------------------------------------------------ main

def ratio_table(summary, have_jit):
    """The ratio table (one line per system, class and project path) and the verdicts on the goals."""
    print("\n=== ratios at equal accuracy: peer CPU ms per time unit / project's (> 1: the project is faster)")
    print(f"  {'system':<10} {'class':<6} {'project path':<30} {'ms/tu':>6} | {'best jitcode_lyap':<21} "
          f"{'ms/tu':>6} {'ratio':>7} | {'scipy':>6} {'ratio':>6}")
    best = {"jitcode": {}, "scipy": {}}       # (system, class) -> (ratio, path) of the fastest project path
    per_path = {"jitcode": {}, "scipy": {}}   # path -> [(system, class, ratio)]
    for key, rows in summary["rows"].items():
        for cls in CLASSES:
            jits = [(rows[(cls, lab)][1], lab.split()[-1] + " " + rows[(cls, lab)][0])
                    for lab in ("jitcode_lyap dop853", "jitcode_lyap dopri5") if (cls, lab) in rows]
            jb = min(jits) if jits else (math.nan, "-")
            sc = rows.get((cls, "scipy solve_ivp DOP853"), (None, math.nan))[1]
            for lab in [lab for (c, lab) in rows if c == cls and lab.startswith("project")]:
                ms = rows[(cls, lab)][1]
                path = lab[len("project "):]
                rj, rs = jb[0] / ms, sc / ms
                jtxt = f"{jb[0]:>6.3f} {rj:>6.2f}×" if math.isfinite(rj) else f"{'-':>6} {'-':>7}"
                stxt = f"{sc:>6.3f} {rs:>5.0f}×" if math.isfinite(rs) else f"{'-':>6} {'-':>6}"
                print(f"  {key:<10} {cls:<6.0e} {path:<30} {ms:>6.3f} | {jb[1]:<21} {jtxt} | {stxt}")
                for peer, r in (("jitcode", rj), ("scipy", rs)):
                    if math.isfinite(r):
                        per_path[peer].setdefault(path, []).append((key, cls, r))
                        if r > best[peer].get((key, cls), (-1.0, ""))[0]:
                            best[peer][(key, cls)] = (r, path)
    print("\n=== goals (issue 14): the project >= 5× faster than jitcode at equal accuracy in both classes, "
          ">= 100× faster than scipy")
    for peer, goal in (("jitcode", 5.0), ("scipy", 100.0)):
        if peer == "jitcode" and not have_jit:
            print("  vs jitcode: not measured (jitcode missing)")
            continue
        if not best[peer]:
            continue
        digits = 2 if peer == "jitcode" else 0
        cells = ", ".join(f"{k} {c:.0e}: ×{r:.{digits}f} ({p})" for (k, c), (r, p) in best[peer].items())
        worst = min(r for r, _ in best[peer].values())
        verdict = "goal met" if worst >= goal else f"goal not met: ×{worst:.{digits}f}"
        print(f"  vs {peer} (>= {goal:g}×), fastest project path per case: {cells}\n      -> {verdict}")
        for path, vals in per_path[peer].items():
            w = min(r for _, _, r in vals)
            print(f"      {path:<30} " + ", ".join(f"{k} {c:.0e}: ×{r:.{digits}f}" for k, c, r in vals)
                  + (" (met)" if w >= goal else f" (not met: ×{w:.{digits}f})"))


def main(argv=None) -> int:
    """Run the bench from the command line."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="short runs: T = 200, scipy T = 100, repeat 1")
    ap.add_argument("--T", type=float, default=None, help="length of the timed Lyapunov runs (default 2000)")
    ap.add_argument("--T-scipy", type=float, default=None, help="length of scipy's timed runs (default: T)")
    ap.add_argument("--repeat", type=int, default=None,
                    help="best of N interleaved rounds (default 3)")
    ap.add_argument("--no-jitcode", action="store_true", help="skip jitcode")
    ap.add_argument("--no-cse", action="store_true",
                    help="jitcode without common-subexpression elimination (default: on when sympy is there)")
    ap.add_argument("--case", choices=sorted(CASES), action="append", help="only this case (repeatable)")
    ap.add_argument("--tau", type=float, default=TAU, choices=(1.0, 2.0, 5.0, 10.0),
                    help=f"QR interval of the peers and of tangent_qr (default {TAU:g})")
    ap.add_argument("--results", default=str(Path(__file__).resolve().parents[1] / "docs" / "results"
                                             / "bench_peers.json"),
                    help="JSON of the measured rows, with a markdown table beside it (.md); '' for none")
    ap.add_argument("--readme", action="store_true", help="also write the table into README.md")
    args = ap.parse_args(argv)
    if args.results and not Path(args.results).resolve().parent.is_dir():
        ap.error(f"--results: the folder of {args.results!r} does not exist")
    globals()["TAU"] = args.tau
    args.T = args.T if args.T is not None else (200.0 if args.quick else 2000.0)
    if args.T_scipy is None:
        args.T_scipy = min(args.T, 100.0) if args.quick else args.T
    args.repeat = args.repeat if args.repeat is not None else (1 if args.quick else 3)
    for nm in ("T", "T_scipy"):
        v = getattr(args, nm)
        if not (math.isfinite(v) and v >= max(T_ACC) and float(v / TAU).is_integer()):
            ap.error(f"--{nm.replace('_', '-')} must be a multiple of --tau {TAU:g} and >= {max(T_ACC):g}, "
                     f"got {v!r}")

    wall0 = time.perf_counter()
    import numba
    import scipy

    import analysis
    from linkage.registry import make_system

    print(f"bench_peers: {platform.node()}, {cpu_model()}, Python {platform.python_version()}, numpy "
          f"{np.__version__}, scipy {scipy.__version__}, numba {numba.__version__}")
    print(load_line("start"))
    have_jit, why = (False, "skipped (--no-jitcode)") if args.no_jitcode else jitcode_available()
    args.cse = False
    if have_jit:
        import jitcode

        args.cse = not args.no_cse and have_sympy()
        cse_txt = ("on (do_cse, via sympy)" if args.cse else
                   "OFF (--no-cse)" if args.no_cse else
                   "OFF: sympy is missing, and jitcode's CSE needs it; without it jitcode runs 2-3.5x "
                   "slower (measured), so the ratios below flatter the project: pip install sympy")
        print(f"jitcode {getattr(jitcode, '__version__', '?')}: symengine RHS with helpers, tangent equations "
              f"by jitcode_lyap, C with jitcode's defaults (-O3 -ffast-math -march=native), symbolic "
              f"simplification off;\n  common-subexpression elimination {cse_txt}")
    else:
        print(f"jitcode: {why}; skipped, running the rest")
    summary = {"rows": {}, "compile": {}, "constrained": {}}
    for key in (args.case or list(CASES)):
        bench_case(key, args, have_jit, analysis, make_system, summary)
    ratio_table(summary, have_jit)
    if summary["compile"]:
        print("  jitcode compile (code generation + gcc, wall, apart): "
              + ", ".join(f"{k} {v:.1f} s" for k, v in summary["compile"].items()))
    if any(summary["constrained"].values()):
        print("  k = tangent vectors. hinge: the project projects onto the surface and carries k = 4 physical"
              " vectors (its default);\n  the peers' plain ODE needs all 6 (two neutral non-physical exponents);"
              " tangent_qr (k=6) is the project with the same 6\n  (project_tangent=False). The peers and"
              f" tangent_qr re-orthonormalise every {TAU:g} time units, lyapunov_spectrum every 10 steps.")
    print(load_line("end"))
    print(f"total wall {time.perf_counter() - wall0:.0f} s")
    if args.results:
        _write_results(Path(args.results), summary, args, have_jit, classes=CLASSES, tau=TAU,
                       machine=cpu_model())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
