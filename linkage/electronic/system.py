"""The electronic twin as a system of the project ("circuit-spice"): analysis.System without the tangent parts."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from linkage.catalog import COMMON, PARAMETERS
from linkage.electronic.elements import DEFAULT_VARIANTS, VARIANTS, element_values, elements_for
from linkage.electronic.generator import (
    RELTOL_DEFAULT,
    STATE_NAMES,
    TMAX_DEFAULT,
    Generator,
    SpiceRun,
)
from linkage.electronic.netlist import RUN_PARAMS, STATE_PARAMS, load_template
from linkage.electronic.ngspice import find_ngspice
from linkage.reduced import checks

#: Registry name of the electronic twin (its entry in linkage.catalog.SYSTEM_INFO).
NAME = "circuit-spice"
#: Most steps of ``tmax`` one ngspice process may take (about 17 minutes at 21 us each; the CLI's
#: ``--max-steps`` counts samples first): a longer run is split into calls.
MAX_SIMULATOR_STEPS = 5e7
#: Most samples one ngspice process may record (its text output is ~220 bytes per sample).
MAX_SAMPLES = 500_000
#: Default sampling interval (tau): ~6 samples per carrier period, 8 us at the nominal t0.
DT_DEFAULT = 0.05
#: Transient of (27) that puts the default initial state on its attractor (tau).
ATTRACTOR_TRANSIENT = 300.0
#: What the tangent methods say.
NO_TANGENT = ("circuit-spice has no tangent map: ngspice integrates the circuit and gives no derivatives. "
              "The largest Lyapunov exponent comes from the divergence of nearby runs: "
              "linkage.electronic.largest_exponent(system)")


class NoTangentMap(ValueError, NotImplementedError):
    """A tangent method was called on the electronic twin (a ValueError and a NotImplementedError)."""


class CircuitSpiceSystem:
    """The chaos generator simulated by ngspice, as an :class:`analysis.System` without tangent map.

    State (13,): ``STATE_NAMES`` = theta1..3 (VCO phases relative to the reference, rad), u1..3, w
    (the normalised units (25), as in (27)), x1..3, y1..3 (the demodulator's outputs, V). Time: tau
    of (25). ``advance``/``trajectory`` run one ngspice process each (``dt`` is the sampling
    interval; the simulator's own step is ``tmax``/``reltol``). States of 7 entries (a state of (27))
    are accepted and completed with the demodulator at rest.
    """

    name = NAME
    dim = 13
    phys_dim = 13
    autonomous = False
    state_names = STATE_NAMES
    #: No tangent map (``advance_tangent`` raises :class:`NoTangentMap`).
    has_tangent = False

    def __init__(self, generator: Generator, *, start: str = "attractor") -> None:
        if start not in ("attractor", "small"):
            raise ValueError(f"start must be 'attractor' or 'small', got {start!r}")
        self.generator = generator
        self.start = start
        eq = generator.equations
        self.params: dict[str, Any] = {
            "mu": eq["mu"], "nu": eq["nu"], "gamma": eq["gamma"], "Omega": eq["Omega"],
            **generator.variants, "tmax": generator.tmax, "reltol": generator.reltol, "start": start,
            "elements": dict(generator.overrides),
        }
        self.default_dt = DT_DEFAULT
        #: Counters of the last ngspice run (``SpiceRun.info``).
        self.last_run: dict[str, float] = {}

    def __repr__(self) -> str:
        p = self.params
        return (f"<CircuitSpiceSystem {NAME}(mu={p['mu']:.6g}, nu={p['nu']:.6g}, gamma={p['gamma']:.6g}, "
                f"Omega={p['Omega']:.6g}, opamp={p['opamp']}, nle={p['nle']}, tmax={p['tmax']:g}, "
                f"reltol={p['reltol']:g})>")

    # ------------------------------------------------------------------ analysis.System

    def initial_state(self, seed: int | None = None) -> np.ndarray:
        """A state (13,) deterministic in seed.

        (27)'s initial state (theta on the Schwarz surface, |u| = 0.01, w = sum cos theta), run
        through (27) for ATTRACTOR_TRANSIENT tau at this circuit's (26) values
        (``start="attractor"``, the default: ngspice would spend ~40 tau leaving the trivial
        equilibrium), or as it is (``start="small"``); the demodulator at rest.
        """
        from linkage.reduced import make_reduced

        p = self.params
        ref = make_reduced("circuit", mu=p["mu"], nu=p["nu"], gamma=p["gamma"], Omega=p["Omega"])
        x = ref.initial_state(seed)
        if self.start == "attractor":
            x = ref.advance(x, 0.0, ref.default_dt, round(ATTRACTOR_TRANSIENT / ref.default_dt))
        return self.generator.full_state(x)

    def run(self, x, t: float, dt: float, nsamples: int) -> SpiceRun:
        """One ngspice run: ``nsamples`` states every ``dt`` tau after ``(x, t)`` with its counters."""
        t = checks.step_args(t, dt, nsamples)
        self._check_size(float(dt) * int(nsamples), int(nsamples), "dt x nsamples")
        r = self.generator.run(self._state(x), t, float(dt), int(nsamples))
        self.last_run = r.info
        if not np.all(np.isfinite(r.X)):
            raise ValueError(f"{NAME}: the run from t={t} became non-finite")
        return r

    def advance(self, x, t: float, dt: float, nsteps: int) -> np.ndarray:
        """The state after ``nsteps * dt`` tau from ``x`` at ``t`` (one ngspice run)."""
        t = checks.step_args(t, dt, nsteps)
        self._check_size(float(dt) * int(nsteps), 1, "dt x nsteps")
        return self.run(x, t, float(dt) * int(nsteps), 1).X[-1]

    def trajectory(self, x, t: float, dt: float, nsamples: int, every: int) -> np.ndarray:
        """(nsamples, 13) states every ``every * dt`` tau after ``(x, t)``, in one ngspice run.

        Equal to repeated :meth:`advance` to the simulator's tolerance (each run restarts its
        integration history), not to round-off.
        """
        t = checks.step_args(t, dt, every)
        checks.step_args(t, dt, nsamples)
        self._check_size(float(dt) * int(every) * int(nsamples), int(nsamples), "dt x every x nsamples")
        return self.run(x, t, float(dt) * int(every), int(nsamples)).X

    def advance_tangent(self, x, t, dt, nsteps, V):
        """Not available: raises :class:`NoTangentMap` (see :func:`linkage.electronic.largest_exponent`)."""
        raise NoTangentMap(NO_TANGENT)

    def tangent_basis(self, x):
        """Not available: raises :class:`NoTangentMap`."""
        raise NoTangentMap(NO_TANGENT)

    def observe(self, X, t=None) -> dict[str, np.ndarray]:
        """Observables of states X (m, 13) (or one (13,)).

        As the circuit (27): ``W`` = sum u^2 / 2, ``G`` = sum cos theta, ``cos_theta1``,
        ``theta_dot1`` (= u1), ``u1``, ``w`` (theta: the VCO phases); from the demodulator:
        ``theta_demod1..3`` = arg(x_k + i y_k) in (-pi, pi], ``G_demod`` = sum cos theta_demod,
        ``cos_theta_demod1``, ``demod_radius1`` = |x_1 + i y_1| (V).
        """
        Xa = checks.state_rows(X, self.dim)
        u = Xa[:, 3:6]
        th_d = np.arctan2(Xa[:, 10:13], Xa[:, 7:10])
        out = {
            "W": 0.5 * np.einsum("ij,ij->i", u, u),
            "G": np.cos(Xa[:, :3]).sum(axis=1),
            "cos_theta1": np.cos(Xa[:, 0]),
            "theta_dot1": Xa[:, 3].copy(),
            "u1": Xa[:, 3].copy(),
            "w": Xa[:, 6].copy(),
            "G_demod": np.cos(th_d).sum(axis=1),
            "cos_theta_demod1": np.cos(th_d[:, 0]),
            "demod_radius1": np.hypot(Xa[:, 7], Xa[:, 10]),
        }
        for i in range(3):
            out[f"theta_demod{i + 1}"] = th_d[:, i].copy()
        return out

    # ------------------------------------------------------------------ helpers

    def _state(self, x) -> np.ndarray:
        """A checked copy of the state x, (13,) or (27)'s (7,) completed (TypeError/ValueError naming x)."""
        a = checks.state_array(x, ((13,), (7,)), "x",
                               f"{', '.join(STATE_NAMES)}; or the state of (27)")
        return self.generator.full_state(a)

    def _check_size(self, tau: float, nsamples: int, what: str) -> None:
        """ValueError naming ``what`` if one process would take too many steps of tmax or samples."""
        steps = tau * self.generator.norm.t0 / self.generator.tmax
        if not steps <= MAX_SIMULATOR_STEPS:
            raise ValueError(f"{what} = {tau:.3g} tau is {steps:.3g} steps of tmax = {self.generator.tmax:g} s "
                             f"in one ngspice process, more than {MAX_SIMULATOR_STEPS:.0e} (~17 minutes); "
                             "lower nsteps (or dt) and split the run into calls")
        if nsamples > MAX_SAMPLES:
            raise ValueError(f"nsamples = {nsamples} samples in one ngspice process, more than {MAX_SAMPLES}; "
                             "split the run into calls")


#: The keywords of make_circuit_spice besides the netlist's element names.
OPTIONS = ("mu", "nu", "gamma", "Omega", "opamp", "nle", "tmax", "reltol", "abstol", "vntol", "chgtol",
           "timeout", "start")


def make_circuit_spice(**params: Any) -> CircuitSpiceSystem:
    """Build the electronic twin ("circuit-spice").

    Keywords (all optional; None means the default):

    - ``mu``, ``nu``, ``gamma``, ``Omega``: the parameters of (27) to build, by inverting (26) on
      the nominal elements (mu: R1 = R4 = R7; nu: the diodes' IS, N (``nle="poly"``: BETA); gamma:
      R16; Omega: F5 and V4). Default: the nominal elements, i.e. (30).
    - element values by their netlist names (SI; ``R1=2500``, ``C4=1.6e-9``, ``TEMP=30``, ...;
      see models/chaos_generator/README.md); not together with the (27) parameter they set.
    - ``opamp``: ``"ideal"`` (default) or ``"1pole"``; ``nle``: ``"pair"`` (default, two diodes)
      or ``"poly"`` (alpha U + beta U^3).
    - ``tmax`` (s, default 1e-6), ``reltol`` (default 1e-3), ``abstol``, ``vntol``, ``chgtol``:
      ngspice's settings; ``timeout`` (s per ngspice process); ``start``: ``"attractor"``
      (default) or ``"small"`` (see :meth:`CircuitSpiceSystem.initial_state`).

    Raises :class:`linkage.electronic.NgspiceNotFound` (one line: how to install it) without
    ngspice, ``TypeError`` for an unknown keyword and ``ValueError`` for a bad value.
    """
    find_ngspice()
    given = {k: v for k, v in params.items() if v is not None}
    foreign = sorted(k for k in given if k in (*COMMON, "torque", "regularizer") and k not in OPTIONS)
    if foreign:
        what = "; ".join(f"{k} ({PARAMETERS[k].help})" if k in PARAMETERS else k for k in foreign)
        raise TypeError(f"{NAME} does not take {what}: it takes mu, nu, gamma, Omega (through (26)), "
                        "the netlist's elements by name and the settings opamp, nle, tmax, reltol, ...")
    tpl = load_template()
    names = set(tpl.element_names) | {"TEMP"}
    elements = {k.upper(): v for k, v in given.items() if k not in OPTIONS}
    unknown = sorted(k for k in elements if k not in names)
    if unknown:
        hint = ""
        if set(unknown) & set(STATE_PARAMS) | set(unknown) & set(RUN_PARAMS):
            hint = " (the state and the run are set by advance/trajectory and the settings tmax, reltol)"
        raise TypeError(f"{NAME}: unknown parameter(s) {', '.join(unknown)}{hint}; it takes "
                        f"{', '.join(OPTIONS)} and the netlist's element names "
                        f"({', '.join(tpl.element_names)}, TEMP)")
    for k, v in elements.items():
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not math.isfinite(v):
            raise ValueError(f"{NAME}: element {k} must be a finite number (SI units), got {v!r}")
        elements[k] = float(v)
    variants = dict(DEFAULT_VARIANTS)
    for kind in VARIANTS:
        if kind in given:
            if given[kind] not in VARIANTS[kind]:
                raise ValueError(f"{NAME}: {kind} must be one of {', '.join(VARIANTS[kind])}, got {given[kind]!r}")
            variants[kind] = given[kind]
    targets = {k: given[k] for k in ("mu", "nu", "gamma", "Omega") if k in given}
    for k, v in targets.items():
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise TypeError(f"{NAME}: {k} must be a real number, got {v!r}")
    if targets:
        base = element_values(**elements)
        derived = elements_for(base, nle=variants["nle"], **{k: float(v) for k, v in targets.items()})
        clash = sorted(set(derived) & set(elements))
        if clash:
            raise TypeError(f"{NAME}: {', '.join(targets)} set(s) the element(s) {', '.join(clash)}: give "
                            "one or the other")
        elements.update(derived)
    gen = Generator(overrides=elements, variants=variants, tmax=float(given.get("tmax", TMAX_DEFAULT)),
                    reltol=float(given.get("reltol", RELTOL_DEFAULT)), abstol=given.get("abstol"),
                    vntol=given.get("vntol"), chgtol=given.get("chgtol"), timeout=given.get("timeout"))
    return CircuitSpiceSystem(gen, start=given.get("start", "attractor"))
