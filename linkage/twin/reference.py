"""Python reference implementations of the torque laws on the twin (for tests and benchmarks only)."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import mujoco
import numpy as np

from linkage.catalog import check_torque
from linkage.reduced.torque import torques
from linkage.twin import state as st


def law_torque(torque: str, mu: float, nu: float, w: np.ndarray) -> np.ndarray:
    """Torques (..., 3) of the law ``torque`` (a name of :data:`linkage.catalog.LAWS`) at angular velocities w (..., 3).

    The numpy definition of :func:`linkage.reduced.torque.torques` (the one the reduced systems'
    observables use), so that the twin's tests compare the engine with the laws as the project
    defines them, not with a second copy of the formulas. An unknown name raises the catalog's
    ``ValueError`` (:func:`linkage.catalog.check_torque`).
    """
    name = check_torque(torque)
    w = np.asarray(w, dtype=float)
    return torques(name, mu, nu, w.reshape(-1, 3)).reshape(w.shape)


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
    """The law installed as a Python ``mjcb_passive`` callback while the context lasts.

    It adds the law to ``qfrc_passive`` at every force evaluation (RK4 stages included) and
    restores the previous callback on exit. Global: use only in a test or a benchmark, with a model
    that carries no law of its own.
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
