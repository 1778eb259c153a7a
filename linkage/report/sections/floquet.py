"""The end of chaos of the potential model (21) from the Floquet exponents of its uniform rotation: mu_c."""

from __future__ import annotations

from typing import Any

import numpy as np

from linkage.reduced.rotation import FLOQUET_DT, floquet_at, mu_c_closed_form
from linkage.report import config as C
from linkage.report import figures as F
from linkage.report.page import Item, Row
from linkage.report.tasks import Context, fmt

#: The bracket and the tolerance of mu_c.
MU_C_BRACKET = (0.5, 0.6)
MU_C_XTOL = 1e-9


def floquet_task(ctx: Context, mus: tuple[float, ...]) -> dict[str, Any]:
    """(cached) exponents (n_mu, 6) and the leading non-trivial one per mu, and mu_c (Brent on the leading one)."""
    spec = {"kind": "floquet", "system": "potential", "nu": C.NU, "mus": list(mus), "dt": FLOQUET_DT,
            "bracket": list(MU_C_BRACKET), "xtol": MU_C_XTOL}

    def fn() -> dict[str, Any]:
        from analysis.floquet import stability_threshold

        res = [floquet_at(m) for m in mus]
        ex = np.array([np.sort(r.exponents)[::-1] for r in res])
        mu_c = stability_threshold(lambda m: floquet_at(m).leading, *MU_C_BRACKET, xtol=MU_C_XTOL)
        return {"mu": np.asarray(mus, float), "exponents": ex,
                "leading": np.array([r.leading for r in res]), "mu_c": float(mu_c),
                "periods": np.array([r.orbit.T for r in res]),
                "residual_max": float(max(r.orbit.residual for r in res))}

    from linkage.report.tasks import cached

    return cached(ctx, "floquet_potential", spec, fn)


def floquet_item(ctx: Context, lyap: dict[str, Any] | None = None) -> Item:
    """The item 'end of chaos of (21): mu_c', with its figure.

    The figure: the Floquet exponents of the uniform rotation against mu, and the largest Lyapunov
    exponent of (21) (``lyap``: ``{"mu", "lambda1"}`` from Fig. 13's sweep) beside them.
    """
    it = Item("floquet", "End of chaos of (21): the Floquet exponents of the uniform rotation, μ_c",
              "Figs. 12, 13: chaos up to μ ≈ 0.54, then a regular regime (a limit cycle); the paper "
              "gives the value from the plots only.")
    fl = floquet_task(ctx, tuple(ctx.res.floquet_mu))
    mus, ex, lead = np.asarray(fl["mu"]), np.asarray(fl["exponents"]), np.asarray(fl["leading"])
    mu_c, exact = float(fl["mu_c"]), mu_c_closed_form(C.NU)
    it.numbers.update({"mu": mus.tolist(), "exponents": ex.tolist(), "leading": lead.tolist(),
                       "mu_c": mu_c, "mu_c_closed_form": exact, "periods": np.asarray(fl["periods"]).tolist(),
                       "shooting_residual_max": fl["residual_max"], "dt": FLOQUET_DT})
    curves = []
    for k in range(ex.shape[1]):
        curves.append({"x": mus, "y": ex[:, k], "label": "Floquet exponents of the uniform rotation"
                       if k == 0 else "_", "style": {"marker": ".", "ms": 4, "lw": 0.8, "color": "0.55"}})
    curves.append({"x": mus, "y": lead, "label": "leading (non-trivial) Floquet exponent",
                   "style": {"marker": "o", "ms": 3.5, "lw": 1.6, "color": F.COLORS[1]}})
    if lyap is not None:
        curves.append({"x": np.asarray(lyap["mu"]), "y": np.asarray(lyap["lambda1"]),
                       "label": r"$\Lambda_1$ of (21) (Fig. 13)",
                       "style": {"marker": "s", "ms": 3.5, "ls": "none", "color": F.COLORS[0]}})
    it.figures.append(ctx.fig(F.sweep_figure(
        curves, ctx.fig_dir, "floquet_mu_c", "Potential model (21), ν = 1.5: the uniform rotation",
        "exponent (1 / time unit)", hline=0.0,
        vline=[(mu_c, rf"$\mu_c$ = {mu_c:.4f} (Floquet)", "-"), (C.MU_POTENTIAL_TRANSITION, "paper: μ ≈ 0.54", "--")],
        ylim=(-0.65, 0.3), legend_below=True)))
    it.text = (f"The uniform rotation θ_k = φ − 2πk/3, |θ̇_k| = √(μ/ν) (W = 3μ/(2ν)) is a periodic orbit "
               f"of (21) at every μ; refined by Newton shooting and its monodromy matrix taken over one "
               f"period (analysis.floquet_exponents, step {FLOQUET_DT:g}). Its leading Floquet exponent "
               f"crosses zero at μ_c = {mu_c:.6f} (Brent, to {MU_C_XTOL:g}): below μ_c the cycle is unstable "
               "and the orbit stays chaotic; above it the cycle attracts, and chaos survives only as a "
               "transient (docs/analysis.md).")
    it.rows.append(Row("μ_c: the uniform rotation turns stable (leading Floquet exponent = 0)", "μ ≈ 0.54",
                       f"{mu_c:.6f}", f"closed form 4μ² + μ/ν = 3/2: {exact:.6f} "
                       f"(difference {abs(mu_c - exact):.1e})"))
    below, above = lead[mus < mu_c], lead[mus > mu_c]

    def span(x: np.ndarray) -> str:
        return f"{fmt(x.min())} … {fmt(x.max())}" if x.size else "n/a"

    it.rows.append(Row("leading Floquet exponent below / above μ_c", "chaos below, a limit cycle above",
                       f"{span(below)} below (unstable); {span(above)} above (stable)",
                       f"{len(mus)} values of μ in [{mus.min():g}, {mus.max():g}]"))
    if lyap is not None:
        lm, l1 = np.asarray(lyap["mu"]), np.asarray(lyap["lambda1"])
        chaos = lm[l1 > 0.015]
        step = fmt(float(np.min(np.diff(lm)))) if lm.size > 1 else "n/a"
        it.rows.append(Row("largest μ of the Fig. 13 grid with Λ1 > 0.015 (chaos)", "≈ 0.54",
                           "none" if not chaos.size else f"{chaos.max():g}",
                           f"grid step {step}; μ_c = {mu_c:.4f}"))
    return it
