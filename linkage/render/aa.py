"""Cheap post-process anti-aliasing (an FXAA-like edge blend) of rendered frames, one numba kernel."""

from __future__ import annotations

import numba
import numpy as np

#: Local luma contrast (0..255) below which a pixel is left alone.
EDGE_THRESHOLD = 24.0
#: ... or, relative to the brightest neighbour, below this fraction.
EDGE_RELATIVE = 0.12


@numba.njit(cache=True)
def _edge_blend(src, dst, lum, thr, rel):
    h, w, _ = src.shape
    for y in range(h):
        for x in range(w):
            lum[y, x] = 0.299 * src[y, x, 0] + 0.587 * src[y, x, 1] + 0.114 * src[y, x, 2]
    dst[0, :, :] = src[0, :, :]
    dst[h - 1, :, :] = src[h - 1, :, :]
    for y in range(1, h - 1):
        dst[y, 0, :] = src[y, 0, :]
        dst[y, w - 1, :] = src[y, w - 1, :]
        for x in range(1, w - 1):
            lc = lum[y, x]
            ln = lum[y - 1, x]
            ls = lum[y + 1, x]
            lw = lum[y, x - 1]
            le = lum[y, x + 1]
            lo = min(lc, ln, ls, lw, le)
            hi = max(lc, ln, ls, lw, le)
            rng = hi - lo
            if rng < thr or rng < rel * hi:
                dst[y, x, 0] = src[y, x, 0]
                dst[y, x, 1] = src[y, x, 1]
                dst[y, x, 2] = src[y, x, 2]
                continue
            # sub-pixel amount: how far the centre sticks out of its neighbours' mean (smoothstep, <= 1/2)
            a = min(1.0, abs(0.25 * (ln + ls + lw + le) - lc) / rng)
            a = 0.5 * a * a * (3.0 - 2.0 * a)
            # blend across the edge: with the vertical neighbours on a horizontal edge, else horizontal
            if abs(ln + ls - 2.0 * lc) >= abs(lw + le - 2.0 * lc):
                for c in range(3):
                    s0 = np.float32(src[y, x, c])
                    v = s0 + a * (0.5 * (np.float32(src[y - 1, x, c]) + np.float32(src[y + 1, x, c])) - s0)
                    dst[y, x, c] = np.uint8(min(255.0, v + 0.5))
            else:
                for c in range(3):
                    s0 = np.float32(src[y, x, c])
                    v = s0 + a * (0.5 * (np.float32(src[y, x - 1, c]) + np.float32(src[y, x + 1, c])) - s0)
                    dst[y, x, c] = np.uint8(min(255.0, v + 0.5))


def edge_blend(img: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Anti-alias an RGB frame ``(h, w, 3)`` uint8: pixels on a luma edge are blended across it.

    Flat regions (local luma range below :data:`EDGE_THRESHOLD`, or :data:`EDGE_RELATIVE` of the
    brightest neighbour) are copied exactly; the border rows and columns are copied. Returns
    ``out`` (a new array if None).
    """
    if img.ndim != 3 or img.shape[2] != 3 or img.dtype != np.uint8:
        raise ValueError(f"img must be an (h, w, 3) uint8 array, got {img.shape} {img.dtype}")
    if min(img.shape[:2]) < 3:
        raise ValueError(f"img must be at least 3x3 pixels, got {img.shape[:2]}")
    src = np.ascontiguousarray(img)
    if out is None:
        out = np.empty_like(src)
    lum = np.empty(src.shape[:2], np.float32)
    _edge_blend(src, out, lum, np.float32(EDGE_THRESHOLD), np.float32(EDGE_RELATIVE))
    return out
