"""The results files behind the measured numbers of docs/massive.md, docs/systems.md and the model's README.

Usage (every computation is cheap, seconds to a few minutes; run them beside other jobs under
``nice``)::

    .venv/bin/python scripts/docresults_massive.py                   # every part
    .venv/bin/python scripts/docresults_massive.py --only fidelity   # one part
    .venv/bin/python scripts/docresults_massive.py --from-report DIR # the (r, m) map

The parts (:data:`PARTS`) go into ``docs/results/massive_checks.json``, each with its date, wall
time, load and library versions; a part run again replaces only its own entry. ``--from-report``
copies the section ``huntmackay`` of a report run (``linkage report --full --only huntmackay --out
DIR``) into ``docs/results/huntmackay_<resolution>.json``: the numbers the docs quote, with the run's
date, machine, load and resolution. ``scripts/docnumbers_massive.py`` formats both.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import sys
import time
from collections.abc import Callable
from importlib import metadata
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"
CHECKS = RESULTS / "massive_checks.json"
sys.path.insert(0, str(ROOT))


def _wrap(d: np.ndarray) -> np.ndarray:
    """Angle differences wrapped into [-pi, pi) in the first three columns of ``d`` (..., 6)."""
    d = np.array(d, dtype=float)
    d[..., :3] = (d[..., :3] + np.pi) % (2 * np.pi) - np.pi
    return d


def _slopes(x, y) -> list[float]:
    """The log-log slopes between consecutive points."""
    return [float(v) for v in np.diff(np.log(y)) / np.diff(np.log(x))]


# --- docs/massive.md: the reduced model's own checks ---------------------------------------------

def part_massive() -> dict:
    """The m -> 0 limit, the rods' energy share, energy conservation, the exponents' sum, derivatives."""
    import analysis
    from linkage.reduced import make_reduced
    from linkage.reduced.massive import make_massive

    out: dict = {}
    masses = (1e-12, 1e-6, 1e-5, 1e-4)
    for torque in ("self", "none"):          # as test_light_rods_tend_to_the_exact_model_linearly...
        e = make_reduced("exact", torque=torque, r=0.15)
        x = e.initial_state(4)
        X = e.trajectory(x, 0.0, 0.02, 250, 1)
        dist = [float(np.abs(_wrap(make_massive(torque=torque, rod_mass=m, r=0.15).trajectory(
            x, 0.0, 0.02, 250, 1) - X)).max()) for m in masses]
        out[f"mlimit_{torque}"] = {"rod_mass": list(masses), "dist": dist, "T": 5.0, "dt": 0.02, "r": 0.15}
    for r in (0.1, 0.2):                     # the rods' share of the energy over 200 initial states
        s = make_massive(torque="none", W=0.3, r=r)
        share, worst = [], []
        for seed in range(200):
            x = s.initial_state(seed)
            o = s.observe(x)
            share.append(float(o["W_rods"][0] / o["W"][0]))
            g = s.dynamics(x)["grad_F"]
            Q = np.linalg.qr(np.column_stack([g, np.eye(3)]))[0][:, 1:3]   # the tangent plane in theta
            worst.append(float(np.linalg.eigvalsh(Q.T @ s.dynamics(x)["M"] @ Q).max() - 1.0))
        out[f"rod_share_r{r:g}"] = {"median": float(np.median(share)), "max": max(share),
                                    "max_over_directions": max(worst), "n": 200, "rod_mass": 0.01}
    s = make_massive(torque="none", W=0.3, r=0.2)    # as test_energy_without_torque_...fourth_order
    x0 = s.initial_state(2)
    dts = [0.08, 0.04, 0.02, 0.01]
    errs = [float(np.abs(s.observe(s.trajectory(x0, 0.0, dt, 250, round(0.08 / dt)))["W"] / 0.3 - 1).max())
            for dt in dts]
    out["energy_order"] = {"dt": dts, "err": errs, "slopes": _slopes(dts, errs), "T": 20.0}
    s = make_massive(torque="none", W=0.3)
    X = s.trajectory(s.initial_state(0), 0.0, s.default_dt, 1000, 1000)
    out["energy_drift"] = {"T": 1e4, "dt": s.default_dt, "err": float(np.abs(s.observe(X)["W"] / 0.3 - 1).max())}
    s = make_massive(torque="none", W=0.3, rod_mass=0.2, r=0.2)
    lya = analysis.lyapunov_spectrum(s, dt=0.01, T=1000.0, transient=10.0)
    out["exponent_sum"] = {"T": 1000.0, "rod_mass": 0.2, "r": 0.2, "exponents": [float(v) for v in lya.exponents],
                           "sum": float(lya.exponents.sum())}
    s = make_massive(torque="self", mu=0.3, r=0.2, rod_mass=0.05)
    X = s.trajectory(s.initial_state(1), 0.0, 0.02, 2000, 50)
    out["residual_1e5"] = {"steps": 100_000, "max": float(np.max(s.observe(X)["residual"]))}
    s = make_massive(torque="self", rod_mass=0.3, r=0.2)  # as test_jacobian_is_the_derivative_of_the_field
    x = s.initial_state(1)
    x[3:6] *= 0.6 / np.linalg.norm(x[3:6])
    x = s.project(x)
    J, h, Jfd = s.jacobian(x), 1e-3, np.empty((6, 6))
    for k in range(6):
        e6 = np.zeros(6)
        e6[k] = h
        d1 = (s.vector_field(x + e6) - s.vector_field(x - e6)) / (2 * h)
        d2 = (s.vector_field(x + 2 * e6) - s.vector_field(x - 2 * e6)) / (4 * h)
        Jfd[:, k] = (4 * d1 - d2) / 3
    out["jacobian_vs_richardson"] = float(np.abs(J - Jfd).max())
    B = s.tangent_basis(x)
    _x1, V = s.advance_tangent(x, 0.0, 0.01, 200, B)
    Vfd = np.empty_like(V)
    for j in range(4):
        xp, xm = s.project(x + 1e-5 * B[:, j]), s.project(x - 1e-5 * B[:, j])
        Vfd[:, j] = (s.advance(xp, 0.0, 0.01, 200) - s.advance(xm, 0.0, 0.01, 200)) / 2e-5
    out["tangent_vs_differences"] = float(np.abs(V - Vfd).max() / np.abs(V).max())
    return out


# --- docs/massive.md: the twin against massive ---------------------------------------------------

T_FID, SAMPLE = 10.0, 0.05
SELF = {"torque": "self", "mu": 0.06, "nu": 1.5}
FID_CASES = {"energy": {"torque": "energy", "mu": 0.12, "nu": 1.5},
             "heavy": {"torque": "self", "mu": 0.06, "nu": 1.5, "r": 0.2, "rod_mass": 0.05,
                       "rod_radius": 0.02, "disk_inertia": 0.8},
             "light": {"torque": "self", "mu": 0.06, "nu": 1.5, "rod_mass": 1e-3}}


def _attractor(kw: dict) -> np.ndarray:
    """A state on the law's attractor: ``exact`` after 200 time units, projected for ``massive``."""
    from linkage.reduced import make_reduced
    from linkage.reduced.massive import make_massive

    e = make_reduced("exact", **{k: kw[k] for k in ("torque", "mu", "nu", "r") if k in kw})
    return make_massive(**kw).project(e.advance(e.initial_state(0), 0.0, 0.01, 20_000))


def _ref(name: str, kw: dict, x0: np.ndarray, dt: float = 1e-3, T: float = T_FID) -> np.ndarray:
    """``massive`` (or ``exact``) sampled every :data:`SAMPLE` over T."""
    from linkage.reduced import make_reduced
    from linkage.reduced.massive import make_massive

    s = make_massive(**kw) if name == "massive" else make_reduced("exact", **kw)
    return s.trajectory(x0, 0.0, dt, round(T / SAMPLE), round(SAMPLE / dt))


def _twin(kw: dict, x0: np.ndarray, plain: bool = False, T: float = T_FID, **engine) -> np.ndarray:
    """The twin's disk states sampled every :data:`SAMPLE` over T, lifted with the closure stretched (or plainly)."""
    from linkage.twin import make_twin, stretched_lift
    from linkage.twin import state as st

    tw = make_twin(full_state=True, **kw, **engine)
    z0 = tw.lift(x0) if plain else stretched_lift(tw, x0)
    Z = tw.trajectory(z0, 0.0, tw.timestep, round(T / SAMPLE), round(SAMPLE / tw.timestep))
    return st.disk_state(*tw.to_engine_batch(Z))


def _dist(X: np.ndarray, Xm: np.ndarray, kw: dict) -> dict:
    """Max |d theta|, the velocity difference tangent to the surface and along grad F, and the twin's max |F_dot|."""
    from linkage.reduced.massive import make_massive

    m = make_massive(**kw)
    d = _wrap(X - Xm)
    tan, nrm, fdot = [], [], []
    for x, xt, dw in zip(Xm, X, d[:, 3:], strict=True):
        g = m.dynamics(x)["grad_F"]
        n = g / np.linalg.norm(g)
        nrm.append(abs(dw @ n))
        tan.append(float(np.linalg.norm(dw - (dw @ n) * n)))
        fdot.append(abs(float(m.dynamics(xt)["grad_F"] @ xt[3:6])))
    return {"theta": float(np.abs(d[:, :3]).max()), "w_tangential": max(tan), "w_normal": float(max(nrm)),
            "F_dot_max": max(fdot)}


def part_fidelity() -> dict:
    """The twin against ``massive``: the defaults, more cases, the closure's time constant, the conservative flow."""
    from linkage.reduced.massive import make_massive

    out: dict = {}
    x0 = _attractor(SELF)
    Xm = _ref("massive", SELF, x0)
    out["reference_dt_5e-4"] = float(np.abs(_wrap(_ref("massive", SELF, x0, 5e-4) - Xm)[:, :3]).max())
    Xc = _twin(SELF, x0, regularizer="calibrated", dt=1e-4)
    out["calibrated"] = _dist(Xc, Xm, SELF)
    out["calibrated_5e-5"] = _dist(_twin(SELF, x0, regularizer="calibrated", dt=5e-5), Xm, SELF)
    out["shipped"] = _dist(_twin(SELF, x0), Xm, SELF)
    out["shipped_plain_lift"] = _dist(_twin(SELF, x0, plain=True), Xm, SELF)
    out["to_exact"] = {"calibrated": float(np.abs(_wrap(Xc - _ref("exact", SELF, x0))[:, :3]).max())}
    shift = x0.copy()
    shift[:3] += 2 * np.pi
    out["shift_2pi"] = {
        "twin": float(np.abs(_wrap(_twin(SELF, shift, regularizer="calibrated", dt=1e-4) - Xc)[:, :3]).max()),
        "massive": float(np.abs(_wrap(_ref("massive", SELF, shift) - Xm)[:, :3]).max())}
    for name, kw in FID_CASES.items():
        y0 = _attractor(kw)
        Ym = _ref("massive", kw, y0)
        out[f"case_{name}"] = {"calibrated": _dist(_twin(kw, y0, regularizer="calibrated", dt=1e-4), Ym, kw)["theta"],
                               "shipped": _dist(_twin(kw, y0), Ym, kw)["theta"]}
    Xm5 = _ref("massive", SELF, x0, 5e-4)
    tau = {}
    for dt, t in ((1e-4, 2e-4), (5e-5, 2e-4), (1e-4, 4e-4), (1e-4, 1e-3)):
        tau[f"dt={dt:g},tau={t:g}"] = _dist(_twin(SELF, x0, regularizer="calibrated", dt=dt, solref=(t, 1.0)),
                                            Xm5, SELF)["theta"]
    out["tau_fixed"] = tau
    out["tau_2dt"] = {f"{dt:g}": _dist(_twin(SELF, x0, regularizer="calibrated", dt=dt), Xm5, SELF)["theta"]
                      for dt in (5e-4, 2e-4, 1e-4, 5e-5, 2.5e-5)}
    kw = {"torque": "none"}
    y0 = make_massive(torque="none", W=0.3).initial_state(3)
    Ym = _ref("massive", kw, y0, 5e-4)
    Yc = _twin(kw, y0, regularizer="calibrated", dt=1e-4)
    half = round(5.0 / SAMPLE) + 1
    out["conservative"] = {"W": 0.3, "dt_1e-4": _dist(Yc, Ym, kw)["theta"],
                           "dt_1e-4_t5": _dist(Yc[:half], Ym[:half], kw)["theta"],
                           "dt_5e-5": _dist(_twin(kw, y0, regularizer="calibrated", dt=5e-5), Ym, kw)["theta"]}
    return out


# --- docs/systems.md ----------------------------------------------------------------------------

def part_systems() -> dict:
    """The geodesic energy drift against the step, exact -> hinge as r -> 0, DOP853 on the geodesic energy, the circuits."""
    from linkage.reduced import make_reduced

    out: dict = {}
    drift = {}
    for dt in (0.02, 0.01, 0.005):
        s = make_reduced("geodesic", W=0.3)
        n = round(1e4 / dt)
        X = s.trajectory(s.initial_state(0), 0.0, dt, 1000, n // 1000)
        drift[f"{dt:g}"] = float(np.abs(s.observe(X)["W"] / 0.3 - 1).max())
    dts = sorted(float(k) for k in drift)
    out["geodesic_drift"] = {"T": 1e4, "err": drift, "slopes": _slopes(dts, [drift[f"{d:g}"] for d in dts])}
    h = make_reduced("geodesic", W=0.3)                  # as test_exact_model_tends_to_the_hinge_model...
    x0 = h.initial_state(2)
    xh = h.advance(x0, 0.0, 0.005, 1000)
    rs = [0.02, 0.01, 0.005]
    err, shift, field = [], [], []
    for r in rs:
        e = make_reduced("exact", torque="none", W=0.3, r=r)
        xe0 = e.project(x0)
        shift.append(float(np.linalg.norm(_wrap(xe0 - x0))))
        field.append(float(np.linalg.norm(e.vector_field(xe0) - h.vector_field(x0))))
        err.append(float(np.linalg.norm(_wrap(e.advance(xe0, 0.0, 0.005, 1000) - xh))))
    out["exact_to_hinge"] = {"r": rs, "err": err, "shift": shift, "field": field, "T": 5.0,
                             "order": {k: float(np.polyfit(np.log(rs), np.log(v), 1)[0])
                                       for k, v in (("err", err), ("shift", shift), ("field", field))}}
    s = make_reduced("geodesic")
    X, stats = s.solve(s.initial_state(0), [1000.0], rtol=1e-12, atol=1e-14)
    Xr = s.trajectory(s.initial_state(0), 0.0, 0.01, 1000, 100)
    out["dop853_geodesic"] = {"T": 1000.0, "rtol": 1e-12, "accepted": int(stats["accepted"]),
                              "nfev": int(stats["nfev"]), "err": float(abs(s.observe(X)["W"][0] / 0.3 - 1)),
                              "rk4_dt": 0.01, "rk4_steps": 100_000,
                              "rk4_err": float(np.abs(s.observe(Xr)["W"] / 0.3 - 1).max())}
    p = make_reduced("potential", mu=0.07497, nu=1.73156)   # as test_averaged_circuit_at_zero_leak...
    x0 = p.advance(p.initial_state(1), 0.0, 0.02, 20_000)
    y0 = np.concatenate([x0, [np.cos(x0[:3]).sum()]])
    xp = p.advance(x0, 0.0, 0.02, 1000)
    gam = {}
    for gamma in (1e-3, 1e-4, 0.0):
        a = make_reduced("circuit-averaged", mu=0.07497, nu=1.73156, gamma=gamma)
        gam[f"{gamma:g}"] = float(np.linalg.norm(_wrap(a.advance(y0, 0.0, 0.02, 1000)[:6] - xp)))
    out["averaged_to_potential"] = {"T": 20.0, "dist": gam}
    a = make_reduced("circuit-averaged")                     # as test_circuit_tends_to_its_average...
    y0 = a.advance(a.initial_state(1), 0.0, 0.02, 20_000)
    oms, d = (20.1062, 40.2124, 80.4248), []
    for om in oms:
        c = make_reduced("circuit", Omega=om)
        dt = 0.1 / om
        n = round(10 / dt)
        d.append(float(np.linalg.norm(_wrap(c.advance(y0, 0.0, dt, n) - a.advance(y0, 0.0, dt, n)))))
    out["circuit_to_average"] = {"T": 10.0, "Omega": list(oms), "dist": d,
                                 "order": float(-np.log(d[2] / d[0]) / np.log(4))}
    ratio = {}
    for mu in (0.005, 0.01, 0.02, 0.04, 0.06):               # as test_potential_model_stays_near_the_surface
        s = make_reduced("potential", mu=mu, nu=1.5)
        x = s.advance(s.initial_state(0), 0.0, 0.02, int(30 / mu / 0.02))
        o = s.observe(s.trajectory(x, 0.0, 0.02, 1000, 50))
        ratio[f"{mu:g}"] = {"G_rms": float(np.sqrt(np.mean(o["G"] ** 2))), "W_mean": float(o["W"].mean())}
    out["potential_G_rms"] = ratio
    return out


def part_cost() -> dict:
    """CPU microseconds per RK4 step of ``massive`` and ``exact``, plain and with 4 tangent vectors: mean ± se of 5."""
    from linkage.reduced import make_reduced
    from linkage.reduced.massive import make_massive

    out: dict = {}
    for name, s in (("exact", make_reduced("exact")), ("massive", make_massive())):
        x = s.initial_state(0)
        B = s.tangent_basis(x)
        s.advance(x, 0.0, 0.02, 10)
        s.advance_tangent(x, 0.0, 0.02, 10, B)               # compiled (or loaded) before timing
        plain, tangent = [], []
        for _ in range(5):
            t = time.process_time()
            s.advance(x, 0.0, 0.02, 100_000)
            plain.append((time.process_time() - t) / 1e5 * 1e6)
            t = time.process_time()
            s.advance_tangent(x, 0.0, 0.02, 10_000, B)
            tangent.append((time.process_time() - t) / 1e4 * 1e6)
        out[name] = {"plain_us": float(np.mean(plain)), "plain_se": float(np.std(plain, ddof=1) / math.sqrt(5)),
                     "tangent_us": float(np.mean(tangent)),
                     "tangent_se": float(np.std(tangent, ddof=1) / math.sqrt(5)), "repeats": 5}
    return out


# --- models/triple_linkage/README.md ------------------------------------------------------------

def part_model() -> dict:
    """The shipped file's keyframe ``start``: the disks' kinetic energy at the start and over time units 40-80."""
    import mujoco

    import linkage

    m = mujoco.MjModel.from_xml_path(str(linkage.model_path("triple_linkage.xml")))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
    dofs = [m.jnt_dofadr[m.joint(f"theta{k}").id] for k in (1, 2, 3)]

    def w() -> float:
        return 0.5 * float(np.sum(d.qvel[dofs] ** 2))

    W0, Ws = w(), []
    for k in range(80):
        mujoco.mj_step(m, d, nstep=round(1.0 / m.opt.timestep))
        if k >= 39:
            Ws.append(w())
    from linkage.twin import make_twin, study

    tw = make_twin(torque="energy", mu=0.75, nu=1.5)      # the default's closure gap at W* = 0.25
    x = study.attractor_state()
    x = tw.project(np.concatenate([x[:3], x[3:] * math.sqrt(2 * 0.25 / (x[3:] @ x[3:]))]))
    x = tw.advance(x, 0.0, tw.timestep, 40_000)
    gap = float(tw.observe(tw.trajectory(x, 0.0, tw.timestep, 10_000, 10))["residual"].max())
    return {"W_start": W0, "W_40_80": [min(Ws), max(Ws)], "samples": "every time unit",
            "gap_energy_mu0.75": {"steps": 100_000, "W_star": 0.25, "gap_max": gap}}


#: Engine steps per variant of the defaults study here (``python -m linkage.twin study`` runs 1e6 and
#: the slow tests hold 1e6; 2e5 keeps this part to minutes of one core: the gap is bounded, not a drift).
STUDY_STEPS = 200_000


def part_study() -> dict:
    """The defaults study of ``python -m linkage.twin study --steps 200000 --jobs 1``, every variant."""
    from linkage.twin import study

    x = study.attractor_state()
    rows = [study.run_variant(lab, kw, STUDY_STEPS, x) for lab, kw in study.VARIANTS]
    for r, c in zip(rows, study.relative_cost(study.VARIANTS), strict=True):
        r["cost"] = c
    return {"rows": rows, "steps": STUDY_STEPS, "gap_target": 1e-7}


#: Each part: its function, by the name ``--only`` takes.
PARTS: dict[str, Callable[[], dict]] = {"massive": part_massive, "fidelity": part_fidelity,
                                        "systems": part_systems, "model": part_model, "study": part_study,
                                        "cost": part_cost}


def _meta() -> dict:
    """Date, machine, load and versions of a run."""
    vers = {}
    for pkg in ("numpy", "numba", "mujoco"):
        try:
            vers[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            vers[pkg] = None
    return {"date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
            "load_start": list(os.getloadavg()), "python": platform.python_version(), "versions": vers}


def run_parts(names: list[str], path: Path = CHECKS) -> Path:
    """Compute the parts ``names`` and store each, with its run's metadata, in ``path`` (others kept)."""
    unknown = sorted(set(names) - set(PARTS))
    if unknown:
        raise SystemExit(f"unknown part(s) {', '.join(unknown)}; choose from {', '.join(PARTS)}")
    for name in names:
        meta = _meta()
        t0 = time.perf_counter()
        result = PARTS[name]()
        meta.update(wall_s=time.perf_counter() - t0, load_end=list(os.getloadavg()),
                    command=f"scripts/docresults_massive.py --only {name}")
        data = json.loads(path.read_text()) if path.is_file() else {"format": "massive-checks", "parts": {}}
        data["parts"][name] = {"meta": meta, **result}   # read again: another run may have added a part
        path.write_text(json.dumps(data, indent=1) + "\n")
        print(f"{name}: {meta['wall_s']:.0f} s", file=sys.stderr)
    return path


#: The section's numbers that the docs quote (``results.json`` numbers.huntmackay_map).
MAP_KEYS = ("r", "m", "kappa", "kappa_err", "lambda_sum", "phi_min", "phi_q01", "phi_q01_err", "ok",
            "hyperbolic", "boundary_pairs", "grid", "W", "phi_separated")


def from_report(folder: Path, note: str = "", out_dir: Path = RESULTS) -> Path:
    """Copy the (r, m) map of a report run (``folder/results.json``) to ``out_dir/huntmackay_<res>.json``."""
    res = json.loads((Path(folder) / "results.json").read_text())
    if not res.get("complete"):
        raise SystemExit(f"{folder}/results.json is from an incomplete run: rerun the report")
    sec = [s for s in res["sections"] if s["key"] == "huntmackay"]
    if not sec or sec[0]["status"] != "ok":
        raise SystemExit(f"{folder}/results.json has no complete section huntmackay: run `linkage report "
                         f"--only huntmackay`")
    nums = res["numbers"]["huntmackay_map"]
    out = {k: res.get(k) for k in ("started", "cpu_count", "load_avg", "versions", "host")}
    out.update(resolution=res["resolution"]["name"], wall_s=sec[0]["wall_s"], note=note,
               numbers={k: nums[k] for k in MAP_KEYS})
    if not all(math.isfinite(v) for row in nums["kappa"] for v in row):
        raise SystemExit(f"{folder}: some points of the map failed; rerun the report")
    path = Path(out_dir) / f"huntmackay_{out['resolution']}.json"
    path.write_text(json.dumps(out, indent=1, ensure_ascii=False) + "\n")
    return path


def main(argv: list[str] | None = None) -> int:
    """The command line (see the module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=None, help=f"comma-separated parts: {', '.join(PARTS)} (default: all)")
    ap.add_argument("--from-report", type=Path, metavar="DIR", help="copy the huntmackay section of a report run")
    ap.add_argument("--note", default="", help="how the report ran (e.g. 'under nice -n 19 beside other jobs')")
    a = ap.parse_args(argv)
    if a.from_report:
        print(f"wrote {from_report(a.from_report, a.note).relative_to(ROOT)}")
        return 0
    names = list(PARTS) if a.only is None else [n for n in a.only.split(",") if n]
    print(f"wrote {run_parts(names).relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
