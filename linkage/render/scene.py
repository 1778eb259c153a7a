"""The video's 3-D scene of the twin: a render copy of its MjModel (colours, sizes) plus per-frame decorations."""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from linkage.render.overlay import DISK_COLOURS
from linkage.render.renderer import CameraSpec

#: The cameras of ``models/triple_linkage/scene.xml`` that every video can use (:func:`scene_cameras`).
CAMERAS = ("top", "oblique")
#: Other names accepted for them (``tilted``: the name of the oblique view before scene.xml defined it).
CAMERA_ALIASES = {"tilted": "oblique"}
#: Margin (model length units) around the disks that a camera keeps in view (:meth:`TwinScene.camera`).
FRAME_MARGIN = 0.08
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
        """Raise ``ValueError`` unless ``name`` is a camera of scene.xml (or an alias) or of the model."""
        import mujoco

        if name in CAMERAS or name in CAMERA_ALIASES:
            return
        if not isinstance(name, str) or mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, name) < 0:
            names = [self.model.camera(i).name for i in range(self.model.ncam)]
            known = dict.fromkeys((*CAMERAS, *CAMERA_ALIASES, *names))
            raise ValueError(f"--camera must be one of {', '.join(known)} (the cameras of "
                             f"models/triple_linkage/scene.xml, or of the model), got {name!r}")

    def camera(self, name: str, aspect: float) -> CameraSpec:
        """Camera ``top`` (down the axles) or ``oblique`` of scene.xml, or a named camera of the model.

        The views of scene.xml are shown with its orientation and field of view, as free cameras
        (:func:`scene_cameras`), aimed at the middle of the disks (:func:`centre_view`: the
        picture of the rims is centred in the view; the top camera of scene.xml already is) and,
        where ``aspect`` = view width / height is narrower than the camera's pose frames, backed
        away along its axis until the disks (and :data:`FRAME_MARGIN`) fit. Another name: the
        model's fixed camera.
        """
        name = CAMERA_ALIASES.get(name, name)
        if name not in CAMERAS:
            return CameraSpec(fixed=name)
        return fit_view(scene_cameras()[name], self.frame_points(), aspect, centre=True)

    def label_points(self) -> np.ndarray:
        """World points (3, 3) where the disks' numbers go: on each rim, on the side away from the middle."""
        return np.array([[math.cos(c) * (1.0 + self.disk_radius), math.sin(c) * (1.0 + self.disk_radius),
                          self.disk_top] for c in (2.0 * math.pi * k / 3.0 for k in range(3))])

    def frame_points(self, n: int = 24) -> np.ndarray:
        """Points (3 n, 3) a view must show: the rims of the drawn disks plus the margin, on their tops."""
        a = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
        rad = self.disk_radius + FRAME_MARGIN
        pts = [np.column_stack([math.cos(c) + rad * np.cos(a), math.sin(c) + rad * np.sin(a),
                                np.full(n, self.disk_top)])
               for c in (2.0 * math.pi * k / 3.0 for k in range(3))]
        return np.concatenate(pts)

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


# --------------------------------------------------------------------------- scene.xml's cameras

@functools.cache
def scene_cameras() -> dict[str, CameraSpec]:
    """The cameras :data:`CAMERAS` of ``models/triple_linkage/scene.xml`` as free cameras.

    Read from the compiled scene (``cam_pos``, ``cam_mat0``, ``cam_fovy``): the eye and field of
    view exactly, the view axis as azimuth/elevation, looking at the point where the axis meets
    the table plane z = 0. ``ValueError`` for a camera that a free camera cannot show (rolled
    about its axis, not looking down, attached to a moving body).
    """
    import mujoco

    from linkage.twin import SCENE_XML

    m = mujoco.MjModel.from_xml_path(str(SCENE_XML))
    out = {}
    for name in CAMERAS:
        cid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, name)
        if cid < 0:
            raise ValueError(f"{SCENE_XML} has no camera {name!r}; the renderer needs {CAMERAS}")
        if m.cam_bodyid[cid] != 0:
            raise ValueError(f"camera {name!r} of {SCENE_XML} must be a child of the worldbody")
        out[name] = free_camera(m.cam_pos[cid], m.cam_mat0[cid].reshape(3, 3), float(m.cam_fovy[cid]),
                                f"camera {name!r} of {SCENE_XML}")
    return out


def free_camera(pos, mat, fovy: float, what: str = "camera") -> CameraSpec:
    """The free camera of a camera at ``pos`` (3,) with frame ``mat`` (3, 3) and fov ``fovy``.

    The columns of ``mat`` are its x, y, z axes in the world (it looks along -z with y up);
    ``fovy`` is the vertical field of view in degrees.

    ``ValueError`` naming ``what`` if its x axis is not horizontal (free cameras have no roll),
    or if it does not look down at the plane z = 0.
    """
    pos, mat = np.asarray(pos, float), np.asarray(mat, float)
    right, up, fwd = mat[:, 0], mat[:, 1], -mat[:, 2]
    if abs(right[2]) > 1e-6 or up[2] < -1e-9:
        raise ValueError(f"{what} is rolled about its axis (its x axis must be horizontal and its "
                         "y axis point up); a free camera cannot show it")
    if fwd[2] >= -1e-9 or pos[2] <= 0:
        raise ValueError(f"{what} must look down at the table (z = 0) from above it")
    az = math.degrees(math.atan2(right[0], -right[1]))
    el = math.degrees(math.asin(max(-1.0, min(1.0, float(fwd[2])))))
    dist = float(pos[2] / -fwd[2])
    spec = CameraSpec(lookat=tuple(float(v) for v in pos + dist * fwd), distance=dist, azimuth=az,
                      elevation=el, fovy=float(fovy))
    eye, f2, u2, _r2 = spec.axes()
    if not (np.allclose(eye, pos, atol=1e-9) and np.allclose(f2, fwd, atol=1e-9)
            and np.allclose(u2, up, atol=1e-9)):  # pragma: no cover - guarded by the checks above
        raise ValueError(f"{what}: its pose is not that of a free camera")
    return spec


def centre_view(spec: CameraSpec, points: np.ndarray, aspect: float, *, tol: float = 1e-3) -> CameraSpec:
    """``spec`` moved sideways until the picture of ``points`` is centred in a view of ``aspect``.

    Eye and ``lookat`` move together, with the same orientation and field of view, until the
    bounding box of the points' picture (m, 3) is centred in a view of ``aspect`` = width / height.

    ``lookat`` stays on the table plane z = 0 (slid along the view axis, the eye kept). A view
    centred to within ``tol`` of its height is returned as it is.
    """
    from linkage.render.renderer import project_points

    if not (math.isfinite(aspect) and aspect > 0):
        raise ValueError(f"aspect (view width / height) must be > 0, got {aspect!r}")
    h = 1000.0
    w = aspect * h
    for _ in range(30):
        uv = project_points(spec, spec.fovy, w, h, points)
        du = 0.5 * (uv[:, 0].min() + uv[:, 0].max()) - w / 2.0
        dv = 0.5 * (uv[:, 1].min() + uv[:, 1].max()) - h / 2.0
        if max(abs(du), abs(dv)) <= tol * h:
            break
        _eye, fwd, up, right = spec.axes()
        per_px = spec.distance * math.tan(math.radians(spec.fovy) / 2.0) / (h / 2.0)
        look = np.asarray(spec.lookat, float) + per_px * (du * right - dv * up)
        dist = spec.distance
        if abs(fwd[2]) > 1e-9:  # back onto the table plane along the axis: the same eye
            sl = -look[2] / fwd[2]
            look, dist = look + sl * fwd, dist + sl
        spec = replace(spec, lookat=tuple(float(v) for v in look), distance=float(dist))
    return spec


def fit_view(spec: CameraSpec, points: np.ndarray, aspect: float, *, most: float = 20.0,
             centre: bool = False) -> CameraSpec:
    """``spec``, moved back along its axis (``distance`` larger) until every point (m, 3) is in view.

    ``aspect`` = view width / height. A view that shows the points already is returned as it is;
    it is never moved closer. ``most``: the largest factor on the distance. ``centre``: each
    candidate view is first aimed at the middle of the points' picture (:func:`centre_view`),
    so the result is centred and as close as a centred view can be.
    """
    from linkage.render.renderer import project_points

    if not (math.isfinite(aspect) and aspect > 0):
        raise ValueError(f"aspect (view width / height) must be > 0, got {aspect!r}")
    h = 1000.0
    w = aspect * h

    def place(k: float) -> CameraSpec:
        s = spec if k == 1.0 else replace(spec, distance=spec.distance * k)
        return centre_view(s, points, aspect) if centre else s

    def inside(s: CameraSpec) -> bool:
        uv = project_points(s, s.fovy, w, h, points)
        return bool(np.all((uv[:, 0] >= 0) & (uv[:, 0] <= w) & (uv[:, 1] >= 0) & (uv[:, 1] <= h)))

    first = place(1.0)
    if inside(first):
        return first
    lo, hi = 1.0, 2.0
    while not inside(place(hi)):
        lo, hi = hi, 2.0 * hi
        if hi > most:
            return place(most)
    for _ in range(30):  # bisection to 1e-9 of the factor
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if inside(place(mid)) else (mid, hi)
    return place(hi)
