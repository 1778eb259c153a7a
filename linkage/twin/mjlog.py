"""MuJoCo's warnings routed into the errors the user sees, instead of MUJOCO_LOG.TXT in the current folder."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

_MJ_WARNINGS: list[str] = []


def _collect_mujoco_warning(msg: str) -> None:
    if len(_MJ_WARNINGS) < 100:
        _MJ_WARNINGS.append(str(msg).strip())


def capture_mujoco_warnings() -> list[str]:
    """The list (returned) that MuJoCo's warnings of this process go into from now on.

    Instead of its default handler, which prints them and appends them to ``MUJOCO_LOG.TXT`` in
    the current folder.

    The twin checks the engine's warning counters itself and raises a clear error, so the text
    is only added to that error (:func:`mujoco_warnings`). Idempotent; for worker processes.
    """
    import mujoco

    if mujoco.get_mju_user_warning() is not _collect_mujoco_warning:
        mujoco.set_mju_user_warning(_collect_mujoco_warning)
    return _MJ_WARNINGS


@contextlib.contextmanager
def mujoco_warnings(enabled: bool = True) -> Iterator[list[str]]:
    """A context in which MuJoCo's warnings go into the list yielded.

    See :func:`capture_mujoco_warnings`; the previous handler is restored on exit.
    ``enabled=False`` yields an empty list and does nothing (no import of mujoco).
    """
    if not enabled:
        yield []
        return
    import mujoco

    old = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(_collect_mujoco_warning)
    del _MJ_WARNINGS[:]
    try:
        yield _MJ_WARNINGS
    finally:
        mujoco.set_mju_user_warning(old)
