"""Sections of the twin alone: its comparison with the reduced equations (linkage.compare) and the video."""

from __future__ import annotations

import os
import traceback
from pathlib import Path
from typing import Any

from linkage.jsonutil import jsonable
from linkage.report import config as C
from linkage.report import figures as F
from linkage.report import tasks as T
from linkage.report.page import Item, Row, Section
from linkage.report.sections.common import HINGE_SELF
from linkage.report.tasks import Context, fmt

# =================================================================== twin versus ODE


def _prefill_in_parallel(ctx: Context, cases: list[tuple[str, str, float]]) -> None:
    """Compute the comparison's parameter sets in parallel processes into their caches (full: two sets).

    Each set's parts land in ``compare/KEY/cache``, where :func:`linkage.compare.run_comparison`
    then reads them back; with one set, ``workers = 1`` or a Dask scheduler (whose workers run the
    sweeps) nothing is done here. A failure is logged and left to the serial run, which computes
    whatever is missing.
    """
    if len(cases) < 2 or ctx.workers == 1 or ctx.scheduler is not None:
        return
    from linkage.compare.parallel import run_cases

    n = len(cases) if ctx.workers is None else min(ctx.workers, len(cases))
    preset = "smoke" if ctx.res.name == "tiny" else ("quick" if ctx.res.compare_quick else "full")
    jobs = [(torque, mu, C.NU, tuple(ctx.res.compare_parts)) for _key, torque, mu in cases]
    dirs = [ctx.out / "compare" / key / "cache" for key, _t, _mu in cases]
    ctx.log(f"  the comparison's {len(cases)} parameter sets in {n} processes ...")
    try:
        run_cases(jobs, preset, dirs, n)
    except Exception as exc:
        if isinstance(exc, KeyboardInterrupt):
            raise
        ctx.log(f"  (in parallel: {type(exc).__name__}: {exc}; computing one after the other)")


def twin_vs_ode(ctx: Context) -> Section:
    """The comparison of the twin with the reduced equations (``linkage.compare.run_comparison``)."""
    sec = Section("compare", "The twin versus the reduced equations",
                  "The MuJoCo twin (finite r, light rods, soft loop closure) against the exact "
                  "reduced model at the same r and the hinge model (8), (13) at r → 0, with the same "
                  "torque law: trajectories, convergence orders, statistics of W, exponents, angles "
                  "and spectra with significance tests (linkage.compare).")
    from linkage.compare import run_comparison  # at call time: it loads the twin (MuJoCo)

    cases = [("compare_self", "self", C.MU_SELF)]
    if ctx.res.name == "full":
        cases.append(("compare_energy", "energy", C.MU_ENERGY))
    _prefill_in_parallel(ctx, cases)
    for key, torque, mu in cases:
        out_dir = ctx.out / "compare" / key
        out_dir.mkdir(parents=True, exist_ok=True)
        for old in [*out_dir.glob("*.png"), *out_dir.glob("*.svg")]:  # figures of an earlier run
            old.unlink()
        law = "18" if torque == "self" else "15"
        it = Item(key, f"Twin versus ODE, law ({law}), μ = {mu:g}, ν = {C.NU:g}",
                  "The paper has no twin: it assumes massless rods and r → 0, where the linkage's "
                  "equations of motion reduce exactly to (8), (13).")
        ctx.log(f"  run_comparison({torque!r}, {mu:g}, {C.NU:g}) ...")
        kw: dict[str, Any] = {"torque": torque, "mu": mu, "nu": C.NU, "out_dir": out_dir,
                              "quick": ctx.res.compare_quick, "parts": tuple(ctx.res.compare_parts)}
        if ctx.res.name == "tiny":
            kw["preset"] = "smoke"
        try:
            res = run_comparison(**kw)
        except Exception as exc:
            if isinstance(exc, KeyboardInterrupt):
                raise
            it.status = "failed"
            it.text = f"run_comparison failed: {type(exc).__name__}: {exc}"
            it.numbers["error"] = traceback.format_exc()
            sec.items.append(it)
            continue
        it.numbers.update(_comparison_numbers(res))
        figs = [Path(f) for f in res.get("figures", [])] if isinstance(res, dict) else []
        if not figs:
            figs = sorted(out_dir.rglob("*.png"))
        for p in figs:
            p = p if p.is_absolute() else Path.cwd() / p
            if p.suffix != ".png" or not p.exists():
                continue
            svg = p.with_suffix(".svg")
            if not svg.exists():
                _png_to_svg(p, svg)
            it.figures.append(os.path.relpath(p, ctx.out))
        it.rows += _comparison_rows(res if isinstance(res, dict) else {})
        summ = res.get("summary") if isinstance(res, dict) else None
        if summ and Path(summ).exists():
            it.text = f"Details: [{os.path.relpath(summ, ctx.out)}]({os.path.relpath(summ, ctx.out)})."
        left = [p for p in ("trajectory", "convergence", "statistics", "softness")
                if p not in ctx.res.compare_parts]
        if left:
            it.text += (f" Parts {', '.join(left)} are left out at resolution {ctx.res.name} (minutes "
                        "of twin time each); --full runs them.")
        sec.items.append(it)
    if any(it.status == "failed" for it in sec.items):
        sec.status = "partial"
    return sec


def _comparison_rows(res: dict[str, Any]) -> list[Row]:
    rows: list[Row] = []
    nt = "(the paper has no twin)"
    for lab, m in (res.get("models") or {}).items():
        parts = []
        for k, name in (("W_mean", "⟨W⟩"), ("lambda1", "λ1"), ("phi_mean", "⟨φ⟩")):
            v = m.get(k)
            if isinstance(v, dict):
                parts.append(f"{name} = {fmt(v.get('value'), v.get('err'))}")
        if m.get("phi_min") is not None:
            parts.append(f"min φ = {fmt(m['phi_min'])} rad")
        rows.append(Row(f"model {lab}", nt, "; ".join(parts)))
    v = res.get("verdicts") or {}
    for pair, text in (v.get("agreement") or {}).items():
        rows.append(Row(f"statistics agree: {pair}", nt, str(text), "Holm-corrected tests"))
    for study, o in (v.get("orders") or {}).items():
        rows.append(Row(f"convergence order: {study}", nt, f"{o.get('observed')} (expected {o.get('expected')})",
                        "ok" if o.get("ok") else "differs"))
    for fam, ok in (v.get("r_match") or {}).items():
        rows.append(Row(f"r-dependence matches: {fam}", nt, str(ok)))
    if v.get("softness"):
        rows.append(Row("softness of the loop closure", nt, str(v["softness"])))
    return rows


def _comparison_numbers(res: Any) -> dict[str, Any]:
    if not isinstance(res, dict):
        return {"result": str(res)}
    return jsonable(res)


def _png_to_svg(png: Path, svg: Path) -> None:
    """An SVG that embeds the PNG (so every figure of the page has both formats)."""
    import base64

    from PIL import Image

    with Image.open(png) as im:
        w, h = im.size
    data = base64.b64encode(png.read_bytes()).decode()
    svg.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}">'
                   f'<image href="data:image/png;base64,{data}" width="{w}" height="{h}"/></svg>\n')


# =================================================================== the video


def video(ctx: Context) -> Section:
    """The rendered video of the twin (``linkage.mp4``) and a still frame of it."""
    r = ctx.res
    sec = Section("video", "Video of the MuJoCo twin",
                  "The twin with law (18), μ = 0.06, ν = 1.5, after the transient, rendered off-screen.")
    it = Item("video_mp4", "linkage.mp4 — the triple linkage in motion")
    if not ctx.video:
        sec.status = it.status = "skipped"
        it.text = "Not rendered (--no-video)."
        sec.items.append(it)
        return sec
    try:
        from linkage.render.pipeline import VideoSettings, render_video
    except ImportError as exc:
        sec.status = "missing"
        sec.error = f"linkage.render is not available ({exc})"
        return sec
    path = ctx.out / "linkage.mp4"
    w, h = r.video_size
    settings = VideoSettings(width=w, height=h, fps=r.video_fps, seconds=r.video_seconds, speed=10.0,
                             start=r.video_start, seed=0, workers=1 if r.name != "full" else None)
    spec = {"kind": "video", "settings": settings.__dict__, "system": {**HINGE_SELF, "mu": C.MU_SELF}}
    hit = ctx.cache.get("video", spec)
    if hit is not None and path.exists():
        summary = hit
        ctx.cache.hits.append("video")
    else:
        ctx.log("  rendering linkage.mp4 ...")
        system = T.make("twin", {**HINGE_SELF, "mu": C.MU_SELF})
        summary = render_video(system, path, settings, progress=ctx.progress)
        summary = jsonable(summary)
        ctx.cache.put("video", spec, summary)
    it.numbers.update({k: summary.get(k) for k in ("frames", "width", "height", "fps", "t_first", "t_last",
                                                   "speed", "backend", "wall_s", "frames_per_s")})
    it.videos.append("linkage.mp4")
    it.text = (f"[linkage.mp4](linkage.mp4): {summary.get('frames')} frames, "
               f"{summary.get('width')}×{summary.get('height')} at {summary.get('fps')} fps "
               f"({fmt(summary.get('frames', 0) / (summary.get('fps') or 1))} s), model time "
               f"{fmt(summary.get('t_first'))} to {fmt(summary.get('t_last'))}, ×{fmt(summary.get('speed'))} "
               f"real time (one time unit a second), rendered with {summary.get('backend')} at "
               f"{fmt(summary.get('frames_per_s'))} frames/s. Disks 1, 2, 3 in blue, orange, green "
               "(numbered), as in every figure; the panel shows the trajectory over Σ cos θ = 0.")
    try:
        from linkage.render.video import read_frame

        frame = read_frame(path, int(summary.get("frames") or 1) // 2)
        pyplot = F.plt()
        fig, ax = pyplot.subplots(figsize=(frame.shape[1] / 110, frame.shape[0] / 110))
        ax.imshow(frame)
        ax.axis("off")
        fig.subplots_adjust(0, 0, 1, 1)
        it.figures.append(ctx.fig(F.save(fig, ctx.fig_dir, "video_frame")))
    except Exception as exc:
        if isinstance(exc, KeyboardInterrupt):
            raise
        it.text += f" (No still frame: {type(exc).__name__}: {exc}.)"
    sec.items.append(it)
    return sec
