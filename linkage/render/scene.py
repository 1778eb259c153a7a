"""The video's 3-D scene of the twin: a render copy of its MjModel (colours, sizes) plus per-frame decorations."""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np

from linkage.render.overlay import DISK_COLOURS
from linkage.render.renderer import CameraSpec

#: Named cameras of the CLI (besides the model's own cameras).
CAMERAS = ("top", "tilted")
#: Visual sizes (model length units) used at render time (the model's are sized for physics).
ROD_RADIUS = 0.02
MARK_HALF_WIDTH = 0.018
PIN_RADIUS = 0.03
P0_RADIUS = 0.045
TABLE_Z = -0.04
TRACE_WIDTH_PX = 2.5
#: Height of the trace of P0: above the rods (their axes at z <= 0.05, radius ROD_RADIUS).
TRACE_Z = 0.1
#: Colour of the newest part of the trace (older parts fade out).
TRACE_RGB = (0.45, 0.08, 0.55)
#: Smallest drawn disk radius (model units): small-r disks are drawn larger so rotation shows.
MIN_DISK_RADIUS = 0.2


def _names(model, objtype) -> dict[str, int]:
    import mujoco

    count = {mujoco.mjtObj.mjOBJ_GEOM: model.ngeom, mujoco.mjtObj.mjOBJ_SITE: model.nsite,
             mujoco.mjtObj.mjOBJ_BODY: model.nbody}[objtype]
    out = {}
    for i in range(count):
        name = mujoco.mj_id2name(model, objtype, i)
        if name:
            out[name] = i
    return out


def _lighten(rgb, f: float) -> list[float]:
    return [float(c + (1.0 - c) * f) for c in rgb[:3]]


@dataclass
class TwinScene:
    """The twin as the video shows it.

    ``model``: a copy of the twin's MjModel with visual edits only (qpos layout unchanged):
    disks tinted in their colours, a wide radial marker from the axle to the rim through the pin,
    thicker rods, larger pins and P0, a larger offscreen buffer. ``missing`` lists the visual
    features the twin's model lacks (added here as decorations instead, see :meth:`decorate`).
    """

    model: object
    r: float
    R: float
    missing: tuple[str, ...]
    disk_radius: float
    disk_top: float

    @classmethod
    def from_model(cls, model, r: float, R: float = 1.0) -> TwinScene:
        """Build the render copy of twin ``model`` (pin radius ``r``, rod length ``R``)."""
        import mujoco

        from linkage.twin import builder as b

        m = copy.deepcopy(model)
        geoms = _names(m, mujoco.mjtObj.mjOBJ_GEOM)
        sites = _names(m, mujoco.mjtObj.mjOBJ_SITE)
        bodies = _names(m, mujoco.mjtObj.mjOBJ_BODY)
        missing = []
        for name in (*b.DISK_BODIES, *b.ROD_BODIES):
            if name not in bodies:
                raise ValueError(f"the twin model has no body {name!r}; this renderer needs the "
                                 f"bodies {b.DISK_BODIES + b.ROD_BODIES} of linkage.twin.builder")
        disk_radius, disk_top = r + 0.04, 0.0
        for k, name in enumerate(b.DISK_BODIES):
            col = DISK_COLOURS[k]
            plate = geoms.get(f"{name}_plate")
            if plate is None:
                missing.append(f"{name}_plate (a disk geom)")
            else:
                m.geom_rgba[plate] = [*_lighten(col, 0.35), 1.0]
                m.geom_size[plate, 0] = max(float(m.geom_size[plate, 0]), MIN_DISK_RADIUS)
                disk_radius = float(m.geom_size[plate, 0])
                disk_top = float(m.geom_pos[plate, 2] + m.geom_size[plate, 1])
            mark = geoms.get(f"{name}_mark")
            if mark is None:
                missing.append(f"{name}_mark (a radial marker)")
            else:
                # from the axle to the rim, through the pin (the mark lies along the body x axis)
                m.geom_size[mark, 0] = disk_radius / 2.0
                m.geom_size[mark, 1] = MARK_HALF_WIDTH
                m.geom_pos[mark, 0] = disk_radius / 2.0
                m.geom_rgba[mark] = [0.12, 0.12, 0.14, 1.0]
        for k, name in enumerate(b.ROD_BODIES):
            bar = geoms.get(f"{name}_bar")
            if bar is None:
                missing.append(f"{name}_bar (a rod geom)")
                continue
            m.geom_size[bar, 0] = max(float(m.geom_size[bar, 0]), ROD_RADIUS)
            m.geom_rgba[bar] = [*DISK_COLOURS[k], 1.0]
        for name in b.PIN_SITES:
            if name in sites:
                m.site_size[sites[name], 0] = PIN_RADIUS
                m.site_rgba[sites[name]] = [0.1, 0.1, 0.12, 1.0]
            else:
                missing.append(f"{name} (pin site)")
        if "P0" in sites:
            m.site_size[sites["P0"], 0] = P0_RADIUS
            m.site_rgba[sites["P0"]] = [1.0, 0.84, 0.2, 1.0]
        else:
            missing.append("P0 (free-hinge site)")
        for name in b.END_SITES[1:]:
            if name in sites:  # rod ends 2, 3 coincide with P0: hide them
                m.site_rgba[sites[name], 3] = 0.0
        if m.nlight == 0:  # the renderer adds a key light (renderer.add_key_light)
            m.vis.headlight.ambient[:] = 0.22
            m.vis.headlight.diffuse[:] = 0.38
        else:  # the model's own lights (e.g. scene.xml), toned down to the same total
            total = float(m.light_diffuse.max(axis=1).sum())
            if total > 0.45:
                m.light_diffuse[:] *= 0.45 / total
            m.vis.headlight.ambient[:] = 0.25
            m.vis.headlight.diffuse[:] = 0.3
        m.vis.headlight.specular[:] = 0.1
        return cls(model=m, r=float(r), R=float(R), missing=tuple(missing),
                   disk_radius=disk_radius, disk_top=disk_top)

    # ------------------------------------------------------------------ camera

    def check_camera(self, name: str) -> None:
        """Raise ``ValueError`` unless ``name`` is ``top``, ``tilted`` or a camera of the model."""
        import mujoco

        if name in CAMERAS:
            return
        if not isinstance(name, str) or mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, name) < 0:
            names = [self.model.camera(i).name for i in range(self.model.ncam)]
            raise ValueError(f"--camera must be one of {', '.join(CAMERAS + tuple(names))} "
                             f"(top / tilted, or a camera of the model), got {name!r}")

    def camera(self, name: str, aspect: float) -> CameraSpec:
        """Camera ``top`` (down the axles), ``tilted`` (oblique), or a named camera of the model.

        ``aspect`` = view width / height: the free cameras frame the whole mechanism.
        """
        if name not in CAMERAS:
            return CameraSpec(fixed=name)
        # bounding box of the disks (centres at exp(2 pi i k / 3)) in the x-y plane
        rad = self.disk_radius
        x0, x1 = -0.5 - rad, 1.0 + rad
        y1 = math.sqrt(3.0) / 2.0 + rad
        cx = 0.5 * (x0 + x1)
        half_w, half_h = 0.5 * (x1 - x0) * 1.08, y1 * 1.08
        fovy = math.radians(float(self.model.vis.global_.fovy))
        t = math.tan(fovy / 2.0)
        dist = max(half_h / t, half_w / (t * aspect))
        if name == "top":
            return CameraSpec(lookat=(cx, 0.0, 0.0), distance=dist, azimuth=90.0, elevation=-90.0)
        return CameraSpec(lookat=(cx, -0.1, 0.0), distance=dist * 1.15, azimuth=90.0, elevation=-52.0)

    # ------------------------------------------------------------------ decorations

    def decorate(self, scene, trace: np.ndarray | None = None) -> None:
        """Append the table, axle caps and the fading trace of P0 (``trace`` (m, 2|3) world x, y, oldest first)."""
        import mujoco

        eye = np.eye(3).ravel()

        def add(gtype, size, pos, rgba):
            if scene.ngeom >= scene.maxgeom:
                return None
            g = scene.geoms[scene.ngeom]
            mujoco.mjv_initGeom(g, gtype, np.asarray(size, float), np.asarray(pos, float), eye,
                                np.asarray(rgba, np.float32))
            g.category = mujoco.mjtCatBit.mjCAT_DECOR
            scene.ngeom += 1
            return g

        add(mujoco.mjtGeom.mjGEOM_BOX, [6.0, 6.0, 0.005], [0.25, 0.0, TABLE_Z], [0.74, 0.74, 0.71, 1.0])
        for k in range(3):
            a = 2.0 * math.pi * k / 3.0
            add(mujoco.mjtGeom.mjGEOM_CYLINDER, [0.025, 0.004, 0.0],
                [math.cos(a), math.sin(a), self.disk_top + 0.004], [0.2, 0.2, 0.22, 1.0])
        if trace is None or len(trace) < 2:
            return
        tr = np.asarray(trace, float)
        # drawn above the rods (the path of P0 often runs along one of them)
        tr = np.column_stack([tr[:, :2], np.full(len(tr), TRACE_Z)])
        n = len(tr) - 1
        for i in range(n):
            if scene.ngeom >= scene.maxgeom:
                break
            a = (i + 1) / n
            g = add(mujoco.mjtGeom.mjGEOM_LINE, [1.0, 1.0, 1.0], tr[i], [*TRACE_RGB, a])
            if g is None:
                break
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_LINE, TRACE_WIDTH_PX, tr[i], tr[i + 1])
