"""The comparison study of one parameter set (and of the paper's four): presets, parts, cache, results."""

from __future__ import annotations

import contextlib
import dataclasses
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from linkage.compare import convergence as conv
from linkage.compare import softness as soft
from linkage.compare import statistics as stat
from linkage.compare import trajectory as traj
from linkage.compare.cache import PartCache
from linkage.compare.common import PAPER_CASES, PAPER_NU, attractor_point, check_case, label, spec

PARTS = ("trajectory", "convergence", "statistics", "softness")


@dataclasses.dataclass(frozen=True)
class Preset:
    """Run lengths (time units) and model lists of a study preset.

    traj_T : horizon of the trajectory comparison. conv_T : horizon of the convergence studies.
    twin_r, exact_r : the r of the twin and exact models of the statistics (the hinge is always in).
    orbit_T / lyap_T / angles_T : recorded time of the orbit, Lyapunov and angle runs, twin and
    reduced models separately (``*_twin``, ``*_reduced``). transient : time before the orbit is
    recorded (from the hinge attractor point placed on the model's surface). spec_batch, nperseg :
    samples per spectrum batch and per Welch segment (sampling step 0.2). n_perm : permutations of
    the tests. taus : solref time constants of the softness sweep at dampratio 1 (critically damped
    closure); spring_taus : time constants of the second sweep at dampratio 1/tau (closure of
    natural frequency 1, weakly damped); calibrated_taus : time constants of the third sweep, at
    dampratio 1 with the calibrated regulariser (every closure mode at solimp's impedance);
    soft_* : their run lengths.
    """

    name: str
    traj_T: float
    traj_r: tuple[float, ...]
    conv_T: float
    twin_r: tuple[float, ...]
    exact_r: tuple[float, ...]
    orbit_T_twin: float
    orbit_T_reduced: float
    lyap_T_twin: float
    lyap_T_reduced: float
    angles_T_twin: float
    angles_T_reduced: float
    transient: float
    spec_batch: int
    nperseg: int
    n_perm: int
    taus: tuple[float, ...]
    spring_taus: tuple[float, ...]
    soft_orbit_T: float
    soft_lyap_T: float
    soft_angles_T: float
    calibrated_taus: tuple[float, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        """The preset as a JSON-serialisable dict."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


PRESETS = {
    # a few seconds: the command-line and pipeline tests
    "smoke": Preset("smoke", traj_T=5.0, traj_r=(0.1,), conv_T=2.0, twin_r=(0.1,), exact_r=(0.1,),
                    orbit_T_twin=24.0, orbit_T_reduced=24.0, lyap_T_twin=4.0, lyap_T_reduced=4.0,
                    angles_T_twin=4.0, angles_T_reduced=4.0, transient=2.0, spec_batch=40, nperseg=32,
                    n_perm=49, taus=(0.1, 1.0), spring_taus=(), soft_orbit_T=4.0, soft_lyap_T=4.0, soft_angles_T=2.0),
    # minutes on 2 cores
    "quick": Preset("quick", traj_T=100.0, traj_r=(0.1, 0.05), conv_T=10.0, twin_r=(0.1, 0.05),
                    exact_r=(0.1, 0.05), orbit_T_twin=300.0, orbit_T_reduced=1000.0, lyap_T_twin=120.0,
                    lyap_T_reduced=500.0, angles_T_twin=40.0, angles_T_reduced=200.0, transient=50.0,
                    spec_batch=300, nperseg=150, n_perm=499, taus=(0.01, 0.1, 1.0, 3.0), spring_taus=(10.0,),
                    soft_orbit_T=150.0, soft_lyap_T=150.0, soft_angles_T=100.0, calibrated_taus=(1.0, 3.0)),
    # the study of docs/compare.md (about 20 minutes of one core per parameter set)
    "full": Preset("full", traj_T=300.0, traj_r=(0.2, 0.1, 0.05), conv_T=10.0, twin_r=(0.2, 0.1, 0.05),
                   exact_r=(0.2, 0.1, 0.05, 0.025), orbit_T_twin=1500.0, orbit_T_reduced=20000.0,
                   lyap_T_twin=400.0, lyap_T_reduced=10000.0, angles_T_twin=150.0, angles_T_reduced=4000.0,
                   transient=50.0, spec_batch=1000, nperseg=500, n_perm=999,
                   taus=(0.002, 0.01, 0.03, 0.1, 0.3, 1.0, 2.0, 3.0, 5.0, 10.0),
                   spring_taus=(3.0, 10.0, 30.0),
                   soft_orbit_T=300.0, soft_lyap_T=300.0, soft_angles_T=200.0,
                   calibrated_taus=(0.1, 0.3, 1.0, 2.0, 3.0, 5.0, 10.0)),
}
#: Run lengths of the potential model in the softness sweep, relative to the twin's.
POTENTIAL_LONGER = 5.0
#: Seed of the common initial point and its transient on the hinge attractor.
SEED = 0
ATTRACTOR_TRANSIENT = 300.0


class _Progress:
    """Counts finished parts on a tqdm-like bar (``update``, ``set_description``, ``total``) or on nothing."""

    def __init__(self, bar: Any):
        self.bar = bar

    def add(self, n: int) -> None:
        if self.bar is not None and hasattr(self.bar, "total"):
            self.bar.total = (self.bar.total or 0) + n
            if hasattr(self.bar, "refresh"):
                self.bar.refresh()

    def start(self, what: str) -> None:
        if self.bar is not None:
            self.bar.set_description(what[:60])

    def done(self) -> None:
        if self.bar is not None:
            self.bar.update(1)


def _case_key(torque: str, mu: float, nu: float) -> dict[str, Any]:
    return {"torque": torque, "mu": mu, "nu": nu, "seed": SEED, "attractor_transient": ATTRACTOR_TRANSIENT}


def _specs(p: Preset) -> list[dict[str, Any]]:
    out = [spec("hinge")]
    out += [spec("exact", r=r) for r in p.exact_r]
    out += [spec("massive", r=r) for r in p.twin_r]
    out += [spec("twin", r=r) for r in p.twin_r]
    return out


def _pairs(p: Preset, labels) -> list[tuple[str, str]]:
    """The compared pairs (a, b) of labels.

    Every model against the hinge, then at each r of the twin: twin against massive (the engine),
    massive against exact (the rods' inertia), twin against exact.
    """
    out = [(lab, "hinge") for lab in labels if lab != "hinge"]
    for r in p.twin_r:
        tw, ms, ex = (label(spec(m, r=r)) for m in ("twin", "massive", "exact"))
        out.append((tw, ms))
        if r in p.exact_r:
            out += [(ms, ex), (tw, ex)]
    return out


def run_case(torque: str, mu: float, nu: float, *, preset: str | Preset = "quick",
             cache: PartCache | None = None, parts=PARTS, bar: Any = None) -> dict[str, Any]:
    """Every part of the study at one parameter set; the raw results (arrays included).

    Each part goes through ``cache`` (:class:`PartCache`; default in memory only): finished parts
    are read back, missing ones computed and stored, so an interrupted run resumes where it stopped.
    Returns ``{"case", "preset", "x_hinge", "trajectory", "convergence", "models", "comparisons",
    "r_dependence", "softness"}`` (the parts not asked for are absent).
    """
    torque, mu, nu = check_case(torque, mu, nu)
    if isinstance(preset, str) and preset not in PRESETS:
        raise ValueError(f"preset must be one of {', '.join(PRESETS)}, got {preset!r}")
    p = PRESETS[preset] if isinstance(preset, str) else preset
    bad = sorted(set(parts) - set(PARTS))
    if bad:
        raise ValueError(f"unknown part(s) {', '.join(bad)}; choose from {', '.join(PARTS)}")
    cache = PartCache(None) if cache is None else cache
    prog = _Progress(bar)
    ck = _case_key(torque, mu, nu)
    tag = f"{torque} mu={mu:g}"
    t_start = time.perf_counter()
    specs = _specs(p)
    n_parts = 1
    if "trajectory" in parts:
        n_parts += 1
    if "convergence" in parts:
        n_parts += len(conv.STUDIES)
    if "statistics" in parts:
        n_parts += 3 * len(specs) + len(_pairs(p, [label(s) for s in specs]))
    if "softness" in parts:
        n_parts += len(p.taus) + len(p.spring_taus) + 1
    prog.add(n_parts)

    def part(name: str, settings: dict[str, Any], fn, what: str):
        prog.start(f"{tag}: {what}")
        out = cache.compute(name, {**ck, **settings}, fn)
        prog.done()
        return out

    x_h = part("attractor", {}, lambda: {"x": attractor_point(torque, mu, nu, seed=SEED,
                                                               transient=ATTRACTOR_TRANSIENT)},
               "attractor point")["x"]
    res: dict[str, Any] = {"case": {"torque": torque, "mu": mu, "nu": nu}, "preset": p.as_dict(),
                           "x_hinge": x_h}
    if "trajectory" in parts:
        res["trajectory"] = part(
            "trajectory", {"T": p.traj_T, "r": list(p.traj_r), "h": 0.1},
            lambda: traj.divergence(torque, mu, nu, x_h, r_values=p.traj_r, T=p.traj_T, h=0.1),
            "trajectories")
    if "convergence" in parts:
        res["convergence"] = {}
        for name, st in conv.STUDIES.items():
            res["convergence"][name] = part(
                f"convergence-{name}", {"T": p.conv_T, "values": list(st["values"]), "h": 0.1,
                                        "metric": st["metric"], "reference": st["reference"],
                                        "fixed": {k: (list(v) if isinstance(v, tuple) else v)
                                                  for k, v in st["fixed"].items()}},
                lambda name=name: conv.convergence_study(name, torque, mu, nu, x_h, T=p.conv_T),
                f"convergence in {name}")
    if "statistics" in parts:
        models: dict[str, Any] = {}
        for s in specs:
            twin = s["model"] == "twin"
            lab = label(s)
            o_set = {"spec": s, "T": p.orbit_T_twin if twin else p.orbit_T_reduced,
                     "transient": p.transient, "h": 0.2}
            # massive observes W as the disks' share, as the twin and the massless models do
            o_key = {**o_set, "W": "disks"} if s["model"] == "massive" else o_set
            orbit = part("orbit", o_key, lambda s=s, o=o_set: stat.orbit_part(
                s, torque, mu, nu, x_h, T=o["T"], transient=o["transient"], h=o["h"]), f"{lab}: orbit")
            l_set = {"orbit": o_set, "T": p.lyap_T_twin if twin else p.lyap_T_reduced}
            lyap = part("lyapunov", l_set, lambda s=s, o=orbit, ls=l_set: stat.lyapunov_part(
                s, torque, mu, nu, o["x_final"], T=ls["T"]), f"{lab}: Lyapunov")
            a_set = {"orbit": o_set, "T": p.angles_T_twin if twin else p.angles_T_reduced,
                     "every": 10, "align": 40.0}
            ang = part("angles", a_set, lambda s=s, o=orbit, a=a_set: stat.angles_part(
                s, torque, mu, nu, o["x_final"], T=a["T"], every=a["every"], align=a["align"]),
                f"{lab}: angles")
            models[lab] = {"spec": s, "orbit": orbit, "lyapunov": lyap, "angles": ang,
                           "summary": stat.summarize(orbit, lyap, ang),
                           "settings": {"orbit": o_key, "lyapunov": l_set, "angles": a_set}}
        pairs = _pairs(p, models)
        comparisons = {}
        for a, b in pairs:
            c_set = {"a": models[a]["settings"], "b": models[b]["settings"], "n_perm": p.n_perm,
                     "spec_batch": p.spec_batch, "nperseg": p.nperseg, "version": stat.STAT_VERSION}
            comparisons[f"{a} vs {b}"] = part("comparison", c_set, lambda a=a, b=b: stat.compare_models(
                models[a], models[b], spectrum_batch=p.spec_batch, nperseg=p.nperseg, n_perm=p.n_perm),
                f"{a} vs {b}")
        res["models"] = models
        res["comparisons"] = comparisons
        res["r_dependence"] = {fam: stat.r_dependence(comparisons, models, family=fam)
                               for fam in ("exact", "massive", "twin")}
    if "softness" in parts:
        pts = []
        s_set = {"T_orbit": p.soft_orbit_T, "T_lyap": p.soft_lyap_T, "T_angles": p.soft_angles_T,
                 "transient": p.transient}
        s_key = {**s_set, "version": soft.SOFT_VERSION}
        for tau, zeta in [(t, 1.0) for t in p.taus] + [(t, 1.0 / t) for t in p.spring_taus]:
            s = soft.soft_spec(tau, zeta)
            pts.append(part("softness", {"spec": s, **s_key}, lambda s=s: soft.softness_point(
                s, torque, mu, nu, x_h, **s_set), f"softness solref=({tau:g}, {zeta:.3g})"))
        for tau in p.calibrated_taus:
            s = soft.soft_spec(tau, 1.0, "calibrated")
            pts.append(part("softness", {"spec": s, **s_key}, lambda s=s: soft.softness_point(
                s, torque, mu, nu, x_h, **s_set), f"softness solref=({tau:g}, 1), calibrated"))
        pts = [pt if "failed" in pt else {**pt, "slow_mode": soft.slow_mode(pt["spec"], torque, mu, nu, x_h)}
               for pt in pts]
        ps = spec("potential")
        # the potential model is a cheap 6-D ODE: 5 times longer runs (its smallest angles are rare)
        p_set = {k: (v * POTENTIAL_LONGER if k.startswith("T_") else v) for k, v in s_set.items()}
        pot = part("softness", {"spec": ps, **p_set, "version": soft.SOFT_VERSION},
                   lambda: soft.softness_point(ps, torque, mu, nu, x_h, **p_set), "softness: potential model")
        res["softness"] = {"points": pts, "potential": pot, "answer": soft.softness_answer(pts, pot)}
    res["wall_s"] = time.perf_counter() - t_start
    return res


# --------------------------------------------------------------------------- compact results


def _ve(x) -> dict[str, float]:
    return {"value": float(x[0]), "err": float(x[1])}


def compact(res: dict[str, Any]) -> dict[str, Any]:
    """The JSON result of a case: each statistic of each model with its error bar, tests, verdicts, rates."""
    out: dict[str, Any] = {"case": res["case"], "preset": res["preset"]["name"]}
    if "trajectory" in res:
        tr = res["trajectory"]
        out["trajectory"] = {"T": tr["T"], "time_to_tol": tr["time_to_tol"],
                             "distance_at_0": {k: float(d[0]) for k, d in tr["distance"].items()},
                             "distance_at_10": {k: float(d[min(len(d) - 1, round(10 / tr["h"]))])
                                                for k, d in tr["distance"].items()}}
    if "convergence" in res:
        out["convergence"] = {k: {"parameter": c["parameter"], "values": c["values"], "error": c["error"],
                                  "error_sup": c["error_sup"], "metric": c.get("metric", "state_late"),
                                  "component": c.get("component"), "prefactor": c["fit"]["prefactor"],
                                  "successive": c["successive"], "order": c["fit"]["order"],
                                  "pairwise": c["fit"]["pairwise"], "expected": c["expected"],
                                  "reference": c["reference"], "T": c["T"]}
                              for k, c in res["convergence"].items()}
    if "models" in res:
        ms = {}
        for lab, m in res["models"].items():
            s = m["summary"]
            d = {k: _ve(s[k]) for k in stat.SCALARS if k in s}
            d.update({k: s[k] for k in ("phi_min", "phi_q01", "n_angles", "residual_max") if k in s})
            d["spec"] = m["spec"]
            ms[lab] = d
        out["models"] = ms
        out["comparisons"] = {k: {"agree": c["verdict"]["agree"], "rejected": c["verdict"]["rejected"],
                                  "tests": {t: {kk: v[kk] for kk in ("z", "p_value", "agree", "ks",
                                                                     "wasserstein", "log_ratio", "diff",
                                                                     "err") if kk in v}
                                            for t, v in c["tests"].items()}}
                              for k, c in res["comparisons"].items()}
        out["r_dependence"] = {f: {"r": d["r"], "agree": d["agree"], "r_match": d["r_match"],
                                   "r_match_by_test": d["r_match_by_test"],
                                   "distance": d["distance"], "error": d["error"]}
                               for f, d in res["r_dependence"].items()}
    if "softness" in res:
        sf = res["softness"]
        out["softness"] = {
            "answer": sf["answer"],
            "points": [{"tau": pt["spec"]["solref"][0], "dampratio": pt["spec"]["solref"][1],
                        "series": soft.series_of(pt["spec"]), "slow_mode": pt.get("slow_mode"),
                        "timestep": pt["spec"]["dt"],
                        "residual_G_rms": pt["residual_G_rms"], "gap_max": pt["gap_max"],
                        "exponents": pt["exponents"][:5], "stderr": pt["stderr"][:5],
                        "constraint_exponent": float(pt["exponents"][4]),
                        "phi_min": pt["angle_stats"]["phi_min"], "phi_q01": pt["angle_stats"]["phi_q01"]}
                       for pt in sf["points"] if "failed" not in pt],
            "failed": [{"solref": pt["spec"]["solref"], "series": soft.series_of(pt["spec"]),
                        "error": pt["failed"]} for pt in sf["points"] if "failed" in pt],
            "potential": {"residual_G_rms": sf["potential"]["residual_G_rms"],
                          "exponents": sf["potential"]["exponents"],
                          "stderr": sf["potential"]["stderr"],
                          "phi_min": sf["potential"]["angle_stats"]["phi_min"],
                          "phi_q01": sf["potential"]["angle_stats"]["phi_q01"]},
        }
    out["verdicts"] = verdicts(res)
    return out


def verdicts(res: dict[str, Any]) -> dict[str, Any]:
    """One line per question: the observed orders, the statistical agreements, r_match, the softness answer."""
    v: dict[str, Any] = {}
    if "convergence" in res:
        v["orders"] = {k: {"observed": round(c["fit"]["order"], 3), "expected": c["expected"],
                           "ok": bool(abs(c["fit"]["order"] - c["expected"]) < 0.3 * c["expected"])}
                       for k, c in res["convergence"].items()}
    if "comparisons" in res:
        v["agreement"] = {k: ("agree" if c["verdict"]["agree"] else
                              "differ in " + ", ".join(c["verdict"]["rejected"]))
                          for k, c in res["comparisons"].items()}
        v["r_match"] = {f: d["r_match"] for f, d in res["r_dependence"].items()}
    if "softness" in res:
        a = res["softness"]["answer"]
        d = a["damped"]
        pot = (f"potential model at this mu: {'hyperbolic' if a['potential_hyperbolic'] else 'not hyperbolic'}, "
               f"smallest angle {a['potential_phi_min']:.3f} rad")
        if not d["tau"]:
            v["softness"] = "no point of the softness sweep finished"
        else:
            phi, tau = d["phi_min"], d["tau"]
            trend = f"smallest angle {phi[0]:.3f} rad at tau = {tau[0]:g} -> {phi[-1]:.3f} rad at tau = {tau[-1]:g}"
            k = int(np.argmin(phi))
            if 0 < k < len(phi) - 1:
                trend += f" (lowest {phi[k]:.3f} rad at tau = {tau[k]:g})"
            trend += f"; leading exponent {d['lambda1'][0]:.3f} -> {d['lambda1'][-1]:.3f}"
            if a["breaks"]:
                v["softness"] = (f"hyperbolicity breaks as the closure softens (first angle below "
                                 f"{soft.PHI_HYPERBOLIC:g} rad at solref tau = {a['tau_break']:g}): {trend} ({pot})")
            else:
                v["softness"] = (f"no angle below {soft.PHI_HYPERBOLIC:g} rad up to tau = {max(d['tau']):g}: "
                                 f"{trend} ({pot})")
            c = a.get("calibrated", {"tau": []})
            if c["tau"]:
                imp = [x for x in d.get("impedance", []) if x is not None]
                leak = f" (MuJoCo's regulariser: slowest closure mode at impedance {min(imp):.2f})" if imp else ""
                if a["breaks_calibrated"]:
                    v["softness_calibrated"] = (
                        f"with the calibrated regulariser too: first angle below {soft.PHI_HYPERBOLIC:g} rad "
                        f"at tau = {a['tau_break_calibrated']:g}{leak}")
                else:
                    v["softness_calibrated"] = (
                        f"with the calibrated regulariser hyperbolicity survives up to tau = {max(c['tau']):g}: "
                        f"smallest angle >= {min(c['phi_min']):.3f} rad, rms closure residual <= "
                        f"{max(c['residual_G_rms']):.2g} (G units){leak}")
    return v


@contextlib.contextmanager
def _session(preset: str | None, quick: bool, out_dir, cache_dir, use_cache: bool, progress: bool, bar: Any):
    """(preset name, part cache, progress bar) of one run.

    Validates the preset, puts the cache in ``OUT/cache`` unless told otherwise, and opens (and finally closes) a tqdm bar if asked for one.
    """
    name = preset or ("quick" if quick else "full")
    if name not in PRESETS:
        raise ValueError(f"preset must be one of {', '.join(PRESETS)}, got {name!r}")
    if cache_dir is None and out_dir is not None:
        cache_dir = Path(out_dir) / "cache"
    cache = PartCache(cache_dir if use_cache else None)
    own_bar = None
    if bar is None and progress:
        from tqdm.auto import tqdm

        own_bar = bar = tqdm(total=0, desc="compare", unit="part", file=sys.stderr, leave=False,
                             dynamic_ncols=True)
    try:
        yield name, cache, bar
    finally:
        if own_bar is not None:
            own_bar.close()


def run_comparison(torque: str = "self", mu: float = 0.06, nu: float = PAPER_NU,
                   out_dir: str | Path | None = None, quick: bool = True, *,
                   preset: str | None = None, cache_dir: str | Path | None = None, use_cache: bool = True,
                   parts=PARTS, progress: bool = False, bar: Any = None) -> dict[str, Any]:
    """Compare the twin with the massive, exact and hinge models at one parameter set; optionally write a report.

    Parameters
    ----------
    torque : ``"energy"`` (law (15)) or ``"self"`` (law (18)). mu, nu : the law's gains.
    out_dir : folder for the figures ``compare_*.png`` and ``summary.md`` (``None``: no files).
    quick : the ``"quick"`` preset (about 5 minutes of one core) if True, else ``"full"`` (about 20);
        ``preset`` names one explicitly (``"smoke"``, ``"quick"``, ``"full"``) and wins.
    cache_dir : where finished parts are kept (default ``out_dir/cache`` when out_dir is given,
        else nothing is kept); a rerun with the same settings reads them back instead of computing.
        ``use_cache=False`` keeps nothing on disk.
    parts : subset of ``("trajectory", "convergence", "statistics", "softness")``.
    progress : show a progress bar on stderr (or pass your own tqdm-like ``bar``).

    Returns the JSON-serialisable dict of :func:`compact`: ``case``, ``trajectory`` (times to the
    tolerances, distances), ``convergence`` (per study: values, errors, observed ``order``,
    ``expected``), ``models`` (per model: ``W_mean``, ``W_std``, ``lambda1..4``, ``phi_mean`` each
    as ``{"value", "err"}``, and ``phi_min``), ``comparisons`` (per pair: every test's z or p-value
    and the Holm verdict ``agree``), ``r_dependence`` (distance to hinge against r, ``r_match``),
    ``softness`` (sweep and ``answer``), ``verdicts`` (one line per question) and, with out_dir,
    ``figures`` and ``summary`` (paths). Example for a report section::

        from linkage.compare import run_comparison
        res = run_comparison("self", 0.06, 1.5, "report/compare")     # quick, cached in report/compare/cache
        print(res["verdicts"])                                       # include report/compare/summary.md
    """
    with _session(preset, quick, out_dir, cache_dir, use_cache, progress, bar) as (name, cache, bar):
        res = run_case(torque, mu, nu, preset=name, cache=cache, parts=parts, bar=bar)
    out = compact(res)
    out["cache"] = {"folder": None if cache.folder is None else str(cache.folder), "hits": cache.hits,
                    "misses": cache.misses}
    if out_dir is not None:
        from linkage.compare import figures, summary

        folder = Path(out_dir)
        folder.mkdir(parents=True, exist_ok=True)
        out["figures"] = [str(f) for f in figures.case_figures(res, folder)]
        out["summary"] = str(summary.write_summary([res], [out], folder / "summary.md"))
    return out


def run_paper_study(out_dir: str | Path | None = None, quick: bool = False, *, preset: str | None = None,
                    cache_dir: str | Path | None = None, use_cache: bool = True, cases=PAPER_CASES,
                    softness_torque: str = "self", progress: bool = False, bar: Any = None,
                    workers: int = 1) -> dict[str, Any]:
    """The study of docs/compare.md: :func:`run_case` at the paper's four parameter sets (nu = 1.5).

    Trajectory and convergence parts at every case, statistics at every case, the softness sweep
    at the cases of ``softness_torque``. ``workers`` > 1 runs the cases in that many processes
    (:mod:`linkage.compare.parallel`; the same numbers, the same cache). With ``out_dir``: combined
    figures ``compare_*.png`` and ``summary.md``. Returns ``{"cases": [compact(case) ...], "figures",
    "summary"}``.
    """
    from linkage.compare.parallel import check_workers, run_cases

    check_workers(workers)
    jobs = [(torque, mu, PAPER_NU, PARTS if torque == softness_torque else tuple(x for x in PARTS if x != "softness"))
            for torque, mu in cases]
    raws = []
    with _session(preset, quick, out_dir, cache_dir, use_cache, progress, bar) as (name, cache, bar):
        if workers > 1 and len(jobs) > 1:
            raws, hits, misses = run_cases(jobs, name, cache.folder, workers, bar)
        else:
            for torque, mu, nu, parts in jobs:
                raws.append(run_case(torque, mu, nu, preset=name, cache=cache, parts=parts, bar=bar))
            hits, misses = cache.hits, cache.misses
    outs = [compact(r) for r in raws]
    result: dict[str, Any] = {"cases": outs, "cache": {"hits": hits, "misses": misses}}
    if out_dir is not None:
        from linkage.compare import figures, summary

        folder = Path(out_dir)
        folder.mkdir(parents=True, exist_ok=True)
        result["figures"] = [str(f) for f in figures.study_figures(raws, folder)]
        result["summary"] = str(summary.write_summary(raws, outs, folder / "summary.md"))
    return result
