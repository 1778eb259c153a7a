"""Tests for the helpers behind the comparison figures."""

import numpy as np
import scipy.stats as sps

from linkage.compare.figures import _chunk_floor


def test_chunk_floor_brackets_the_sampling_distance_of_iid_chunks():
    rng = np.random.default_rng(3)
    x = rng.uniform(-1.0, 1.0, 40_000)
    lo, med, hi = _chunk_floor(x, 2_000)
    assert lo <= med <= hi
    # W1 between n iid samples and the law is O(n^-1/2): independent draws of that size land in the band
    d = [sps.wasserstein_distance(rng.uniform(-1.0, 1.0, 2_000), x) for _ in range(20)]
    assert lo < np.median(d) < hi
    assert 0.5 * np.median(d) < med < 2.0 * np.median(d)


def test_chunk_floor_sees_slow_mixing_and_refuses_short_series():
    rng = np.random.default_rng(4)
    slow = np.repeat(rng.uniform(-1.0, 1.0, 40), 1_000)      # 40 long plateaus: chunks far from the whole
    fast = rng.uniform(-1.0, 1.0, slow.size)
    assert _chunk_floor(slow, 2_000)[1] > 5 * _chunk_floor(fast, 2_000)[1]
    assert _chunk_floor(fast[:3_000], 2_000) is None
