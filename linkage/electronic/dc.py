"""The nonlinear element's DC characteristic (Fig. 16): an ngspice .dc sweep, its fit to alpha U + beta U^3, the figure."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from linkage.electronic.elements import (
    diode_pair_current,
    diode_pair_taylor,
    element_values,
    equation_parameters,
)
from linkage.electronic.netlist import DC_TEMPLATE, load_template
from linkage.electronic.ngspice import read_wrdata, run_ngspice
from linkage.outputs import atomic_path, check_output_file

#: The working range of the generator's voltages U_k (V): |U| stays below ~10 mV on the attractor.
WORKING_RANGE = 0.01


@dataclasses.dataclass
class DCFit:
    """A fit I = alpha U + beta U^3 over |U| <= ``umax`` of a sweep (U in V, I in A).

    ``alpha`` S, ``beta`` A/V^3; ``rel_dev``: max |I - fit| / max |I| over the fitted range.
    """

    alpha: float
    beta: float
    umax: float
    rel_dev: float


def dc_sweep(*, umin: float = -0.06, umax: float = 0.06, ustep: float = 5e-4, temp: float = 27.0,
             IS: float | None = None, N: float | None = None, timeout: float | None = 60.0) -> tuple[np.ndarray, np.ndarray]:
    """(U (V), I (A)) of the diode pair by ngspice's ``.dc`` sweep (models/chaos_generator/diode_dc.cir).

    ``IS``, ``N``: the pair's parameters (default: the generator's pair 1); ``temp``: Celsius.
    """
    tpl = load_template(DC_TEMPLATE)
    p = {"UMIN": umin, "UMAX": umax, "USTEP": ustep, "TEMP": temp}
    if IS is not None:
        p["IS1"] = IS
    if N is not None:
        p["N1"] = N
    r = run_ngspice(tpl.render(p), files={"elements.lib": tpl.library}, outputs=("dc.dat",), timeout=timeout,
                    hint=f" (the DC sweep {umin:g}..{umax:g} V step {ustep:g} V at {temp:g} C)")
    _names, data = read_wrdata(r.outputs["dc.dat"])
    return data[:, 0], data[:, 1]


def fit_cubic(U: np.ndarray, cur: np.ndarray, umax: float = WORKING_RANGE) -> DCFit:
    """Least-squares alpha U + beta U^3 to the points with |U| <= umax."""
    U, cur = np.asarray(U, dtype=float), np.asarray(cur, dtype=float)
    m = np.abs(U) <= umax * (1 + 1e-9)
    if m.sum() < 4:
        raise ValueError(f"need at least 4 points with |U| <= {umax:g} V to fit, got {int(m.sum())}")
    A = np.stack([U[m], U[m] ** 3], axis=1)
    (a, b), *_ = np.linalg.lstsq(A, cur[m], rcond=None)
    dev = np.abs(cur[m] - A @ np.array([a, b])).max() / np.abs(cur[m]).max()
    return DCFit(float(a), float(b), float(umax), float(dev))


def dc_check(*, temp: float = 27.0, umax: float = WORKING_RANGE) -> dict[str, float]:
    """The sweep against the model: ngspice's points vs the pair's formula and vs alpha U + beta U^3.

    Returns ``alpha_fit``, ``beta_fit`` (the cubic fit over |U| <= umax), ``alpha_taylor``,
    ``beta_taylor`` (the pair's Taylor coefficients at ``temp``), ``formula_rel_dev`` (max relative
    difference between ngspice and 2 IS sinh(U/(N Vt)) + 2 gmin U over the sweep) and
    ``cubic_rel_dev`` (max |I - (alpha U + beta U^3)| / max |I| over |U| <= umax, Taylor values).
    """
    v = load_template(DC_TEMPLATE).values
    U, cur = dc_sweep(umin=-3 * umax, umax=3 * umax, ustep=umax / 40, temp=temp)
    fit = fit_cubic(U, cur, umax)
    a, b = diode_pair_taylor(v["IS1"], v["N1"], temp)
    exact = diode_pair_current(U, v["IS1"], v["N1"], temp)
    m = np.abs(U) <= umax * (1 + 1e-9)
    cubic = a * U + b * U**3
    return {"alpha_fit": fit.alpha, "beta_fit": fit.beta, "alpha_taylor": a, "beta_taylor": b,
            "formula_rel_dev": float(np.abs(cur - exact).max() / np.abs(cur).max()),
            "cubic_rel_dev": float(np.abs(cur[m] - cubic[m]).max() / np.abs(cur[m]).max()),
            "fit_rel_dev": fit.rel_dev, "umax": umax, "temp": temp}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_fig16(path: str | Path, *, umax: float = 0.06) -> Path:
    """Fig. 16 redrawn, a PNG at ``path``; returns its path.

    The pair's DC characteristic by ngspice against alpha U + beta U^3, its deviation, and mu of
    (26) against the temperature (note 10).
    """
    out = check_output_file(path, "path", suffixes=(".png",))
    assert out is not None
    v = element_values()
    a, b = v["ALPHA1"], v["BETA1"]
    U, cur = dc_sweep(umin=-umax, umax=umax, ustep=umax / 60)
    plt = _plt()
    fig, ax = plt.subplots(1, 3, figsize=(13.5, 4.2))
    uu = np.linspace(-umax, umax, 400)
    ax[0].axvspan(-WORKING_RANGE * 1e3, WORKING_RANGE * 1e3, color="0.92", label="working range |U| < 10 mV")
    ax[0].plot(U * 1e3, cur * 1e6, "o", ms=3.5, color="C0", label="ngspice .dc: diode pair (IS, N fitted)")
    ax[0].plot(uu * 1e3, (a * uu + b * uu**3) * 1e6, "k-", lw=1.2, label=r"$\alpha U+\beta U^3$, $\alpha$ = 1/2602 S")
    ax[0].plot(uu * 1e3, (0.0039 * uu + b * uu**3) * 1e6, "--", color="0.5", lw=1,
               label="caption's 0.0039 U + 0.035 U$^3$")
    ax[0].set_ylim(1.3 * cur.min() * 1e6, 1.3 * cur.max() * 1e6)
    ax[0].set_xlabel("U (mV)")
    ax[0].set_ylabel("I (µA)")
    ax[0].set_title("Fig. 16 redrawn: the nonlinear element")
    ax[0].legend(fontsize=7, loc="upper left")
    m = np.abs(U) > 1e-6
    cubic = a * U + b * U**3
    ax[1].semilogy(U[m] * 1e3, np.abs(cur[m] - cubic[m]) / np.abs(cubic[m]), ".", color="C0")
    ax[1].axvspan(-WORKING_RANGE * 1e3, WORKING_RANGE * 1e3, color="0.92")
    ax[1].set_xlabel("U (mV)")
    ax[1].set_ylabel(r"|I − ($\alpha U+\beta U^3$)| / |$\alpha U+\beta U^3$|")
    ax[1].set_title("pair vs polynomial: the $U^5$ term of sinh")
    temps = np.linspace(20, 35, 61)
    mus = [equation_parameters(element_values(TEMP=float(T)))["mu"] for T in temps]
    slope = (equation_parameters(element_values(TEMP=27.05))["mu"]
             - equation_parameters(element_values(TEMP=26.95))["mu"]) / 0.1
    ax[2].plot(temps, mus, "C3-")
    ax[2].axhline(0, color="0.6", lw=0.8)
    ax[2].plot([27], [equation_parameters(v)["mu"]], "ko", ms=4)
    ax[2].annotate(f"27 °C: mu = 0.0750\nd mu / dT = {slope:.2f} per K", (27, 0), xytext=(28, 5), fontsize=8,
                   arrowprops={"arrowstyle": "->", "lw": 0.6})
    ax[2].set_xlabel("temperature of the diodes (°C)")
    ax[2].set_ylabel(r"$\mu$ of (26)")
    ax[2].set_title(r"$\mu$ against temperature (errata, note 10)")
    fig.tight_layout()
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return out
