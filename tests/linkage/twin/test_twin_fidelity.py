"""Constraint fidelity of the twin: closure residual, exact closure F(theta), and the energy law W -> mu/(2 nu)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from linkage.twin import make_twin
from linkage.twin.study import rod_energy_bound

DT = 1e-3


def _moving(s, speed: float) -> np.ndarray:
    x = s.initial_state(2)
    return s.project(np.concatenate([x[:3], x[3:] * (speed / np.linalg.norm(x[3:]))]))


def _closure_run(steps: int, every: int) -> dict[str, np.ndarray]:
    s = make_twin(torque="self", mu=0.06, nu=1.5)
    X = s.trajectory(_moving(s, 0.35), 0.0, DT, steps // every, every)
    return s.observe(X)


def _energy_tolerance(s, gap_max: float, W_star: float) -> float:
    """|W / W* - 1| allowed on the attractor of law (15).

    The engine drives the mechanism's total kinetic energy E = W (1 + e), e the rods' share
    (0 <= e <= e_max = rod_energy_bound, O(rod_mass r^2)); (15) makes E relax to the fixed point
    at rate 2 mu while e fluctuates with the motion, so W / W* - 1 stays within about e_max. The soft
    closure exchanges at most f_max * 2 gap_max R with the motion, f_max ~ I |theta_dot|^2 / r the
    rod force that bends the disk paths: a relative W error of 2 f_max gap_max R / W*.
    """
    inertia = s.p.disk_inertia
    f_max = inertia * (2 * W_star / inertia) / s.p.r
    return rod_energy_bound(s, nsamples=60) + 2 * f_max * gap_max * s.p.R / W_star


def test_closure_residual_short_run():
    o = _closure_run(30_000, 50)
    assert o["residual"].max() <= 1e-7  # the default's target (1e-7 R)
    assert np.abs(o["F"]).max() <= 1e-7
    assert o["residual"].max() > 1e-12  # a soft closure: the residual is measured, not zero


def _energy_law(T_skip: float, T_watch: float) -> tuple[float, float]:
    mu, nu = 0.12, 1.5
    W_star = mu / (2 * nu)
    s = make_twin(torque="energy", mu=mu, nu=nu)
    x = _moving(s, math.sqrt(2 * 1.01 * W_star))  # 1 % above the fixed point
    x = s.advance(x, 0.0, DT, round(T_skip / DT))
    X = s.trajectory(x, T_skip, DT, round(T_watch / 0.05), 50)
    o = s.observe(X)
    dev = float(np.abs(o["W"] / W_star - 1).max())
    # what is left of the 1 % start after T_skip at the rate 2 mu of eq. (17)
    tol = _energy_tolerance(s, float(o["residual"].max()), W_star) + 0.01 * math.exp(-2 * mu * T_skip)
    return dev, tol


def test_energy_law_short_run():
    dev, tol = _energy_law(40.0, 15.0)
    assert dev <= tol, (dev, tol)
    assert tol < 1e-3  # the bound is tight enough to mean something


@pytest.mark.slow
def test_closure_residual_million_steps():
    o = _closure_run(1_000_000, 100)
    assert o["residual"].max() <= 1e-7
    assert np.abs(o["F"]).max() <= 1e-7


@pytest.mark.slow
def test_energy_law_million_steps():
    dev, tol = _energy_law(100.0, 900.0)
    assert dev <= tol, (dev, tol)
