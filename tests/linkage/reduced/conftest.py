"""Fixtures of the tests of linkage.reduced."""

from __future__ import annotations

import pytest
from reduced_helpers import ALL, IDS

from linkage.reduced import make_reduced


@pytest.fixture(params=ALL, ids=IDS)
def system(request):
    """Each reduced system (and torque law) in turn."""
    name, kw = request.param
    return make_reduced(name, **kw)
