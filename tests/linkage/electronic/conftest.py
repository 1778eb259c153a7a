"""Fixtures of the electronic twin's tests (the mark ``requires_ngspice`` is in spice_helpers.py)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def start():
    """A 7-state (theta, u, w) on the attractor of (27) at (30) (seed 0, 200 tau of transient)."""
    from linkage.electronic.convergence import start_state

    return start_state(0)
