"""Python reference implementations of the torque laws on the twin (for tests and benchmarks only)."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import mujoco
import numpy as np

from linkage.twin import state as st


def law_torque(torque: str, mu: float, nu: float, w: np.ndarray) -> np.ndarray:
    """Torques (..., 3) of law (15) ``energy``, (18) ``self`` or ``none`` at angular velocities w (..., 3)."""
    w = np.asarray(w, dtype=float)
    if torque == "energy":
        return (mu - nu * np.sum(w * w, axis=-1, keepdims=True)) * w
    if torque == "self":
        return (mu - nu * w * w) * w
    if torque == "none":
        return np.zeros_like(w)
    raise ValueError(f"torque must be one of none, energy, self, got {torque!r}")


def python_loop(model: mujoco.MjModel, data: mujoco.MjData, nstep: int, torque: str, mu: float,
                nu: float) -> None:
    """Step ``nstep`` times with the law written into ``qfrc_applied`` from Python before every step.

    A controller outside the engine: the torque is held over the step (with RK4, not re-evaluated
    at its stages). ``model`` should carry no law of its own (torque ``none`` or damper disabled).
    """
    dofs = st.THETA_IDX
    for _ in range(nstep):
        data.qfrc_applied[dofs] = law_torque(torque, mu, nu, data.qvel[dofs])
        mujoco.mj_step(model, data)


@contextlib.contextmanager
def passive_callback(torque: str, mu: float, nu: float) -> Iterator[None]:
    """Install the law as a Python ``mjcb_passive`` callback (adds it to ``qfrc_passive`` at every
    force evaluation, RK4 stages included); restores the previous callback on exit. Global: use only
    in a test or a benchmark, with a model that carries no law of its own.
    """
    dofs = st.THETA_IDX

    def cb(m: mujoco.MjModel, d: mujoco.MjData) -> None:
        d.qfrc_passive[dofs] += law_torque(torque, mu, nu, d.qvel[dofs])

    old = mujoco.get_mjcb_passive()
    mujoco.set_mjcb_passive(cb)
    try:
        yield
    finally:
        mujoco.set_mjcb_passive(old)
