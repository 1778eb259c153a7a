"""Helpers of the electronic twin's tests: the mark of a test that runs ngspice.

A module of its own (not ``conftest``): the test folders have no ``__init__.py``, so every
``conftest`` is imported under the same name and ``from conftest import ...`` could find another
folder's when several folders are collected together.
"""

from __future__ import annotations

import pytest

from linkage.electronic import INSTALL_HINT, have_ngspice

#: Marks a test that runs ngspice; without it the test is skipped with the install hint.
requires_ngspice = pytest.mark.skipif(not have_ngspice(), reason=INSTALL_HINT)
