"""The section "Rough in steel": the twin under manufacturing tolerances and bearing friction (linkage.robustness)."""

from __future__ import annotations

import math
import traceback
from typing import Any

from linkage.jsonutil import jsonable
from linkage.report.page import Item, Row, Section
from linkage.report.tasks import Context

#: The study's preset at each resolution of the report.
PRESET_OF = {"tiny": "tiny", "quick": "report", "full": "full"}
_PAPER = ("structurally stable (rough): the chaos survives small perturbations of the equations "
          "(Sec. 1, 6)")


def _deg(x: Any) -> str:
    return "–" if x is None or not math.isfinite(float(x)) else f"{math.degrees(float(x)):.1f}°"


def rough_in_steel(ctx: Context) -> Section:
    """Monte Carlo of built devices, one-at-a-time curves and the tolerance budget (cached)."""
    from linkage.robustness import figures as RF
    from linkage.robustness.figures import num
    from linkage.robustness.study import PRESETS, run_study

    preset = PRESETS[PRESET_OF.get(ctx.res.name, "report")]
    sec = Section("robustness", "Rough in steel: the twin under tolerances and friction",
                  "Built devices: the twin with every axle position, pin radius, rod length, inertia, rod "
                  "mass, bearing friction and damping and motor coefficient drawn within tolerances "
                  "(docs/robustness.md). Resolution: "
                  f"{preset.samples} device(s) per case, T = {preset.settings.T:g} per device "
                  f"(preset {preset.name!r}; --full runs {PRESETS['full'].samples}).")
    spec = {"kind": "robustness", "preset": preset.name, "settings": preset.settings.as_dict(),
            "samples": preset.samples, "levels": {k: list(v) for k, v in preset.levels.items()},
            "cases": [c.as_dict() for c in preset.cases], "factors": list(preset.budget_factors)}
    res = ctx.cache.get("robustness", spec)
    if res is None:
        ctx.log(f"  robustness study, preset {preset.name} ...")
        try:
            res = jsonable(run_study(preset, store=ctx.data_dir / "robustness", inline=ctx.res.name != "full",
                                     scheduler=ctx.scheduler, workers=ctx.workers, progress=ctx.progress))
        except Exception as exc:
            if isinstance(exc, KeyboardInterrupt):
                raise
            sec.status = "failed"
            sec.error = f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"
            return sec
        ctx.cache.put("robustness", spec, res)
    else:
        ctx.cache.hits.append("robustness")

    mc_item = Item("robustness_mc", "Monte Carlo of built devices at the default tolerances", _PAPER)
    for key, s in res["monte_carlo"].items():
        mc_item.rows.append(Row(
            f"{key}: hyperbolic fraction (95 % CI)", "all devices (rough)",
            f"{s['fraction_hyperbolic']:.2f} ({s['ci_low']:.2f}–{s['ci_high']:.2f}) of {s['samples']}; "
            f"chaotic {s['fraction_chaotic']:.2f}; λ1 = {num(s['lambda1_mean'])} ± {num(s['lambda1_std'])} "
            f"(ideal {num(s['ideal']['lambda1_mean'])}); median q0.1 % of φ {_deg(s['phi_q001_median'])} "
            f"(ideal {_deg(s['ideal']['phi_q001_median'])})"))
        first = key
    for ext in ("png", "svg"):
        RF.q001_histogram(res["monte_carlo"][first], ctx.fig_dir / f"robustness_q001.{ext}")
    mc_item.figures.append(ctx.fig("robustness_q001.png"))
    mc_item.numbers.update({k: {kk: vv for kk, vv in v.items() if kk != "phi_q001"}
                            for k, v in res["monte_carlo"].items()})
    sec.items.append(mc_item)

    oat = res["one_at_a_time"]
    oat_item = Item("robustness_oat", "One imperfection at a time: where hyperbolicity is lost", _PAPER)
    for ext in ("png", "svg"):
        RF.family_curves(oat, ctx.fig_dir / f"robustness_families.{ext}")
    oat_item.figures.append(ctx.fig("robustness_families.png"))
    for fam, loss in oat["loss"].items():
        last = "–" if loss["last_hyperbolic"] is None else f"{loss['last_hyperbolic']:g}"
        lost = "not within the levels run" if loss["first_lost"] is None else (
            f"{loss['first_lost']:g} ({loss['fate']})")
        oat_item.rows.append(Row(f"{fam}: hyperbolic up to / lost at", "–", f"{last} / {lost}"))
    oat_item.numbers["loss"] = oat["loss"]
    sec.items.append(oat_item)

    if res.get("budget"):
        bud = res["budget"]
        b_item = Item("robustness_budget", "Tolerance budget: multiples of the default tolerances", _PAPER)
        for r in bud["rows"]:
            b_item.rows.append(Row(f"tolerances × {r['factor']:g}", "–",
                                   f"{r['fraction_hyperbolic']:.2f} ({r['ci_low']:.2f}–{r['ci_high']:.2f}) "
                                   f"hyperbolic of {r['samples']}"))
        b_item.text = (f"Largest multiple with ≥ 95 % hyperbolic devices: {bud['budget_factor']} (point "
                       f"estimate); with the 95 % lower bound ≥ 95 %: {bud['budget_factor_ci']}.")
        b_item.numbers.update(jsonable(bud))
        sec.items.append(b_item)

    si_item = Item("robustness_si", "A table-top build in SI units", "")
    for key, t in res["si"].items():
        si_item.rows.append(Row(f"{key}: motor peak torque, speed", "–",
                                f"{t['peak_torque_nm'] * 1e3:.2f} mN m at {t['peak_rate_rad_s']:.2f} rad/s; "
                                f"friction budget {t['friction_budget_nm'] * 1e3:.3f} mN m per bearing"))
    sc = next(iter(res["si"].values()))["scale"]
    si_item.text = (f"Axle circle radius {sc['length_m']:g} m, time unit {sc['time_s']:g} s, steel disks of "
                    f"radius {sc['disk_radius_m']:g} m and thickness {sc['disk_thickness_m']:g} m "
                    f"({sc['disk_mass_kg']:.2f} kg, {sc['inertia_kg_m2']:.4f} kg m²): one model torque unit "
                    f"is {sc['torque_unit_nm']:.3f} N m.")
    sec.items.append(si_item)
    return sec
