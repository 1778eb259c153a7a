"""Lyapunov spectra by Benettin's QR method: full or partial, physical or unrestricted, with error bars."""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from analysis.fast import CHUNK, fast_qr, log_diagonal, run_qr
from analysis.system import System, check_step, check_system, settle
from analysis.tangent import LyapunovStepper, check_duration, check_interval


@dataclasses.dataclass
class LyapunovResult:
    """A Lyapunov spectrum with its error bars and convergence record.

    Attributes
    ----------
    exponents : (k,) exponents in descending order of the Benettin frame (1/time units); the mean of
        the segment estimates (equal to the estimate over the whole run). ``-inf`` for a direction
        the tangent map annihilates exactly (e.g. a constrained system whose tangent map includes
        the projection, seen with ``physical=False``).
    stderr : (k,) standard error of the mean over the ``nseg`` independent consecutive segments
        (std with ddof=1 over sqrt(nseg)); NaN if fewer than 2 segments finished.
    segments : (nseg, k) the exponents estimated on each segment alone.
    running_t : (m,) times since the start of averaging; running : (m, k) the cumulative estimates
        at those times (convergence diagnostics).
    physical : True if restricted to the physical tangent space (``tangent_basis``).
    T : averaging time actually used (whole intervals); dt, ortho_every : step and interval.
    transient, tangent_transient : state-only and tangent-alignment time discarded first.
    mean_divergence : time average of ``system.divergence`` (trapezoidal rule on the interval
        ends; None if the system has none); equals ``exponents.sum()`` for the full spectrum of a flow.
    wall_s : wall-clock seconds. complete : False if interrupted (Ctrl-C) before the end.
    x_final : (n,) the state at the end. seed, params, system : provenance.
    """

    exponents: np.ndarray
    stderr: np.ndarray
    segments: np.ndarray
    running_t: np.ndarray
    running: np.ndarray
    physical: bool
    T: float
    dt: float
    ortho_every: int
    transient: float
    tangent_transient: float
    mean_divergence: float | None
    wall_s: float
    complete: bool
    x_final: np.ndarray
    seed: int | None
    system: str
    params: dict[str, Any]

    def summary(self) -> dict[str, Any]:
        """The JSON fields of ``linkage lyapunov --json`` (plus a few extras)."""
        return {
            "exponents": self.exponents, "stderr": self.stderr, "physical": self.physical,
            "T": self.T, "dt": self.dt, "wall_s": self.wall_s, "ortho_every": self.ortho_every,
            "nseg": len(self.segments), "transient": self.transient,
            "tangent_transient": self.tangent_transient, "sum": float(np.sum(self.exponents)),
            "mean_divergence": self.mean_divergence, "complete": self.complete,
            "system": self.system, "params": self.params, "seed": self.seed,
        }


def lyapunov_spectrum(
    system: System,
    x0: np.ndarray | None = None,
    *,
    dt: float,
    T: float,
    k: int | None = None,
    transient: float = 0.0,
    tangent_transient: float | None = None,
    ortho_every: int = 10,
    physical: bool = True,
    nseg: int = 10,
    record_every: int | None = None,
    t0: float = 0.0,
    seed: int | None = 0,
    progress: Callable[[int, int], None] | None = None,
) -> LyapunovResult:
    """The ``k`` leading Lyapunov exponents of ``system`` by Benettin's method with QR.

    Parameters
    ----------
    x0 : (n,) initial state (``None``: ``system.initial_state(seed)``).
    dt : step (time units). T : averaging time (time units), split into ``nseg`` equal segments.
    k : number of exponents (default: all p physical ones, or all n with ``physical=False``).
    transient : time integrated first with ``advance`` only (state onto the attractor).
    tangent_transient : time for the random frame to align, not averaged
        (default ``min(0.05 T, 100)``).
    ortho_every : steps between QR re-orthonormalisations (one ``advance_tangent`` call each).
    physical : restrict to the physical tangent space (re-projected onto ``tangent_basis`` at every
        re-orthonormalisation); ``False`` gives the unrestricted spectrum of the n-dim state.
    nseg : number of consecutive segments for the error bars (>= 2 for a finite ``stderr``).
    record_every : intervals between running estimates (default: about 200 records).
    seed : seeds the initial state and the initial random frame (same seed, same numbers).
    progress : optional callback ``progress(done_intervals, total_intervals)``.

    A system with the compiled loop ``tangent_qr`` (the reduced systems) runs it in chunks of
    intervals (:mod:`analysis.fast`), with the same frame, orbit and averages as the generic loop
    of ``advance_tangent`` calls (equal to round-off over times where that stays below the error bars).
    """
    system = check_system(system)
    check_interval("ortho_every", ortho_every)
    check_step(dt, ortho_every)
    T = check_duration("T", T, positive=True)
    transient = check_duration("transient", transient)
    if tangent_transient is None:
        tangent_transient = min(0.05 * T, 100.0)
    tangent_transient = check_duration("tangent_transient", tangent_transient)
    if not (isinstance(nseg, (int, np.integer)) and nseg >= 1):
        raise ValueError(f"nseg must be a positive int (segments for the error bars), got {nseg!r}")
    tau = dt * ortho_every
    per_seg = round(T / (nseg * tau))
    if per_seg < 1:
        raise ValueError(f"T = {T:g} is shorter than nseg = {nseg} intervals of dt*ortho_every = {tau:g}; "
                         "increase T or decrease nseg/ortho_every")
    total = per_seg * nseg
    if record_every is None:
        record_every = max(1, total // 200)
    t_start = time.perf_counter()

    x, t, n_tr = settle(system, x0, seed, t0, transient, dt)
    st = LyapunovStepper(system, x, dt=dt, ortho_every=ortho_every, k=k, physical=physical, t0=t,
                         seed=seed)
    fn = fast_qr(system)
    if fn is not None:
        return _fast_spectrum(fn, system, st, tangent_transient=float(tangent_transient), nseg=nseg,
                              per_seg=per_seg, record_every=record_every, progress=progress,
                              t_start=t_start, transient=n_tr * dt, seed=seed)
    st.run(round(tangent_transient / tau))
    st.reset()

    div = getattr(system, "divergence", None)
    div_sum, div_n = 0.0, 0
    d0 = float(div(st.x, st.t)) if div is not None else 0.0
    seg = np.full((nseg, st.k), np.nan)
    rec_t: list[float] = []
    rec: list[np.ndarray] = []
    done = 0
    complete = True
    try:
        for s in range(nseg):
            acc = np.zeros(st.k)
            for _ in range(per_seg):
                acc += st.step()
                if div is not None:  # trapezoidal average over the interval
                    d1 = float(div(st.x, st.t))
                    div_sum += 0.5 * (d0 + d1)
                    div_n += 1
                    d0 = d1
                done += 1
                if done % record_every == 0:
                    rec_t.append(st.elapsed)
                    rec.append(st.exponents.copy())
                if progress is not None and (done % 256 == 0 or done == total):
                    progress(done, total)
            seg[s] = acc / (per_seg * tau)
    except KeyboardInterrupt:
        complete = False
    # a segment is finished when every exponent was computed (NaN: not reached); -inf is a value,
    # the exponent of a direction the projection annihilates (full space of a constrained system)
    finished = seg[~np.isnan(seg).any(axis=1)]
    if len(finished) == 0:
        exps = st.exponents
    else:
        exps = finished.mean(axis=0)
    with np.errstate(invalid="ignore"):  # -inf exponents (annihilated directions) have no error bar
        stderr = (finished.std(axis=0, ddof=1) / math.sqrt(len(finished)) if len(finished) >= 2
                  else np.full(st.k, np.nan))
    return LyapunovResult(
        exponents=exps, stderr=stderr, segments=finished,
        running_t=np.array(rec_t), running=np.array(rec).reshape(len(rec), st.k),
        physical=st.physical, T=len(finished) * per_seg * tau, dt=float(dt),
        ortho_every=int(ortho_every), transient=n_tr * dt, tangent_transient=float(tangent_transient),
        mean_divergence=(div_sum / div_n if div_n else None), wall_s=time.perf_counter() - t_start,
        complete=complete, x_final=st.x.copy(), seed=seed, system=getattr(system, "name", "?"),
        params=dict(getattr(system, "params", {})),
    )


def _fast_spectrum(fn, system: System, st: LyapunovStepper, *, tangent_transient: float, nseg: int,
                   per_seg: int, record_every: int, progress, t_start: float, transient: float,
                   seed: int | None) -> LyapunovResult:
    """:func:`lyapunov_spectrum` through the system's compiled ``tangent_qr`` (frame in state coordinates)."""
    tau, dt, every, kk = st.tau, st.dt, st.ortho_every, st.k
    x, t = st.x, st.t
    V = st.vectors.copy()
    n_tt = round(tangent_transient / tau)
    if n_tt:
        x, V, _R, _d = run_qr(fn, x, t, dt, every, n_tt, V, st.physical)
        t += n_tt * tau
    has_div = getattr(system, "divergence", None) is not None
    d0 = float(system.divergence(x, t)) if has_div else 0.0
    div_sum, div_n = 0.0, 0
    total = per_seg * nseg
    seg = np.full((nseg, kk), np.nan)
    rec_t: list[float] = []
    rec: list[np.ndarray] = []
    log_sum = np.zeros(kk)
    done = 0
    complete = True
    try:
        for s in range(nseg):
            acc = np.zeros(kk)
            left = per_seg
            while left:  # chunks of whole calls; the records are read off each chunk's logs
                m = min(left, CHUNK)
                x, V, R, dv = run_qr(fn, x, t, dt, every, m, V, st.physical)
                t += m * tau
                logs = log_diagonal(R)
                acc += logs.sum(axis=0)
                if has_div:  # trapezoidal average over each interval, as the generic loop
                    div_sum += 0.5 * (d0 + float(dv[-1])) + float(dv[:-1].sum())
                    div_n += m
                    d0 = float(dv[-1])
                first = record_every - done % record_every  # 1-based index of the first record
                if first <= m:
                    cum = log_sum + np.cumsum(logs, axis=0)
                    for i in range(first - 1, m, record_every):
                        rec_t.append((done + i + 1) * tau)
                        rec.append(cum[i] / ((done + i + 1) * tau))
                log_sum += logs.sum(axis=0)
                done += m
                left -= m
                if progress is not None:
                    progress(done, total)
            seg[s] = acc / (per_seg * tau)
    except KeyboardInterrupt:
        complete = False
    finished = seg[~np.isnan(seg).any(axis=1)]
    exps = finished.mean(axis=0) if len(finished) else (log_sum / (done * tau) if done else
                                                         np.full(kk, np.nan))
    with np.errstate(invalid="ignore"):
        stderr = (finished.std(axis=0, ddof=1) / math.sqrt(len(finished)) if len(finished) >= 2
                  else np.full(kk, np.nan))
    return LyapunovResult(
        exponents=exps, stderr=stderr, segments=finished,
        running_t=np.array(rec_t), running=np.array(rec).reshape(len(rec), kk),
        physical=st.physical, T=len(finished) * per_seg * tau, dt=float(dt), ortho_every=int(every),
        transient=transient, tangent_transient=float(tangent_transient),
        mean_divergence=(div_sum / div_n if div_n else None), wall_s=time.perf_counter() - t_start,
        complete=complete, x_final=np.asarray(x, dtype=float).copy(), seed=seed,
        system=getattr(system, "name", "?"), params=dict(getattr(system, "params", {})),
    )
