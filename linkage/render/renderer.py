"""Off-screen MuJoCo frame renderer: one GL context reused for every frame, fast or default quality."""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from linkage.render.backend import gl_context_class, select_backend

QUALITIES = ("fast", "default")
#: Anti-aliasing of the fast quality: post-process edge blend, multisampling, none.
AA_MODES = ("fxaa", "msaa", "none")


@dataclass(frozen=True)
class CameraSpec:
    """A free camera: look at ``lookat`` from ``distance`` at ``azimuth``/``elevation``.

    ``lookat`` in the world, in model length units; ``azimuth``/``elevation`` in degrees; vertical
    field of view ``fovy`` (degrees; None: the model's ``visual/global/fovy``).

    ``fixed``: the name of a camera of the model instead (then the other fields are ignored).
    """

    lookat: tuple[float, float, float] = (0.0, 0.0, 0.0)
    distance: float = 3.0
    azimuth: float = 90.0
    elevation: float = -90.0
    fixed: str | None = None
    fovy: float | None = None

    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(eye, forward, up, right)`` (each (3,), world) of this free camera, MuJoCo's convention.

        forward = (cos el cos az, cos el sin az, sin el), up = (-sin el cos az, -sin el sin az,
        cos el), right = forward x up, eye = lookat - distance * forward.
        """
        if self.fixed is not None:
            raise ValueError("a fixed camera has no free-camera axes (CameraSpec without fixed)")
        az, el = np.radians(self.azimuth), np.radians(self.elevation)
        fwd = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        up = np.array([-np.sin(el) * np.cos(az), -np.sin(el) * np.sin(az), np.cos(el)])
        eye = np.asarray(self.lookat, float) - self.distance * fwd
        return eye, fwd, up, np.cross(fwd, up)


def _set_camera(model, cam, spec: CameraSpec, default_fovy: float | None = None) -> None:
    """Point MjvCamera ``cam`` of (a renderer's own copy of) ``model`` as ``spec`` says.

    A free camera's field of view is the model's ``visual/global/fovy``: set to ``spec.fovy``,
    or back to ``default_fovy`` for a spec without one.
    """
    import mujoco

    if spec.fixed is not None:
        cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, spec.fixed)
        if cid < 0:
            names = [model.camera(i).name for i in range(model.ncam)]
            raise ValueError(f"camera {spec.fixed!r} is not in the model; choose one of "
                             f"{', '.join(map(repr, names)) or '(none)'} or top / oblique")
        cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        cam.fixedcamid = cid
        return
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    fovy = spec.fovy if spec.fovy is not None else default_fovy
    if fovy is not None:
        model.vis.global_.fovy = float(fovy)
    cam.lookat[:] = spec.lookat
    cam.distance = spec.distance
    cam.azimuth = spec.azimuth
    cam.elevation = spec.elevation


class FrameRenderer:
    """Render ``(height, width, 3)`` uint8 frames of ``model`` off screen.

    quality ``"fast"``: no shadows, reflections or skybox, a key light if the model has none, and
    anti-aliasing ``aa``: ``"fxaa"`` (no multisampling, a cheap edge blend after read-back,
    :mod:`linkage.render.aa`), ``"msaa"`` (``samples``-fold multisampling, default 4) or ``"none"``;
    ``"default"``: MuJoCo's defaults
    (the model's ``visual`` settings: shadows, reflections, skybox, ``offsamples``).
    The model is copied (its offscreen buffer is enlarged to fit) and never modified.
    ``decorate(scene)`` (optional) appends user geoms to the ``MjvScene`` after each update.
    """

    def __init__(self, model, width: int, height: int, *, quality: str = "fast",
                 camera: CameraSpec | None = None, samples: int | None = None, aa: str = "fxaa",
                 max_extra_geoms: int = 2000, backend: str | None = None) -> None:
        import mujoco

        if quality not in QUALITIES:
            raise ValueError(f"quality must be one of {', '.join(QUALITIES)}, got {quality!r}")
        if aa not in AA_MODES:
            raise ValueError(f"aa (anti-aliasing) must be one of {', '.join(AA_MODES)}, got {aa!r}")
        if samples is not None and not (isinstance(samples, int) and 0 <= samples <= 16):
            raise ValueError(f"samples (multisampling) must be an int in 0..16, got {samples!r}")
        self.width, self.height, self.quality = int(width), int(height), quality
        m = copy.deepcopy(model)
        m.vis.global_.offwidth = max(int(m.vis.global_.offwidth), self.width)
        m.vis.global_.offheight = max(int(m.vis.global_.offheight), self.height)
        self.aa = aa if quality == "fast" else "none"
        if quality == "fast":
            m.vis.quality.offsamples = (4 if samples is None else samples) if aa == "msaa" else 0
        elif samples is not None:
            m.vis.quality.offsamples = samples
        self.model = m
        self.backend = select_backend(backend)
        self._gl = gl_context_class(self.backend)(self.width, self.height)
        self._gl.make_current()
        self._ctx = mujoco.MjrContext(m, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._ctx)
        self.scene = mujoco.MjvScene(m, maxgeom=m.ngeom + m.nsite + m.njnt + max_extra_geoms)
        self.option = mujoco.MjvOption()
        self.camera = mujoco.MjvCamera()
        self._fovy = float(m.vis.global_.fovy)  # the model's own, for free cameras without fovy
        _set_camera(m, self.camera, camera or CameraSpec(), self._fovy)
        self._rect = mujoco.MjrRect(0, 0, self.width, self.height)
        self._buf = np.empty((self.height, self.width, 3), np.uint8)
        F = mujoco.mjtRndFlag
        if quality == "fast":
            self._flags = {F.mjRND_SHADOW: 0, F.mjRND_REFLECTION: 0, F.mjRND_SKYBOX: 0}
        else:
            self._flags = {}

    def set_camera(self, camera: CameraSpec) -> None:
        """Point the camera (free spec or a named model camera)."""
        _set_camera(self.model, self.camera, camera, self._fovy)

    def render(self, data, decorate: Callable | None = None) -> np.ndarray:
        """Frame of ``data`` (kinematics must be current: ``mj_kinematics``/``mj_forward``).

        Returns a new ``(height, width, 3)`` uint8 array, top row first.
        """
        import mujoco

        self._gl.make_current()
        mujoco.mjv_updateScene(self.model, data, self.option, None, self.camera,
                               mujoco.mjtCatBit.mjCAT_ALL, self.scene)
        for f, v in self._flags.items():
            self.scene.flags[f] = v
        if decorate is not None:
            decorate(self.scene)
        if self.quality == "fast" and self.model.nlight == 0:
            add_key_light(self.scene)
        mujoco.mjr_render(self._rect, self.scene, self._ctx)
        mujoco.mjr_readPixels(self._buf, None, self._rect, self._ctx)
        if self.aa == "fxaa":
            from linkage.render.aa import edge_blend

            self._aa_buf = edge_blend(self._buf, getattr(self, "_aa_buf", None))
            return self._aa_buf[::-1].copy()
        return self._buf[::-1].copy()

    def gl_info(self) -> str:
        """``GL_RENDERER | GL_VERSION`` of this renderer's context."""
        from linkage.render.backend import renderer_string

        self._gl.make_current()
        return renderer_string()

    def close(self) -> None:
        """Free the MuJoCo and GL contexts (idempotent)."""
        if getattr(self, "_ctx", None) is not None:
            self._gl.make_current()
            self._ctx.free()
            self._ctx = None
        if getattr(self, "_gl", None) is not None:
            self._gl.free()
            self._gl = None

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort at interpreter exit
        try:
            self.close()
        except Exception:
            pass


def add_key_light(scene, direction=(-0.35, 0.45, -1.0), diffuse=0.4, ambient=0.05) -> None:
    """Append a directional, shadowless key light (from the upper left) to ``scene`` if room."""
    if scene.nlight >= len(scene.lights):
        return
    lt = scene.lights[scene.nlight]
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    lt.dir[:] = d
    lt.pos[:] = -3.0 * d
    lt.type = 1  # mjLIGHT_DIRECTIONAL
    lt.headlight = 0
    lt.castshadow = 0
    lt.ambient[:] = ambient
    lt.diffuse[:] = diffuse
    lt.specular[:] = 0.3
    lt.attenuation[:] = (1.0, 0.0, 0.0)
    lt.cutoff = 180.0
    lt.exponent = 0.0
    lt.intensity = 0.0
    scene.nlight += 1


def project_points(spec: CameraSpec, fovy_deg: float | None, width: int, height: int,
                   points: np.ndarray) -> np.ndarray:
    """Pixel coordinates (m, 2) (column right, row down) of world points (m, 3) seen by a free camera.

    MuJoCo's free-camera convention (:meth:`CameraSpec.axes`), vertical field of view
    ``fovy_deg`` (degrees; None: the camera's ``fovy``).
    """
    if spec.fixed is not None:
        raise ValueError("project_points needs a free camera (CameraSpec without fixed)")
    if fovy_deg is None:
        if spec.fovy is None:
            raise ValueError("project_points needs fovy_deg for a camera without fovy")
        fovy_deg = spec.fovy
    eye, fwd, up, right = spec.axes()
    d = np.atleast_2d(np.asarray(points, float)) - eye
    z = d @ fwd
    f = (height / 2.0) / np.tan(np.radians(fovy_deg) / 2.0)
    u = width / 2.0 + f * (d @ right) / z
    v = height / 2.0 - f * (d @ up) / z
    return np.column_stack([u, v])
