"""2-D overlays of the video: the text panel (t, W, angular velocities) and the growing (θ1, θ2, θ3) panel."""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * math.pi


def _disk_colours() -> tuple[tuple[float, float, float], ...]:
    from linkage.twin.builder import MATERIALS, ROD_MATERIALS

    return tuple(tuple(float(c) for c in MATERIALS[name][:3]) for name in ROD_MATERIALS)


#: Colours of disks 1, 2, 3 (RGB 0..1), shared by the 3-D scene and the panels: the model's
#: materials rod1..rod3 (:data:`linkage.twin.builder.MATERIALS`, matplotlib's tab:blue,
#: tab:orange, tab:green), the colours of the disks in every figure of the project.
DISK_COLOURS = _disk_colours()
PANEL_BG = (18, 20, 26)
TEXT_FG = (235, 235, 235)
TEXT_DIM = (160, 165, 175)


@functools.lru_cache(maxsize=16)
def font(size: int):
    """DejaVu Sans (shipped with matplotlib) at ``size`` pixels, PIL's default font as fallback."""
    from PIL import ImageFont

    try:
        from matplotlib import font_manager

        return ImageFont.truetype(font_manager.findfont("DejaVu Sans"), size)
    except Exception:  # pragma: no cover - matplotlib is a dependency
        return ImageFont.load_default()


def _rgb255(c: Sequence[float]) -> tuple[int, int, int]:
    return tuple(round(255 * v) for v in c[:3])  # type: ignore[return-value]


def text_colour(k: int) -> tuple[int, int, int]:
    """Disk ``k``'s colour (0, 1, 2) for text on the dark panel: the same hue, lightened by a quarter."""
    return _rgb255([c + (1.0 - c) * 0.25 for c in DISK_COLOURS[k]])


@dataclass(frozen=True)
class Layout:
    """Where things go in a ``width`` x ``height`` video frame (pixels).

    With ``panel`` the frame is the 3-D view (``view_w`` x ``height``, left) and a side panel
    (``panel_w`` x ``height``, right) holding the text and the Schwarz-surface plot (``schwarz``,
    its square side in pixels, 0 if it does not fit). Without it the view fills the frame and the
    text is drawn over its top-left corner.
    """

    width: int
    height: int
    panel: bool

    @property
    def panel_w(self) -> int:
        """Width of the side panel in pixels (even; 0 without a panel)."""
        if not self.panel:
            return 0
        w = round(0.4 * self.width)
        w = max(min(w, self.height, self.width // 2), 2)
        return w - (w % 2)

    @property
    def view_w(self) -> int:
        """Width of the 3-D view in pixels: the frame's width less the side panel's."""
        return self.width - self.panel_w

    @property
    def line_h(self) -> int:
        """Height of a line of text in pixels (a 26th of the frame's height, at least 10)."""
        return max(10, round(self.height / 26))

    #: Lines of text above the Schwarz plot: three header lines, t, W and the three velocities.
    TEXT_LINES = 8

    @property
    def text_h(self) -> int:
        """Height in pixels of the text above the Schwarz plot (:attr:`TEXT_LINES` lines)."""
        return round(self.line_h * 1.25 * (self.TEXT_LINES + 0.6))

    @property
    def schwarz(self) -> int:
        """Side in pixels of the square Schwarz-surface plot (0 without a panel or below 64)."""
        if not self.panel:
            return 0
        side = min(self.panel_w, self.height - self.text_h)
        return side if side >= 64 else 0


def text_lines(t: float, W: float, theta_dot: Sequence[float], header: str = "") -> list[tuple[str, tuple]]:
    """The overlay's lines as (text, RGB colour): header, time, W and θ̇1..3 (time units of the model)."""
    lines: list[tuple[str, tuple]] = []
    for h in header.splitlines():
        lines.append((h, TEXT_DIM))
    lines.append((f"t = {t:9.2f}", TEXT_FG))
    lines.append((f"W = {W:9.5f}", TEXT_FG))
    for k in range(3):
        lines.append((f"θ̇{k + 1} = {theta_dot[k]:+8.4f}", text_colour(k)))
    return lines


def text_width(lines: list[tuple[str, tuple]], line_h: int) -> int:
    """Width in pixels of the widest of ``lines`` at ``line_h`` pixels."""
    f = font(line_h)
    return max(int(f.getlength(s)) for s, _ in lines)


def draw_text(img, lines: list[tuple[str, tuple]], x: int, y: int, line_h: int, *, box: bool) -> None:
    """Draw ``lines`` on PIL image ``img`` from (x, y); ``box``: a translucent dark backdrop first."""
    from PIL import Image, ImageDraw

    f = font(line_h)
    step = round(line_h * 1.25)
    if box:
        w = text_width(lines, line_h) + line_h
        h = step * len(lines) + line_h // 2
        x0, y0 = max(0, x - line_h // 2), max(0, y - line_h // 4)
        region = img.crop((x0, y0, min(img.width, x0 + w), min(img.height, y0 + h)))
        dark = np.asarray(region, dtype=np.float32) * 0.45
        img.paste(Image.fromarray(dark.astype(np.uint8)), (x0, y0))
    d = ImageDraw.Draw(img)
    for i, (s, col) in enumerate(lines):
        d.text((x, y + i * step), s, fill=col, font=f)


def wrap_angles(theta: np.ndarray) -> np.ndarray:
    """Angles (..., 3) wrapped into [-π, π) (one cell of the Schwarz surface)."""
    return (np.asarray(theta, dtype=float) + math.pi) % TWO_PI - math.pi


def schwarz_mesh(n: int = 41) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Patches (X, Y, Z), each (n, n) with NaN outside, covering Σ cos θ = 0 in [-π, π]³.

    Each sheet solves for the coordinate whose partial derivative |sin θ_k| is (nearly) the
    largest, so every patch is a well-conditioned graph; together they cover the surface.
    """
    a = np.linspace(-math.pi, math.pi, n)
    U, V = np.meshgrid(a, a)
    patches = []
    for k in range(3):
        s = -(np.cos(U) + np.cos(V))
        ok = np.abs(s) <= 1.0
        for sign in (1.0, -1.0):
            w = sign * np.arccos(np.clip(s, -1.0, 1.0))
            keep = ok & (np.abs(np.sin(w)) >= 0.6 * np.maximum(np.abs(np.sin(U)), np.abs(np.sin(V))))
            Wk = np.where(keep, w, np.nan)
            coords = [U, V]
            coords.insert(k, Wk)
            X, Y, Z = (np.where(keep, c, np.nan) for c in coords)
            patches.append((X, Y, Z))
    return patches


class SchwarzPanel:
    """A ``size`` x ``size`` RGB image of the trajectory in (θ1, θ2, θ3) over the Schwarz surface.

    The surface and the axes are drawn once with matplotlib; the trajectory grows with
    :meth:`add` (angles (m, 3), radians, wrapped into [-π, π)), drawn with PIL in the projection
    of the matplotlib axes, coloured by time (``t_end`` is the time of the last frame).
    """

    def __init__(self, size: int, t_start: float = 0.0, t_end: float = 1.0, *,
                 elev: float = 24.0, azim: float = -58.0) -> None:
        if not (isinstance(size, (int, np.integer)) and size >= 32):
            raise ValueError(f"panel size must be an int >= 32 pixels, got {size!r}")
        self.size = int(size)
        self.t0, self.t1 = float(t_start), float(max(t_end, t_start + 1e-9))
        self._bg, self._M, self._trans = self._background(elev, azim)
        from matplotlib import colormaps
        from PIL import Image

        self._img = Image.fromarray(self._bg)
        #: time -> colour of the trajectory (plasma, without its darkest end)
        self._lut = [_rgb255(c) for c in colormaps["plasma"](np.linspace(0.15, 1.0, 256))]
        self._last: np.ndarray | None = None
        self._last_t = self.t0
        self.npoints = 0

    def _background(self, elev: float, azim: float):
        import matplotlib

        matplotlib.use("Agg", force=False)
        from matplotlib.figure import Figure

        dpi = 100
        s = self.size
        fig = Figure(figsize=(s / dpi, s / dpi), dpi=dpi, facecolor=np.array(PANEL_BG) / 255)
        ax = fig.add_axes((0.0, 0.0, 1.0, 1.0), projection="3d", facecolor=np.array(PANEL_BG) / 255)
        ax.view_init(elev=elev, azim=azim)
        for X, Y, Z in schwarz_mesh(33 if s < 400 else 49):
            ax.plot_surface(X, Y, Z, color=(0.55, 0.62, 0.75), alpha=0.28, linewidth=0,
                            antialiased=False, shade=True, rstride=1, cstride=1)
        lim = (-math.pi, math.pi)
        ax.set_xlim(lim)
        ax.set_ylim(lim)
        ax.set_zlim(lim)
        # a smaller cube than matplotlib's, a little left of centre: the θ3 label at the right
        # edge and the θ1 label at the bottom stay inside the panel
        ax.set_box_aspect((1, 1, 1), zoom=0.74)
        ax.set_position((-0.05, 0.0, 1.0, 1.0))
        fs = max(6, s // 34)
        # -π is left off θ2 and θ3: it would sit on π of θ1 (and of θ2) at the cube's corners
        for axis, ticks in ((ax.xaxis, (-math.pi, 0.0, math.pi)), (ax.yaxis, (0.0, math.pi)),
                            (ax.zaxis, (0.0, math.pi))):
            axis.set_ticks(ticks)
            axis.set_ticklabels(["−π" if t < 0 else "0" if t == 0 else "π" for t in ticks],
                                fontsize=fs, color="0.75")
            axis.set_pane_color((1, 1, 1, 0.03))
            axis.label.set_color("0.85")
        ax.set_xlabel("θ1", fontsize=fs + 1, labelpad=-fs * 0.6)
        ax.set_ylabel("θ2", fontsize=fs + 1, labelpad=-fs * 0.6)
        ax.set_zlabel("θ3", fontsize=fs + 1, labelpad=-fs * 0.9)
        ax.tick_params(pad=-fs * 0.3)
        fig.text(0.04, 0.97, "Σ cos θ = 0", va="top", fontsize=fs + 1, color="0.85")
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        rgba = np.asarray(canvas.buffer_rgba())
        bg = np.ascontiguousarray(rgba[..., :3])
        return bg, ax.get_proj(), ax.transData

    def project(self, theta: np.ndarray) -> np.ndarray:
        """Pixel coordinates (m, 2) (x right, y down) of points theta (m, 3) in the panel."""
        from mpl_toolkits.mplot3d import proj3d

        th = np.atleast_2d(np.asarray(theta, dtype=float))
        xs, ys, _ = proj3d.proj_transform(th[:, 0], th[:, 1], th[:, 2], self._M)
        pix = self._trans.transform(np.column_stack([xs, ys]))
        return np.column_stack([pix[:, 0], self.size - pix[:, 1]])

    def add(self, theta: np.ndarray, t: np.ndarray) -> None:
        """Append trajectory points theta (m, 3) (radians, any branch) at times t (m,)."""
        from PIL import ImageDraw

        th = wrap_angles(np.atleast_2d(theta))
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if th.shape[0] != t.shape[0]:
            raise ValueError(f"theta (m, 3) and t (m,) must match, got {th.shape} and {t.shape}")
        if th.shape[0] == 0:
            return
        if self._last is not None:
            th = np.vstack([self._last, th])
            t = np.concatenate([[self._last_t], t])
        px = self.project(th)
        jump = np.any(np.abs(np.diff(th, axis=0)) > math.pi, axis=1)
        frac = np.clip((t - self.t0) / (self.t1 - self.t0), 0.0, 1.0)
        idx = np.round(frac * (len(self._lut) - 1)).astype(int)
        d = ImageDraw.Draw(self._img)
        width = max(1, self.size // 160)
        for i in range(len(px) - 1):
            if jump[i]:
                continue
            d.line([tuple(px[i]), tuple(px[i + 1])], fill=self._lut[idx[i + 1]], width=width)
        self._last = th[-1:].copy()
        self._last_t = float(t[-1])
        self.npoints += th.shape[0] - (1 if self.npoints else 0)

    def image(self) -> np.ndarray:
        """The panel now, (size, size, 3) uint8, with the current point marked."""
        from PIL import ImageDraw

        img = self._img.copy()
        if self._last is not None:
            x, y = self.project(self._last)[0]
            rad = max(2, self.size // 70)
            ImageDraw.Draw(img).ellipse((x - rad, y - rad, x + rad, y + rad), fill=(255, 255, 255))
        return np.asarray(img)


def draw_disk_labels(img, points: Sequence[Sequence[float]], line_h: int) -> None:
    """Number the disks on PIL image ``img``: a badge "1", "2", "3" in each disk's colour.

    The badges sit at the pixel positions of ``points`` (x right, y down; one per disk): white
    digit, dark outline.
    """
    from PIL import ImageDraw

    d = ImageDraw.Draw(img)
    rad = max(5, round(0.62 * line_h))
    f = font(max(8, round(1.05 * line_h)))
    for k, (x, y) in enumerate(points):
        x = min(max(float(x), rad + 1), img.width - rad - 2)
        y = min(max(float(y), rad + 1), img.height - rad - 2)
        d.ellipse((x - rad, y - rad, x + rad, y + rad), fill=_rgb255(DISK_COLOURS[k]),
                  outline=(25, 25, 30), width=max(1, rad // 6))
        d.text((x, y), str(k + 1), fill=(255, 255, 255), font=f, anchor="mm")


class Overlay:
    """Composes the final frame: 3-D view + text (+ Schwarz panel) for one :class:`Layout`.

    The side panel's static parts (header, labels, the surface) are drawn once; per frame only
    the numbers and the new trajectory segments are drawn. ``disk_labels``: pixel positions
    (x right, y down) in the view where the disks' numbers go (:func:`draw_disk_labels`; None: none).
    """

    LABELS = ("t =", "W =", "θ̇1 =", "θ̇2 =", "θ̇3 =")

    def __init__(self, layout: Layout, header: str = "", t_start: float = 0.0, t_end: float = 1.0,
                 disk_labels: Sequence[Sequence[float]] | None = None):
        self.layout = layout
        self.header = header
        self.disk_labels = None if disk_labels is None else [tuple(map(float, p)) for p in disk_labels]
        self.schwarz = (SchwarzPanel(layout.schwarz, t_start, t_end)
                        if layout.panel and layout.schwarz else None)
        self._colours = [TEXT_FG, TEXT_FG] + [text_colour(k) for k in range(3)]
        if layout.panel:
            self._static_panel()

    def _static_panel(self) -> None:
        from PIL import Image, ImageDraw

        L = self.layout
        img = Image.new("RGB", (L.panel_w, L.height), PANEL_BG)
        d = ImageDraw.Draw(img)
        f = font(L.line_h)
        step = round(L.line_h * 1.25)
        x0 = y0 = L.line_h // 2
        head = self.header.splitlines()
        for i, h in enumerate(head):
            d.text((x0, y0 + i * step), h, fill=TEXT_DIM, font=f)
        for j, (lab, col) in enumerate(zip(self.LABELS, self._colours)):
            d.text((x0, y0 + (len(head) + j) * step), lab, fill=col, font=f)
        vx = x0 + int(max(f.getlength(lab) for lab in self.LABELS)) + L.line_h // 3
        top = y0 + len(head) * step
        self._vbox = (vx, top, L.panel_w, min(L.height, top + len(self.LABELS) * step + L.line_h // 2))
        self._step = step
        self._panel = np.asarray(img).copy()

    @staticmethod
    def values(t: float, W: float, theta_dot: Sequence[float]) -> list[str]:
        """The readouts as text: time, W and θ̇1..3 (model units)."""
        return [f"{t:.2f}", f"{W:.5f}"] + [f"{v:+.4f}" for v in theta_dot[:3]]

    def compose(self, view: np.ndarray, t: float, W: float, theta_dot: Sequence[float],
                theta_new: np.ndarray | None = None, t_new: np.ndarray | None = None) -> np.ndarray:
        """Frame (height, width, 3) uint8 from the view (height, view_w, 3) and the readouts.

        ``theta_new`` (m, 3) / ``t_new`` (m,): trajectory points since the previous frame.
        """
        from PIL import Image, ImageDraw

        L = self.layout
        if view.shape != (L.height, L.view_w, 3):
            raise ValueError(f"view must be ({L.height}, {L.view_w}, 3), got {view.shape}")
        if self.schwarz is not None and theta_new is not None and t_new is not None:
            self.schwarz.add(theta_new, t_new)
        if self.disk_labels:
            labelled = Image.fromarray(view)
            draw_disk_labels(labelled, self.disk_labels, L.line_h)
            view = np.asarray(labelled)
        if not L.panel:
            # top right: the corner the mechanism leaves free (disk 1 is at the right, 2 and 3 left)
            img = Image.fromarray(view)
            lines = text_lines(t, W, theta_dot, self.header)
            x = max(L.line_h, L.width - text_width(lines, L.line_h) - L.line_h)
            draw_text(img, lines, x, L.line_h // 2, L.line_h, box=True)
            return np.asarray(img)
        frame = np.empty((L.height, L.width, 3), np.uint8)
        frame[:, : L.view_w] = view
        frame[:, L.view_w:] = self._panel
        if self.schwarz is not None:
            s = L.schwarz
            y0 = L.height - s
            x0 = L.view_w + (L.panel_w - s) // 2
            frame[y0:y0 + s, x0:x0 + s] = self.schwarz.image()
        x0, y0, x1, y1 = self._vbox
        box = Image.fromarray(self._panel[y0:y1, x0:x1])
        d = ImageDraw.Draw(box)
        f = font(L.line_h)
        for j, (txt, col) in enumerate(zip(self.values(t, W, theta_dot), self._colours)):
            d.text((0, j * self._step), txt, fill=col, font=f)
        frame[y0:y1, L.view_w + x0:L.view_w + x1] = np.asarray(box)
        return frame
