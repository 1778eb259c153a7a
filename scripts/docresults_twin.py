"""The results file behind the measured numbers of docs/twin.md (and the method remarks of docs/compare.md).

Usage (each part is minutes of one core at most; run them beside other jobs under ``nice``)::

    .venv/bin/python scripts/docresults_twin.py                  # every part
    .venv/bin/python scripts/docresults_twin.py --only closure   # one part (comma-separated for several)

The parts (:data:`PARTS`) go into ``docs/results/twin_checks.json``, each with its date, wall
time, load, machine and library versions (the metadata of ``scripts/docresults_massive.py``); a
part run again replaces only its own entry. ``scripts/docnumbers_twin.py`` (and, for the part
``compare_method``, ``scripts/docnumbers_compare.py``) formats them.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"
CHECKS = RESULTS / "twin_checks.json"
sys.path.insert(0, str(ROOT))
DT = 1e-3


def _tests_state(twin=None):
    """The state of ``tests/linkage/twin/test_twin_tangent.py`` (law (18), 30 times the initial speed).

    Advanced 20 steps by ``twin`` (default a new one), so that this twin continues it from its engine state.
    """
    from linkage.twin import make_twin

    tw = make_twin(torque="self", mu=0.06, nu=1.5) if twin is None else twin
    x0 = tw.initial_state(3)
    return tw.advance(tw.project(np.concatenate([x0[:3], 30 * x0[3:]])), 0.0, DT, 20)


# --- the closure modes along the attractor -------------------------------------------------------

def part_closure() -> dict:
    """A_min, the slowest mode's impedance d_eff and damping ratio along the self-rotators' attractor (defaults)."""
    from linkage.twin import closure_modes, make_twin, study

    tw = make_twin(torque="self", mu=0.06, nu=1.5)
    x = tw.advance(tw.project(study.attractor_state()), 0.0, DT, 10_000)
    X = tw.trajectory(x, 0.0, DT, 400, 500)                  # 200 time units, a state every 0.5
    a_min, d_eff, zeta, a_hat = [], [], [], []
    for row in X:
        m = closure_modes(tw, row)
        s = m.summary()
        a_min.append(float(m.inverse_inertia[0]))
        d_eff.append(float(m.impedance[0]))
        zeta.append(s["slowest_damping_ratio"])
        d = s["nominal_impedance"]
        a_hat.append(float(m.regularizer[0]) * d / (1 - d))   # R = (1 - d)/d * A_hat
    from linkage import geometry

    rng = np.random.default_rng(0)                        # |sum cos theta| on F = 0: 2e4 placed points per r
    g_max = {f"{r:g}": max(abs(float(np.cos(geometry.surface_point(rng, r, 1.0)).sum())) for _ in range(20_000))
             for r in (0.1, 0.2)}
    return {"G_max": g_max, "G_points": 20_000, "T": 200.0, "every": 0.5, "n": len(X), "nominal_impedance": d,
            "A_min": [min(a_min), max(a_min)], "d_eff": [min(d_eff), max(d_eff)],
            "damping_ratio": [min(zeta), max(zeta)], "A_hat": [min(a_hat), max(a_hat)],
            "R": float(closure_modes(tw, X[0]).regularizer[0])}


# --- the finite-difference error of the tangent map -----------------------------------------------

#: The twins of the study: (label, make_twin keywords); each starts on its attractor (:func:`_attractor_twin`).
FD_TWINS = (("law (18), defaults", {"torque": "self", "mu": 0.06, "nu": 1.5}),
            ("law (15), μ = 0.12", {"torque": "energy", "mu": 0.12, "nu": 1.5}),
            ("no torque, W = 0.3", {"torque": "none", "W": 0.3}),
            ("law (18), r = 0.2", {"torque": "self", "mu": 0.06, "nu": 1.5, "r": 0.2}),
            ("law (18), calibrated, dt = 1e-4", {"torque": "self", "mu": 0.06, "nu": 1.5,
                                                  "regularizer": "calibrated", "dt": 1e-4}))


def _attractor_twin(kw: dict):
    """The twin of ``kw`` and a state on its attractor (exact's after 200 time units; no torque: initial_state(0))."""
    from linkage.reduced import make_reduced
    from linkage.twin import make_twin

    tw = make_twin(**kw)
    if kw["torque"] == "none":
        return tw, tw.initial_state(0)
    e = make_reduced("exact", **{k: kw[k] for k in ("torque", "mu", "nu", "r") if k in kw})
    return tw, tw.project(e.advance(e.initial_state(0), 0.0, 0.01, 20_000))


def _map(tw, x, n: int, scheme: str, h: float, B=None) -> np.ndarray:
    """The tangent map over n engine steps along the physical basis (6, 4) with a given scheme and h."""
    old = (tw.fd_scheme, tw.fd_eps)
    try:
        tw.fd_scheme, tw.fd_eps = scheme, h
        return tw.advance_tangent(x, 0.0, tw.timestep, n, tw.tangent_basis(x) if B is None else B)[1]
    finally:
        tw.fd_scheme, tw.fd_eps = old


def _reference(tw, x, n: int, B=None) -> np.ndarray:
    """Richardson-extrapolated central differences at h = 1e-4 and 5e-5 (the tests' reference, ~5e-9)."""
    return (4 * _map(tw, x, n, "central", 5e-5, B) - _map(tw, x, n, "central", 1e-4, B)) / 3


def part_fd() -> dict:
    """Forward and central errors against the engine's own derivative; a, b, c of E(h); 12-D; massive; large angles."""
    from linkage.reduced.massive import make_massive
    from linkage.twin import make_twin

    out: dict = {"twins": {}}
    for label, kw in FD_TWINS:
        tw, x = _attractor_twin(kw)
        rows = {}
        for T in (0.1, 1.0):
            n = round(T / tw.timestep)
            ref = _reference(tw, x, n)
            sc = np.abs(ref).max()

            def err(scheme, h, ref=ref, sc=sc, n=n, tw=tw, x=x):
                return float(np.abs(_map(tw, x, n, scheme, h) - ref).max() / sc)

            e = {f"forward_{h:g}": err("forward", h) for h in (1e-4, 1e-5, 1e-6, 3e-6, 1e-8)}
            e.update({f"central_{h:g}": err("central", h) for h in (1e-3, 1e-5)})
            a, b, c = e["forward_0.0001"] / 1e-4, e["forward_1e-08"] * 1e-8, e["central_0.001"] / 1e-6
            e.update(a=a, b=b, c=c, h_forward=math.sqrt(b / a), E_forward=2 * math.sqrt(a * b),
                     h_central=(b / (2 * c)) ** (1 / 3))
            e["E_central"] = c * e["h_central"] ** 2 + b / e["h_central"]
            rows[f"{T:g}"] = e
        out["twins"][label] = {"kw": kw, "intervals": rows}
    # against the mechanism: massive's analytic tangent map (law (18), the tests' state)
    tw, x = _attractor_twin(FD_TWINS[0][1])
    x = tw.advance(x, 0.0, DT, 20)                        # continued by tw: its closure already settled
    ms = make_massive(torque="self", mu=0.06, nu=1.5)
    B = tw.tangent_basis(x)
    vs = {}
    for T in (0.1, 1.0):
        n = round(T / DT)
        _x1, Jm = ms.advance_tangent(x, 0.0, DT, n, B)
        B1 = tw.tangent_basis(tw.advance(x, 0.0, DT, n))
        sc = np.abs(Jm).max()
        for scheme, h in (("central", 1e-5), ("forward", 1e-6)):
            D = _map(tw, x, n, scheme, h, B) - Jm
            vs[f"{scheme}_{T:g}"] = {"all": float(np.abs(D).max() / sc), "physical": float(np.abs(B1.T @ D).max() / sc)}
    out["massive"] = vs
    # the 12-D twin over 0.2 time units along the identity: forward against central
    f = make_twin(full_state=True)
    z = f.lift(tw.project(_tests_state()))
    ref = _reference(f, z, 200, np.eye(12))
    sc = np.abs(ref).max()
    out["full_state"] = {s: float(np.abs(_map(f, z, 200, s, h, np.eye(12)) - ref).max() / sc)
                         for s, h in (("central", 1e-5), ("forward", 1e-6))}
    out["full_state"]["T"] = 0.2
    # large angles: the perturbed runs start from the reduced angles, so the error does not grow
    big = {}
    for k in (10, 100, 1000):
        y = tw.project(x)
        y[:3] += 2 * np.pi * np.array([k, -k, k + 1])
        big[f"{float(np.abs(y[:3]).max()):.0f}"] = float(np.abs(_map(tw, y, 100, "forward", 1e-6) - _reference(tw, y, 100)).max()
                                                          / np.abs(_reference(tw, y, 100)).max())
    out["large_angles"] = {"steps": 100, "h": 1e-6, "err": big}
    return out


# --- Lyapunov exponents: forward against central ---------------------------------------------------

def _spectrum(x, T: float, scheme: str, ortho_every: int = 100):
    from analysis import lyapunov_spectrum
    from linkage.twin import make_twin

    tw = make_twin(torque="self", mu=0.06, nu=1.5, fd_scheme=scheme)
    r = lyapunov_spectrum(tw, tw.project(x), dt=DT, T=T, ortho_every=ortho_every, nseg=5,
                          tangent_transient=1.0, seed=0)
    return {"exponents": [float(v) for v in r.exponents], "stderr": [float(v) for v in r.stderr]}


def part_lyapunov() -> dict:
    """The tests' spectra: T = 10 forward/central with and without the stretches, T = 100, central QR every 10 steps."""
    from linkage.twin import make_twin
    from linkage.twin import system as sysmod

    x = _tests_state()
    out: dict = {"T10": {s: _spectrum(x, 10.0, s) for s in ("forward", "central")}}
    tw = make_twin(torque="self", mu=0.06, nu=1.5)
    with_ = {n: _map(tw, x, n, "forward", 1e-6) for n in (100, 1000)}
    old = sysmod.MIN_STRETCH
    try:
        sysmod.MIN_STRETCH = 10 ** 9
        out["T10_no_stretches"] = {"forward": _spectrum(x, 10.0, "forward")}
        tw2 = make_twin(torque="self", mu=0.06, nu=1.5)
        out["stretch_map_diff"] = {f"{n}": float(np.abs(_map(tw2, x, n, "forward", 1e-6) - with_[n]).max()
                                                 / np.abs(with_[n]).max()) for n in (100, 1000)}
    finally:
        sysmod.MIN_STRETCH = old
    B = tw.tangent_basis(x)                              # as test_long_calls_compose_segments
    _x2, J2 = tw.advance_tangent(x, 0.0, DT, 1500, B)
    xa, Ja = tw.advance_tangent(x, 0.0, DT, 1000, B)
    Ba = tw.tangent_basis(xa)
    _xb, Jb = tw.advance_tangent(xa, 1.0, DT, 500, Ba @ (Ba.T @ Ja))
    out["composed"] = {"T": 1.5, "max_abs_diff": float(np.abs(J2 - Jb).max()), "max_abs_J": float(np.abs(J2).max())}
    out["T100"] = {s: _spectrum(x, 100.0, s) for s in ("forward", "central")}
    out["T100"]["central_qr10"] = _spectrum(x, 100.0, "central", ortho_every=10)
    return out


# --- the compiled per-interval work -----------------------------------------------------------------

def _per_call(fn, calls: int, repeats: int = 7) -> dict:
    """CPU microseconds per call: mean and standard error over ``repeats`` batches of ``calls`` calls."""
    fn()
    v = []
    for _ in range(repeats):
        t = time.process_time()
        for _ in range(calls):
            fn()
        v.append((time.process_time() - t) / calls * 1e6)
    return {"mean_us": float(np.mean(v)), "se_us": float(np.std(v, ddof=1) / math.sqrt(repeats)),
            "calls": calls, "repeats": repeats}


def part_cost() -> dict:
    """The physical basis and the lift's derivative, numpy against compiled, and a bare engine step, per call."""
    import mujoco

    from linkage.twin import make_twin
    from linkage.twin import state as st

    x = _tests_state()
    r, R, h = 0.1, 1.0, 1e-5
    B = st.physical_basis(x, r, R)

    def lift_np():
        Qp, Vp = st.lift_arrays(x[:3] + h * B[:3].T, x[3:] + h * B[3:].T, r, R)
        Qm, Vm = st.lift_arrays(x[:3] - h * B[:3].T, x[3:] - h * B[3:].T, r, R)
        return (np.remainder(Qp - Qm + np.pi, 2 * np.pi) - np.pi) / (2 * h), (Vp - Vm) / (2 * h)

    tw = make_twin()
    d = mujoco.MjData(tw.model)
    mujoco.mj_resetDataKeyframe(tw.model, d, 0)
    bare = make_twin().model                             # the same model with the law's damper off
    bare.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_DAMPER)
    db = mujoco.MjData(bare)
    ratios = []
    for _ in range(9):                                   # interleaved pairs: law / bare, 5000 steps each
        mujoco.mj_resetDataKeyframe(tw.model, d, 0)
        mujoco.mj_resetDataKeyframe(bare, db, 0)
        t = time.process_time()
        mujoco.mj_step(bare, db, nstep=5000)
        tb = time.process_time() - t
        t = time.process_time()
        mujoco.mj_step(tw.model, d, nstep=5000)
        ratios.append((time.process_time() - t) / tb)
    law = {"mean": float(np.mean(ratios)), "se": float(np.std(ratios, ddof=1) / 3.0), "pairs": 9}
    mujoco.mj_resetDataKeyframe(tw.model, d, 0)
    return {"law_over_bare": law,"basis_np": _per_call(lambda: st.physical_basis_np(x, r, R), 2000),
            "basis_nb": _per_call(lambda: st.physical_basis_nb(x, r, R), 5000),
            "lift_np": _per_call(lift_np, 2000),
            "lift_nb": _per_call(lambda: st.lift_derivative_nb(x, B, r, h), 5000),
            "mj_step": _per_call(lambda: mujoco.mj_step(tw.model, d), 5000)}


# --- docs/compare.md: the method's remarks ------------------------------------------------------------

def _ar1(n: int, phi: float, rng) -> np.ndarray:
    from scipy.signal import lfilter

    e = rng.standard_normal(n)
    e[0] /= math.sqrt(1 - phi * phi)
    return lfilter([1.0], [1.0, -phi], e)


def part_compare_method() -> dict:
    """z-test against Welch with 10 segments; naive KS against the block-permutation test on AR(1); angle errors."""
    import scipy.stats as sps

    from linkage.compare.statistics import block_permutation_test, z_test

    rng = np.random.default_rng(11)
    n, runs, holm = 10, 20_000, 0.05 / 11
    pz, pt = [], []
    for _ in range(runs):
        a, b = rng.standard_normal(n), 3.0 * rng.standard_normal(n)   # equal means, unequal spreads
        ea, eb = a.std(ddof=1) / math.sqrt(n), b.std(ddof=1) / math.sqrt(n)
        pz.append(z_test(a.mean(), ea, b.mean(), eb)["p_value"])
        pt.append(z_test(a.mean(), ea, b.mean(), eb, n - 1, n - 1)["p_value"])
    pz, pt = np.array(pz), np.array(pt)
    out: dict = {"welch": {"segments": n, "runs": runs, "holm_threshold": holm,
                           "z_5": int(np.sum(pz < 0.05)), "t_5": int(np.sum(pt < 0.05)),
                           "z_holm": int(np.sum(pz < holm)), "t_holm": int(np.sum(pt < holm))}}
    rng = np.random.default_rng(2)
    trials, naive, block = 100, 0, 0
    for k in range(trials):
        a, b = _ar1(2000, 0.97, rng), _ar1(2000, 0.97, rng)
        naive += bool(sps.ks_2samp(a, b).pvalue < 0.05)
        block += bool(block_permutation_test(a, b, n_perm=999, seed=k)["p_value"] < 0.05)
    out["ks"] = {"trials": trials, "n": 2000, "phi": 0.97, "n_perm": 999, "naive": naive, "block": block}
    out["angle_errors"] = _angle_errors()
    return out


def _angle_errors(repeats: int = 16, T: float = 400.0) -> dict:
    """Errors of the mean angle of the hinge model (law (18), mu = 0.06): 10 batches, blocked, against repeats."""
    import analysis
    from linkage.compare.statistics import blocked_estimate
    from linkage.registry import make_system

    s = make_system("hinge", torque="self", mu=0.06, nu=1.5)
    means, e10, eb = [], [], []
    for seed in range(repeats):
        x0 = s.advance(s.initial_state(seed), 0.0, 0.02, 5000)
        phi = analysis.hyperbolicity_angles(s, x0, dt=0.02, T=T, every=10, forward_transient=40.0,
                                            backward_transient=40.0, seed=0).phi
        means.append(float(np.mean(phi)))
        e10.append(float(analysis.batch_means(phi, 10, np.mean).stderr))
        eb.append(blocked_estimate(phi)[1])
    return {"model": "hinge", "torque": "self", "mu": 0.06, "T": T, "repeats": repeats,
            "scatter": float(np.std(means, ddof=1)), "err_10_batches": float(np.median(e10)),
            "err_blocked": float(np.median(eb))}


#: Each part: its function, by the name ``--only`` takes.
PARTS: dict[str, Callable[[], dict]] = {"closure": part_closure, "fd": part_fd, "lyapunov": part_lyapunov,
                                        "cost": part_cost, "compare_method": part_compare_method}


def run_parts(names: list[str], path: Path = CHECKS) -> Path:
    """Compute the parts ``names`` and store each, with its run's metadata, in ``path`` (others kept)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("docresults_massive", Path(__file__).with_name("docresults_massive.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    unknown = sorted(set(names) - set(PARTS))
    if unknown:
        raise SystemExit(f"unknown part(s) {', '.join(unknown)}; choose from {', '.join(PARTS)}")
    for name in names:
        meta = mod._meta()
        t0 = time.perf_counter()
        result = PARTS[name]()
        meta.update(wall_s=time.perf_counter() - t0, load_end=list(os.getloadavg()),
                    command=f"scripts/docresults_twin.py --only {name}")
        data = json.loads(path.read_text()) if path.is_file() else {"format": "twin-checks", "parts": {}}
        data["parts"][name] = {"meta": meta, **result}   # read again: another run may have added a part
        path.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")
        print(f"{name}: {meta['wall_s']:.0f} s", file=sys.stderr)
    return path


def main(argv: list[str] | None = None) -> int:
    """The command line (see the module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=None, help=f"comma-separated parts: {', '.join(PARTS)} (default: all)")
    a = ap.parse_args(argv)
    names = list(PARTS) if a.only is None else [n for n in a.only.split(",") if n]
    print(f"wrote {run_parts(names).relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
