"""2-D overlays: layout arithmetic, the Schwarz-surface mesh, the trajectory panel and the text."""

from __future__ import annotations

import math

import numpy as np
import pytest

from linkage.render.overlay import Layout, Overlay, SchwarzPanel, schwarz_mesh, wrap_angles


@pytest.mark.parametrize(("w", "h"), [(640, 480), (320, 240), (1280, 720), (480, 640), (96, 64)])
@pytest.mark.parametrize("panel", [True, False])
def test_layout_partitions_the_frame(w, h, panel):
    L = Layout(w, h, panel)
    assert L.view_w + L.panel_w == w
    assert L.view_w % 2 == 0 and L.panel_w % 2 == 0
    assert (L.panel_w > 0) == panel
    assert 0 <= L.schwarz <= L.panel_w and L.schwarz <= h
    if L.schwarz:
        assert L.schwarz + L.text_h <= h


def test_schwarz_mesh_lies_on_and_covers_the_surface():
    n = 41
    patches = schwarz_mesh(n)
    pts = np.concatenate([np.column_stack([X.ravel(), Y.ravel(), Z.ravel()]) for X, Y, Z in patches])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    assert np.abs(np.cos(pts).sum(axis=1)).max() < 1e-12
    assert np.all(np.abs(pts) <= math.pi + 1e-12)
    # every point of the surface is near a mesh point (no holes): random surface points
    rng = np.random.default_rng(7)
    a = rng.uniform(-math.pi, math.pi, (4000, 2))
    s = -(np.cos(a[:, 0]) + np.cos(a[:, 1]))
    ok = np.abs(s) <= 1
    q = np.column_stack([a[ok], rng.choice([-1, 1], ok.sum()) * np.arccos(s[ok])])[:400]
    perm = rng.permuted(np.tile([0, 1, 2], (len(q), 1)), axis=1)  # any coordinate may be the solved one
    q = np.take_along_axis(q, perm, axis=1)
    h = 2 * math.pi / (n - 1)
    d = np.sqrt(((q[:, None, :] - pts[None, ::3, :]) ** 2).sum(-1)).min(axis=1)
    assert d.max() < 2.5 * h, f"surface point farther than {d.max():.3f} from the mesh (grid {h:.3f})"


def test_wrap_angles():
    th = np.array([[-7.0, 0.0, 3.5], [math.pi, -math.pi, 100.0]])
    w = wrap_angles(th)
    assert np.all(w >= -math.pi) and np.all(w < math.pi)
    assert np.allclose(np.cos(w), np.cos(th)) and np.allclose(np.sin(w), np.sin(th))


@pytest.fixture(scope="module")
def panel() -> SchwarzPanel:
    return SchwarzPanel(160, 0.0, 10.0)


def test_projection_of_the_cube_stays_in_the_panel(panel):
    c = np.array([[x, y, z] for x in (-math.pi, math.pi) for y in (-math.pi, math.pi)
                  for z in (-math.pi, math.pi)])
    px = panel.project(c)
    assert np.all(px >= 0) and np.all(px < panel.size)
    centre = panel.project(np.zeros((1, 3)))[0]
    assert np.all(np.abs(centre - px.mean(axis=0)) < 2.0)  # affine on a symmetric set, to perspective


def test_trajectory_is_drawn_and_not_across_the_wrap():
    p = SchwarzPanel(160, 0.0, 3.0)
    base = p.image().astype(int)
    assert p.image().shape == (160, 160, 3)
    # a short segment in the middle of the cube
    p.add(np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]), np.array([0.0, 1.0]))
    img = p.image().astype(int)
    mid = np.round(p.project(np.zeros((1, 3)))[0]).astype(int)
    assert np.abs(img - base).sum(axis=-1)[mid[1] - 1:mid[1] + 2, mid[0] - 1:mid[0] + 2].max() > 0
    # a step across theta1 = +-pi must not draw the long chord through the cube
    q = SchwarzPanel(160, 0.0, 3.0)
    q.add(np.array([[math.pi - 0.01, 0.0, 0.0], [math.pi + 0.01, 0.0, 0.0]]), np.array([0.0, 1.0]))
    before_dot = q._img.copy()
    chord_mid = np.round(q.project(np.zeros((1, 3)))[0]).astype(int)
    diff = np.abs(np.asarray(before_dot).astype(int) - base).sum(axis=-1)
    assert diff[chord_mid[1] - 2:chord_mid[1] + 3, chord_mid[0] - 2:chord_mid[0] + 3].max() == 0
    assert q.npoints == 2


def test_text_overlay_and_panel_compose():
    for panel in (False, True):
        L = Layout(320, 240, panel)
        ov = Overlay(L, header="twin\nμ=0.1", t_start=0.0, t_end=1.0)
        view = np.full((240, L.view_w, 3), 200, np.uint8)
        f = ov.compose(view, 1.25, 0.04, [0.1, -0.2, 0.3], np.zeros((1, 3)), np.array([0.0]))
        assert f.shape == (240, 320, 3) and f.dtype == np.uint8
        # the text is at the top right of the view (overlay) or the top left of the panel, and the
        # rest of the view is untouched
        x0 = 220 if not panel else L.view_w
        assert f[:100, x0:x0 + 100].std() > 10
        assert np.all(f[200:, : L.view_w // 2] == 200)
        assert np.all(f[:, :40] == 200)
        with pytest.raises(ValueError, match="view must be"):
            ov.compose(view[:, :-2], 0.0, 0.0, [0, 0, 0])
