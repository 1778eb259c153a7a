"""The edge-blend anti-aliasing kernel against a slow numpy reference, and its properties."""

from __future__ import annotations

import numpy as np
import pytest

from linkage.render import aa


def _reference(img: np.ndarray) -> np.ndarray:
    """Per-pixel Python/numpy transcription of the kernel's rule (slow)."""
    src = img.astype(np.float32)
    lum = (0.299 * src[..., 0] + 0.587 * src[..., 1] + 0.114 * src[..., 2]).astype(np.float32)
    out = img.copy()
    h, w = lum.shape
    for y in range(1, h - 1):
        for x in range(1, w - 1):
            c, n, s, wl, e = lum[y, x], lum[y - 1, x], lum[y + 1, x], lum[y, x - 1], lum[y, x + 1]
            lo, hi = min(c, n, s, wl, e), max(c, n, s, wl, e)
            rng = hi - lo
            if rng < aa.EDGE_THRESHOLD or rng < np.float32(aa.EDGE_RELATIVE) * hi:
                continue
            a = min(1.0, abs(0.25 * (n + s + wl + e) - c) / rng)
            a = 0.5 * a * a * (3.0 - 2.0 * a)
            if abs(n + s - 2 * c) >= abs(wl + e - 2 * c):
                nb = 0.5 * (src[y - 1, x] + src[y + 1, x])
            else:
                nb = 0.5 * (src[y, x - 1] + src[y, x + 1])
            out[y, x] = np.minimum(255.0, src[y, x] + a * (nb - src[y, x]) + 0.5).astype(np.uint8)
    return out


def test_kernel_matches_the_reference():
    rng = np.random.default_rng(3)
    img = np.full((24, 31, 3), 40, np.uint8)
    img[5:15, 8:20] = (230, 200, 30)  # a hard-edged block ...
    yy, xx = np.mgrid[:24, :31]
    img[(yy - 12) ** 2 + (xx - 22) ** 2 < 30] = (20, 90, 250)  # ... a jagged disk ...
    img[rng.random((24, 31)) < 0.05] = 255  # ... and isolated bright pixels
    got = aa.edge_blend(img)
    ref = _reference(img)
    assert np.abs(got.astype(int) - ref.astype(int)).max() <= 1  # float rounding only
    assert (got != img).any()


def test_flat_images_and_borders_are_untouched():
    img = np.full((10, 12, 3), 128, np.uint8)
    assert np.array_equal(aa.edge_blend(img), img)
    rng = np.random.default_rng(0)
    noisy = rng.integers(0, 256, (10, 12, 3), dtype=np.uint8)
    out = aa.edge_blend(noisy)
    assert np.array_equal(out[[0, -1]], noisy[[0, -1]]) and np.array_equal(out[:, [0, -1]], noisy[:, [0, -1]])


def test_blend_stays_between_the_neighbours():
    # a single-pixel step: the blended value lies between the two sides, never outside
    img = np.zeros((9, 9, 3), np.uint8)
    img[:, 5:] = 200
    img[4, 4] = 200  # a jag
    out = aa.edge_blend(img).astype(int)
    assert out.min() >= 0 and out.max() <= 200
    assert 0 < out[4, 4, 0] < 200  # the jag is softened towards its vertical neighbours
    assert np.array_equal(out[:, :3], np.zeros((9, 3, 3), int))  # far from the edge: unchanged


def test_bad_input():
    with pytest.raises(ValueError, match="uint8"):
        aa.edge_blend(np.zeros((8, 8, 3), np.float32))
    with pytest.raises(ValueError, match="3x3"):
        aa.edge_blend(np.zeros((2, 8, 3), np.uint8))
