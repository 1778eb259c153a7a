"""Fixtures of the sweep tests: a real local Dask cluster shared by the module, and the toy system's path."""

from __future__ import annotations

import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:  # sweep_toy must import here and in the workers (spawn copies sys.path)
    sys.path.insert(0, HERE)


@pytest.fixture(scope="module")
def client():
    """A distributed.Client of a real LocalCluster: 2 worker processes, 1 thread each."""
    from linkage.sweep.runner import local_cluster

    distributed = pytest.importorskip("distributed")
    with local_cluster(2) as cluster, distributed.Client(cluster) as c:
        yield c
