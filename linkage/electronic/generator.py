"""The configured generator: element values, variants and solver settings; states -> netlist -> ngspice -> states.

States are in the normalised units of (25): ``(theta1..3, u1..3, w, x1..3, y1..3)`` with theta the
VCO phases relative to the reference (rad), u and w as in (27), and x_k, y_k the demodulator's
low-pass outputs (volts, (1/2) cos theta_k and (1/2) sin theta_k when theta_k is slow). Times are
in tau (t = t0 tau, t0 = 2 sqrt(R C R0 C0) = 160 us at the nominal values).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math
import os
from functools import cached_property
from typing import Any

import numpy as np

from linkage.catalog import SYSTEM_INFO
from linkage.electronic.elements import (
    DEFAULT_VARIANTS,
    Normalisation,
    element_values,
    equation_parameters,
    normalisation,
)
from linkage.electronic.netlist import RUN_PARAMS, STATE_PARAMS, Template, load_template
from linkage.electronic.ngspice import read_wrdata, run_ngspice

#: The state of the electronic system: the generator's 7 (as (27)) and the demodulator's 6 (the
#: catalog's entry of "circuit-spice").
STATE_NAMES = SYSTEM_INFO["circuit-spice"].state
#: The netlist's output vectors, in the order of STATE_NAMES.
VECTORS = ("v(th1)", "v(th2)", "v(th3)", "v(u1)", "v(u2)", "v(u3)", "v(w)", "v(dx1)", "v(dx2)", "v(dx3)",
           "v(dy1)", "v(dy2)", "v(dy3)")
#: Default largest internal step (s): 1/50 of the 20 kHz carrier's period.
TMAX_DEFAULT = 1e-6
#: Default relative tolerance (ngspice's own default).
RELTOL_DEFAULT = 1e-3
#: Default limit of one ngspice process: a base plus a time per step of tmax (seconds).
TIMEOUT_BASE_S, TIMEOUT_PER_STEP_S = 60.0, 2e-4
#: tmax must resolve the carrier: at most this fraction of the reference's period.
TMAX_MAX_FRACTION = 1 / 20


@dataclasses.dataclass
class SpiceRun:
    """One ngspice run: ``t`` (m,) in tau, ``X`` (m, 13) states (``STATE_NAMES``), ``info`` its counters.

    The counters: ``wall_s``, ``timepoints``, ``accepted``, ``rejected``, ``iterations``,
    ``analysis_s``, ``samples``, ``tau``.
    """

    t: np.ndarray
    X: np.ndarray
    info: dict[str, float]


@dataclasses.dataclass(frozen=True)
class Generator:
    """The chaos generator as the netlist builds it.

    ``overrides``: netlist .param values (SI, by name: ``{"R1": 2500.0, "TEMP": 30.0}``);
    ``variants``: ``{"opamp": "ideal" | "1pole", "nle": "pair" | "poly"}``; ``tmax`` (s),
    ``reltol``, ``abstol`` (A), ``vntol`` (V), ``chgtol`` (C): the solver's settings (None: the
    template's); ``timeout``: seconds per ngspice process (None: 60 s plus 200 us per step of
    tmax, ~5 times the normal cost: a run whose steps collapse far below tmax, a circuit driven out
    of its working range, is stopped with a TimeoutError naming ``timeout``).
    """

    overrides: dict[str, float] = dataclasses.field(default_factory=dict)
    variants: dict[str, str] = dataclasses.field(default_factory=lambda: dict(DEFAULT_VARIANTS))
    tmax: float = TMAX_DEFAULT
    reltol: float = RELTOL_DEFAULT
    abstol: float | None = None
    vntol: float | None = None
    chgtol: float | None = None
    timeout: float | None = None

    def __post_init__(self) -> None:
        tpl = self.template
        over = {k.upper(): v for k, v in self.overrides.items()}
        reserved = sorted(set(over) & (set(STATE_PARAMS) | set(RUN_PARAMS) - {"TEMP"}))
        if reserved:
            raise ValueError(f"netlist parameter(s) {', '.join(reserved)} are set by each run (the state, "
                             "tstop, tstep) or by the settings tmax, reltol, abstol, vntol, chgtol")
        tpl.check(over, self.variants)
        object.__setattr__(self, "overrides", over)
        object.__setattr__(self, "variants", {**DEFAULT_VARIANTS, **self.variants})
        for name in ("tmax", "reltol", "abstol", "vntol", "chgtol"):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive number, got {v!r}")
        period = 1.0 / self.values["F5"]
        if self.tmax > TMAX_MAX_FRACTION * period:
            raise ValueError(f"tmax={self.tmax:g} s does not resolve the {self.values['F5']:g} Hz carrier: "
                             f"use tmax <= {TMAX_MAX_FRACTION * period:g} s (1/20 of its period; 1e-6 s "
                             "is the default)")
        if self.reltol > 0.01:
            raise ValueError(f"reltol={self.reltol:g} is too loose for this circuit; use reltol <= 0.01")

    @property
    def template(self) -> Template:
        """The netlist template (models/chaos_generator/chaos_generator.cir)."""
        return load_template()

    @cached_property
    def values(self) -> dict[str, float]:
        """Every .param value (SI) with the overrides."""
        return element_values(**self.overrides)

    @cached_property
    def norm(self) -> Normalisation:
        """The units (25)."""
        return normalisation(self.values)

    @cached_property
    def equations(self) -> dict[str, Any]:
        """The parameters (26) of (27) these elements make (``elements.equation_parameters``)."""
        return equation_parameters(self.values, self.variants["nle"])

    @property
    def demod_amplitude(self) -> float:
        """Twice the amplitude of x_k, y_k: KM AVCO A5 (volts)."""
        v = self.values
        return v["KM"] * v["AVCO"] * v["A5"]

    def settings(self) -> dict[str, Any]:
        """The JSON record of this configuration."""
        return {"variants": dict(self.variants), "tmax": self.tmax, "reltol": self.reltol,
                "abstol": self.abstol, "vntol": self.vntol, "chgtol": self.chgtol,
                "elements": dict(self.overrides)}

    # ------------------------------------------------------------------ states

    def full_state(self, x) -> np.ndarray:
        """A 13-state from a 7-state (theta, u, w) of (27): the demodulator at rest, (a/2)(cos, sin) theta."""
        x = np.asarray(x, dtype=float)
        if x.shape == (13,):
            return x.copy()
        if x.shape != (7,):
            raise ValueError(f"a state of the electronic circuit has 13 entries {STATE_NAMES} (or the 7 of "
                             f"(27)), got shape {x.shape}")
        a = 0.5 * self.demod_amplitude
        return np.concatenate([x, a * np.cos(x[:3]), a * np.sin(x[:3])])

    def state_params(self, x, tau0: float) -> dict[str, float]:
        """The netlist's initial-state parameters for the state ``x`` (13,) at time ``tau0`` (tau)."""
        x = np.asarray(x, dtype=float)
        if x.shape != (13,) or not np.all(np.isfinite(x)):
            raise ValueError(f"x must be a finite state of shape (13,) {STATE_NAMES}, got {x!r}")
        n = self.norm
        th = np.where(np.abs(x[:3]) > 4 * math.pi, np.remainder(x[:3] + math.pi, 2 * math.pi) - math.pi, x[:3])
        p = {f"TH{i + 1}": float(th[i]) for i in range(3)}
        p.update({f"U{i + 1}": float(x[3 + i] / n.u_per_volt()) for i in range(3)})
        p["W0"] = float(x[6] / n.w_per_volt())
        p.update({f"X{i + 1}": float(x[7 + i]) for i in range(3)})
        p.update({f"Y{i + 1}": float(x[10 + i]) for i in range(3)})
        p["PHI0"] = float(math.remainder(n.Omega * float(tau0), 2 * math.pi))
        return p

    def netlist(self, x, tau0: float, dt: float, nsamples: int) -> str:
        """The netlist of a run from ``x`` at ``tau0`` recording ``nsamples`` states every ``dt`` (tau)."""
        if not (math.isfinite(dt) and dt > 0) or int(nsamples) < 1:
            raise ValueError(f"dt must be > 0 and nsamples >= 1, got dt={dt!r}, nsamples={nsamples!r}")
        t0 = self.norm.t0
        p = dict(self.overrides)
        p.update(self.state_params(x, tau0))
        p.update({"TSTEP": dt * t0, "TSTOP": int(nsamples) * dt * t0, "TMAX": self.tmax, "RELTOL": self.reltol})
        for name in ("abstol", "vntol", "chgtol"):
            if getattr(self, name) is not None:
                p[name.upper()] = getattr(self, name)
        return self.template.render(p, self.variants)

    def run(self, x, tau0: float, dt: float, nsamples: int) -> SpiceRun:
        """Run ngspice from ``x`` (13,) at ``tau0``: ``nsamples`` states, every ``dt`` tau after ``tau0``."""
        x = self.full_state(x)
        nsamples = int(nsamples)
        text = self.netlist(x, tau0, dt, nsamples)
        hint = (f" (settings: tmax={self.tmax:g} s, reltol={self.reltol:g}; variants {self.variants}; "
                f"elements changed: {self.overrides or 'none'})")
        timeout = self.timeout
        if timeout is None:
            timeout = TIMEOUT_BASE_S + TIMEOUT_PER_STEP_S * nsamples * dt * self.norm.t0 / self.tmax
        r = run_ngspice(text, files={"elements.lib": self.template.library}, timeout=timeout, hint=hint)
        names, data = read_wrdata(r.outputs["out.dat"])
        if tuple(names[1:]) != VECTORS:
            raise RuntimeError(f"the netlist wrote {names[1:]}, expected {VECTORS}: the template's wrdata "
                               "line and generator.VECTORS disagree")
        step = dt * self.norm.t0
        idx = np.rint(data[:, 0] / step).astype(np.int64)
        rows = {int(i): k for k, i in enumerate(idx) if 1 <= i <= nsamples}  # the last row of each index
        if len(rows) != nsamples:
            raise RuntimeError(f"ngspice returned {len(rows)} of the {nsamples} samples asked for")
        V = data[[rows[i] for i in range(1, nsamples + 1)], 1:]
        n = self.norm
        X = V.copy()
        X[:, 3:6] *= n.u_per_volt()
        X[:, 6] *= n.w_per_volt()
        t = float(tau0) + dt * np.arange(1, nsamples + 1)
        info = {"wall_s": r.wall_s, **r.stats, "samples": nsamples, "tau": nsamples * dt}
        return SpiceRun(t, X, info)


def run_many(gen: Generator, states, tau0: float, dt: float, nsamples: int, *,
             workers: int | None = None) -> list[SpiceRun]:
    """Independent runs of ``gen`` from each of ``states`` (k, 13 or 7), in parallel ngspice processes."""
    states = [np.asarray(s, dtype=float) for s in states]
    workers = workers or max(1, min(len(states), os.cpu_count() or 1))
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(lambda s: gen.run(s, tau0, dt, nsamples), states))
