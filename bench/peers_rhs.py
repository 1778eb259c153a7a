"""The peers of ``bench/bench_peers.py``: their right-hand sides, the accuracy search and the results file.

The numpy field and Jacobian of each case for scipy, the symengine form for jitcode (with the
helpers jitcode differentiates through), the check of a peer's RHS against the project's kernels,
the choice of the coarsest setting that meets an accuracy class, and the writing of the measured
rows (JSON), their markdown table and the README's block.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np

#: Finer grid values that must meet the class too (so a lucky cancellation is not picked).
CONFIRM = 2


def peer_field_jac(name: str, mu: float, nu: float):
    """Numpy field (6,) and analytic Jacobian (6, 6) of case ``name`` as a function of x (6,)."""
    eye3 = np.eye(3)

    def potential(x):
        th, w = x[:3], x[3:]
        s, c = np.sin(th), np.cos(th)
        G = c.sum()
        f = np.concatenate([w, (mu - nu * w * w) * w + G * s])
        J = np.zeros((6, 6))
        J[:3, 3:] = eye3
        J[3:, :3] = -np.outer(s, s) + np.diag(G * c)
        J[3:, 3:] = np.diag(mu - 3.0 * nu * w * w)
        return f, J

    def hinge(x):
        # theta_ddot_i = M_i - Lambda sin theta_i,  Lambda = sum_j (w_j^2 cos_j + M_j sin_j) / sum_j sin_j^2
        th, w = x[:3], x[3:]
        s, c = np.sin(th), np.cos(th)
        M = (mu - nu * w * w) * w
        d = mu - 3.0 * nu * w * w          # dM_i/dw_i
        S = s @ s
        lam = (w * w @ c + M @ s) / S
        f = np.concatenate([w, M - lam * s])
        dlt = (-w * w * s + M * c - 2.0 * lam * s * c) / S   # dLambda/dtheta
        dlw = (2.0 * w * c + d * s) / S                      # dLambda/dw
        J = np.zeros((6, 6))
        J[:3, 3:] = eye3
        J[3:, :3] = -np.outer(s, dlt) - np.diag(lam * c)
        J[3:, 3:] = np.diag(d) - np.outer(s, dlw)
        return f, J

    return {"potential": potential, "hinge": hinge}[name]


def peer_rhs(name: str, mu: float, nu: float):
    """(state RHS f(t, x), variational RHS f(t, y)) for solve_ivp.

    y = (x, V.ravel()) with the tangent vectors the columns of V (6, 6); dV/dt = J(x) V.
    """
    fj = peer_field_jac(name, mu, nu)

    def state(t, x):
        return fj(x)[0]

    def variational(t, y):
        f, J = fj(y[:6])
        return np.concatenate([f, (J @ y[6:].reshape(6, 6)).ravel()])

    return state, variational


def jit_layout(f_var):
    """``f_var`` (V's columns the vectors) on jitcode's layout: tangent vector i at y[6 + 6i: 12 + 6i]."""

    def f(yv):
        x, V = yv[:6], yv[6:].reshape(6, 6).T
        out = f_var(0.0, np.concatenate([x, V.ravel()]))
        return np.concatenate([out[:6], out[6:].reshape(6, 6).T.ravel()])

    return f


def symbolic_field(name: str, mu: float, nu: float):
    """(f_sym, helpers) of case ``name`` for jitcode: the same equations in symengine.

    Helpers (computed once per evaluation by jitcode): the sines and cosines, and G (potential) or
    the multiplier Lambda (hinge); jitcode_lyap differentiates through them by the chain rule.
    """
    import symengine as se
    from jitcode import y

    th = [y(i) for i in range(3)]
    w = [y(3 + i) for i in range(3)]
    s = [se.Symbol(f"sin_theta{i}") for i in range(3)]
    c = [se.Symbol(f"cos_theta{i}") for i in range(3)]
    helpers = [(s[i], se.sin(th[i])) for i in range(3)] + [(c[i], se.cos(th[i])) for i in range(3)]
    M = [(mu - nu * w[i] ** 2) * w[i] for i in range(3)]
    if name == "potential":
        G = se.Symbol("G")
        helpers.append((G, c[0] + c[1] + c[2]))
        f = w + [M[i] + G * s[i] for i in range(3)]
    else:
        lam = se.Symbol("Lambda")
        helpers.append((lam, sum(w[j] ** 2 * c[j] + M[j] * s[j] for j in range(3))
                        / sum(s[j] ** 2 for j in range(3))))
        f = w + [M[i] - lam * s[i] for i in range(3)]
    return f, helpers


def make_jitcode_lyap(name: str, mu: float, nu: float):
    """An uncompiled jitcode_lyap of case ``name`` with all 6 exponents.

    Symbolic simplification off: it needs sympy, takes 15 s for the potential model and more than 10
    minutes for the hinge model's multiplier, and made the potential model's code no faster (measured).
    """
    from jitcode import jitcode_lyap

    f, helpers = symbolic_field(name, mu, nu)
    return jitcode_lyap(f, helpers=helpers, n=6, n_lyap=6, simplify=False, verbose=False)


def have_sympy() -> bool:
    """True if sympy (jitcode's common-subexpression elimination) is importable."""
    try:
        import sympy  # noqa: F401
    except ImportError:
        return False
    return True


def compile_jitcode(ode, cse: bool) -> None:
    """Generate jitcode's C code (common-subexpression elimination if ``cse``: it needs sympy) and compile it."""
    ode.generate_f_C(simplify=False, do_cse=cse)
    ode.compile_C()


def random_states(rng: np.random.Generator, m: int, *, min_S: float = 1.0) -> np.ndarray:
    """M random states (angles uniform, velocities N(0, 0.5^2)) with sum sin^2 theta >= min_S."""
    out = []
    while len(out) < m:
        th = rng.uniform(0.0, 2.0 * math.pi, 3)
        if np.sum(np.sin(th) ** 2) >= min_S:
            out.append(np.concatenate([th, rng.normal(0.0, 0.5, 3)]))
    return np.array(out)


def rhs_mismatch(system, f_of_y, states: np.ndarray, rng: np.random.Generator) -> float:
    """Largest |peer RHS - project| relative to max(1, |value|) over states: field and J @ V (V random 6x6).

    ``f_of_y(y)`` is the peer's RHS on y = (x, tangent vectors in jitcode's layout: vector i at
    y[6 + 6 i: 12 + 6 i]).
    """
    worst = 0.0
    for x in states:
        V = rng.normal(size=(6, 6))
        got = np.asarray(f_of_y(np.concatenate([x, V.T.ravel()])), dtype=float)
        want = np.concatenate([system.vector_field(x), (system.jacobian(x) @ V).T.ravel()])
        worst = max(worst, float(np.max(np.abs(got - want) / np.maximum(1.0, np.abs(want)))))
    return worst


def angle_error(x: np.ndarray, xr: np.ndarray) -> float:
    """Max |x - xr| with the angles compared modulo 2 pi (the project wraps angles beyond 4 pi)."""
    d = x - xr
    d[:3] = (d[:3] + math.pi) % (2.0 * math.pi) - math.pi
    return float(np.max(np.abs(d)))


def qr_pos(V):
    """Numpy QR with diag(R) >= 0: (Q, |diag R|)."""
    Q, R = np.linalg.qr(V)
    sg = np.where(np.diag(R) < 0, -1.0, 1.0)
    return Q * sg, np.abs(np.diag(R))


def choose(grid, err_of, targets):
    """The coarsest grid value meeting each accuracy target.

    {target: (setting, err at T=10) or None}: the coarsest grid value that, with the next CONFIRM
    finer ones, has error <= target. Scans coarse to fine and stops once the tightest target is settled.
    Returns also the errors seen, [(setting, err)].
    """
    seen = []
    out = {}
    for g in grid:
        try:
            e = err_of(g)
        except Exception:  # a too coarse setting may blow up or fail: counts as not meeting any class
            e = math.inf
        seen.append((g, e))
        for tgt in targets:
            if tgt in out:
                continue
            j = len(seen) - 1 - CONFIRM
            if j >= 0 and all(se <= tgt for _, se in seen[j:]):
                # the coarsest start of a run of CONFIRM + 1 values meeting tgt
                k = j
                while k > 0 and seen[k - 1][1] <= tgt:
                    k -= 1
                out[tgt] = seen[k]
        if all(t in out for t in targets):
            break
    return {t: out.get(t) for t in targets}, seen



#: The README block (the generator ``bench-peers`` of scripts/docnumbers.py checks it against the .md).
README_BEGIN = "<!-- numbers:bench-peers -->"
README_END = "<!-- /numbers:bench-peers -->"


def results_table(summary, classes) -> list[str]:
    """Markdown rows: per system and class, the fastest project path against the best jitcode and scipy."""
    out = ["| system | class (state error at T = 10) | project: fastest path, setting | ms/tu | "
           "jitcode_lyap: best, setting | ms/tu | × | scipy DOP853 ms/tu | × |",
           "|---|---|---|---|---|---|---|---|---|"]
    for key, rows in summary["rows"].items():
        for cls in classes:
            proj = [(v[1], lab[len("project "):], v[0]) for (c, lab), v in rows.items()
                    if c == cls and lab.startswith("project")]
            if not proj:
                continue
            ms, path, setting = min(proj)
            jits = [(v[1], lab.split()[-1], v[0]) for (c, lab), v in rows.items()
                    if c == cls and lab.startswith("jitcode")]
            sc = rows.get((cls, "scipy solve_ivp DOP853"))
            jtxt = (f"{jits and min(jits)[1]}, {min(jits)[2]} | {min(jits)[0]:.3f} | {min(jits)[0] / ms:.2f}"
                    if jits else "— | — | —")
            stxt = f"{sc[1]:.2f} | {sc[1] / ms:.0f}" if sc else "— | —"
            out.append(f"| {key} | ≤ {cls:.0e} | {path}, {setting} | {ms:.3f} | {jtxt} | {stxt} |")
    return out


def write_results(path: Path, summary, args, have_jit, *, classes, tau, machine) -> None:
    """Write the measured rows (JSON) and the markdown table beside it; with --readme, into README.md."""
    import json

    rows = {key: [{"class": c, "method": lab, "setting": v[0], "ms_per_tu": v[1],
                   "err_T10": v[2][0], "err_T50": v[2][1]} for (c, lab), v in r.items()]
            for key, r in summary["rows"].items()}
    la = os.getloadavg()
    meta = {"machine": machine, "cpus": len(os.sched_getaffinity(0)), "load_end": la[0],
            "T": args.T, "T_scipy": args.T_scipy, "tau": tau, "repeat": args.repeat,
            "jitcode": have_jit, "jitcode_compile_s": summary["compile"],
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps({"meta": meta, "rows": rows}, indent=1, default=float) + "\n")
    tmp.replace(path)
    table = results_table(summary, classes)
    caption = (f"Measured by `bench/bench_peers.py` on {meta['machine']} ({meta['cpus']} usable CPUs, load "
               f"{la[0]:.1f} at the end), {meta['date']}: T = {args.T:g}, QR every {tau:g} time units, "
               f"best of {args.repeat}; × = peer time / project time.")
    md = path.with_suffix(".md")
    md.write_text(caption + "\n\n" + "\n".join(table) + "\n")
    print(f"results: {path} and {md}")
    if args.readme:
        readme = Path(__file__).resolve().parents[1] / "README.md"
        text = readme.read_text()
        if README_BEGIN not in text or README_END not in text:
            print(f"README.md has no bench_peers block ({README_BEGIN!r} ... {README_END!r}); not changed")
            return
        head, rest = text.split(README_BEGIN, 1)
        _old, tail = rest.split(README_END, 1)
        readme.write_text(head + README_BEGIN + "\n" + caption + "\n\n" + "\n".join(table) + "\n"
                          + README_END + tail)
        print("README.md: the bench_peers table is updated")


