"""The video pipeline: simulate the twin, render frames (optionally in parallel processes), overlay, encode."""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import sys
import time
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass

import numpy as np

from linkage.catalog import LAWS
from linkage.render.overlay import Layout, Overlay

#: Default skip of the transient (time units) with a torque law: the paper's small initial
#: velocity (|theta_dot| = 0.01) grows to the attractor in about 40 (law 15) to 70 (law 18) units.
DEFAULT_START_WITH_TORQUE = 80.0
#: Longest model time between two samples of the trace / the trajectory panel (time units).
MAX_SAMPLE_DT = 0.25
#: Most samples kept in the trace of P0 (each one a line segment in the scene).
MAX_TRACE = 1500


@dataclass(frozen=True)
class VideoSettings:
    """What to render. Times in the model's time units; ``speed`` = model time per video second.

    width, height : frame size in pixels (even). fps : frames per second. seconds : video length.
    speed : slow motion (< 1) or time lapse (> 1). start : model time skipped before the first
    frame (None: :data:`DEFAULT_START_WITH_TORQUE` with a torque law, 0 without). panel : side
    panel (text + trajectory over the Schwarz surface) or a text overlay. camera : ``top`` or
    ``oblique`` (the views of models/triple_linkage/scene.xml; ``tilted`` = ``oblique``) or a
    camera name of the model. quality : ``fast`` or ``default`` (MuJoCo's own).
    aa : anti-aliasing of the fast quality: ``fxaa`` (edge blend), ``msaa`` (4x) or ``none``.
    workers : rendering processes (None: min(4, cores / 2) on 4+ cores for clips of 48+ frames, else 1).
    trace : model time covered by the trace of P0 (0: none). seed : initial state. crf : x264 quality.
    """

    width: int = 640
    height: int = 480
    fps: float = 30.0
    seconds: float = 10.0
    speed: float = 10.0
    start: float | None = None
    panel: bool = True
    camera: str = "top"
    quality: str = "fast"
    aa: str = "fxaa"
    workers: int | None = None
    trace: float = 30.0
    seed: int = 0
    crf: float = 20.0

    def check(self) -> VideoSettings:
        """Validate (``ValueError`` naming the option and its valid range); returns self."""
        from linkage.render.renderer import AA_MODES, QUALITIES
        from linkage.render.video import check_crf, check_size

        check_size(self.width, self.height)
        check_crf(self.crf)
        _positive("fps", self.fps, hi=240.0)
        _positive("seconds", self.seconds, hi=3600.0)
        _positive("speed", self.speed, hi=1e4)
        if self.start is not None and not (math.isfinite(self.start) and self.start >= 0):
            raise ValueError(f"start must be a finite time >= 0 (model time units), got {self.start!r}")
        if not (math.isfinite(self.trace) and self.trace >= 0):
            raise ValueError(f"trace must be a finite time >= 0 (model time units; 0 = none), got {self.trace!r}")
        if self.quality not in QUALITIES:
            raise ValueError(f"quality must be one of {', '.join(QUALITIES)}, got {self.quality!r}")
        if self.aa not in AA_MODES:
            raise ValueError(f"aa (anti-aliasing) must be one of {', '.join(AA_MODES)}, got {self.aa!r}")
        if self.workers is not None and not (isinstance(self.workers, int) and 1 <= self.workers <= 64):
            raise ValueError(f"workers must be an integer in 1..64, got {self.workers!r}")
        if self.nframes < 1:
            raise ValueError(f"seconds * fps = {self.seconds * self.fps:g} gives no frame; "
                             f"raise --seconds or --fps")
        return self

    @property
    def nframes(self) -> int:
        """Number of frames: round(seconds * fps)."""
        return round(self.seconds * self.fps)

    def start_time(self, torque: str | None) -> float:
        """The model time of the first frame."""
        if self.start is not None:
            return float(self.start)
        return 0.0 if torque in (None, "none") else DEFAULT_START_WITH_TORQUE

    def n_workers(self) -> int:
        """Rendering processes actually used."""
        if self.workers is not None:
            return self.workers
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
        # llvmpipe already rasterises on every core, so extra processes pay only with cores to spare
        return min(4, cores // 2) if cores >= 4 and self.nframes >= 48 else 1


def _positive(name: str, v, hi: float) -> None:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not (math.isfinite(v) and 0 < v <= hi):
        raise ValueError(f"{name} must be a number in (0, {hi:g}], got {v!r}")


@dataclass
class FrameData:
    """One frame's simulation data: time, disk state x (6,), engine qpos (nq,), readouts, new samples."""

    index: int
    t: float
    x: np.ndarray
    qpos: np.ndarray
    W: float
    theta_new: np.ndarray  # (m, 3) samples since the previous frame (radians)
    t_new: np.ndarray  # (m,)
    p0_new: np.ndarray  # (m, 3) world positions of P0 at those samples


@dataclass(frozen=True)
class Timing:
    """How one frame's model time is stepped: ``total`` engine steps of ``dt`` in ``sub`` samples."""

    dt: float
    total: int
    sub: int

    @property
    def frame_dt(self) -> float:
        """Model time between two frames."""
        return self.dt * self.total

    def sample_steps(self) -> list[int]:
        """Engine steps of each of the ``sub`` samples of a frame (they add up to ``total``)."""
        edges = np.round(np.linspace(0, self.total, self.sub + 1)).astype(int)
        return [int(n) for n in np.diff(edges)]


def frame_timing(settings: VideoSettings, timestep: float) -> Timing:
    """Samples per frame and engine steps per frame for ``settings`` on an engine of ``timestep``.

    The model time per frame is ``speed / fps`` rounded to a whole number (>= 1) of engine steps;
    a frame has one sample (for the trace and the trajectory panel) per MAX_SAMPLE_DT or less.
    """
    total = max(1, round(settings.speed / settings.fps / timestep))
    sub = max(1, min(16, total, math.ceil(total * timestep / MAX_SAMPLE_DT - 1e-9)))
    return Timing(dt=float(timestep), total=total, sub=sub)


def twin_params(system) -> tuple[float, float]:
    """(r, R) of a twin system (``system.p`` or ``system.params``)."""
    p = getattr(system, "p", None)
    if p is not None and hasattr(p, "r"):
        return float(p.r), float(p.R)
    return float(system.params["r"]), float(system.params.get("R", 1.0))


def engine_qpos(system, x: np.ndarray, r: float, R: float) -> np.ndarray:
    """The engine qpos (6,) behind disk state x: the twin's own (``full_state``) or the exact lift."""
    fs = getattr(system, "full_state", None)
    if fs is not None:
        return np.asarray(fs(x)[0], dtype=float)
    from linkage.twin import state as st

    return st.lift_arrays(x[:3], x[3:], r, R)[0]


def p0_position(qpos: np.ndarray, r: float, R: float) -> np.ndarray:
    """World position (3,) of the free hinge P0 (the end of rod 1) for engine qpos (6,), z = 0."""
    from linkage.twin import state as st

    e = st.rod_ends(qpos, r, R)[0]
    return np.array([e[0], e[1], 0.0])


def simulate(system, settings: VideoSettings, *, progress: Callable[[float], None] | None = None
             ) -> Iterator[FrameData]:
    """Yield the :class:`FrameData` of every frame (lazily: the twin is stepped as frames are asked for).

    ``progress(dt)`` is called with model time skipped during the transient.
    """
    r, R = twin_params(system)
    timestep = float(getattr(system, "timestep", None) or system.default_dt)
    tim = frame_timing(settings, timestep)
    torque = system.params.get("torque")
    t = 0.0
    x = np.asarray(system.initial_state(settings.seed), dtype=float)
    t_start = settings.start_time(torque)
    chunk = max(1, round(5.0 / timestep))
    left = round(t_start / timestep)
    while left > 0:
        n = min(chunk, left)
        x = system.advance(x, t, timestep, n)
        t += n * timestep
        left -= n
        if progress is not None:
            progress(n * timestep)
    qpos = engine_qpos(system, x, r, R)
    empty3 = np.empty((0, 3))
    for i in range(settings.nframes):
        if i == 0:
            th_new, t_new, p0_new = x[None, :3].copy(), np.array([t]), p0_position(qpos, r, R)[None]
        else:
            th_new = np.empty((tim.sub, 3))
            t_new = np.empty(tim.sub)
            p0_new = np.empty((tim.sub, 3))
            for j, n in enumerate(tim.sample_steps()):
                x = system.advance(x, t, timestep, n)
                t += n * timestep
                qpos = engine_qpos(system, x, r, R)
                th_new[j], t_new[j], p0_new[j] = x[:3], t, p0_position(qpos, r, R)
        W = float(system.observe(x[None, :], np.array([t]))["W"][0])
        yield FrameData(index=i, t=t, x=x.copy(), qpos=qpos.copy(), W=W,
                        theta_new=th_new if th_new.size else empty3, t_new=t_new, p0_new=p0_new)


# --------------------------------------------------------------------------- rendering workers

_WORKER: dict = {}


def _make_renderer(scene, width: int, height: int, quality: str, camera: str, aa: str = "fxaa"):
    from linkage.render.renderer import FrameRenderer

    cam = scene.camera(camera, width / height)
    return FrameRenderer(scene.model, width, height, quality=quality, camera=cam, aa=aa)


def _worker_init(scene, width: int, height: int, quality: str, camera: str, aa: str) -> None:
    # one rasteriser thread per process: the processes share the cores, not llvmpipe's threads
    os.environ.setdefault("LP_NUM_THREADS", "1")
    try:
        import mujoco

        _WORKER["scene"] = scene
        _WORKER["renderer"] = _make_renderer(scene, width, height, quality, camera, aa)
        _WORKER["data"] = mujoco.MjData(_WORKER["renderer"].model)
    except Exception as exc:  # reported by the first task, not by a dead, respawned worker
        _WORKER["error"] = f"rendering worker failed to start: {type(exc).__name__}: {exc}"


def _worker_check() -> None:
    if "error" in _WORKER:
        raise RuntimeError(_WORKER["error"])


def _render_one(renderer, data, scene, qpos: np.ndarray, trace: np.ndarray | None) -> np.ndarray:
    import mujoco

    data.qpos[:] = qpos
    mujoco.mj_kinematics(renderer.model, data)
    mujoco.mj_camlight(renderer.model, data)
    return renderer.render(data, lambda s: scene.decorate(s, trace))


def _worker_info(_=None) -> str:
    _worker_check()
    return _WORKER["renderer"].gl_info()


def _worker_render(task) -> np.ndarray:
    _worker_check()
    qpos, trace = task
    return _render_one(_WORKER["renderer"], _WORKER["data"], _WORKER["scene"], qpos, trace)


class _Frames:
    """Ordered stream of rendered views, serial (this process) or from spawned worker processes.

    Workers: a ``ProcessPoolExecutor`` (a worker that cannot start breaks the pool with an error
    instead of being respawned forever) fed through a window of ``2 * nworkers`` frames, so the
    caller's simulation runs while the workers render.
    """

    def __init__(self, scene, settings: VideoSettings, view_w: int, nworkers: int):
        self.scene, self.settings, self.view_w, self.nworkers = scene, settings, view_w, nworkers
        self.gl_info = ""
        self._pool = None
        self._local = None

    def __enter__(self) -> _Frames:
        import mujoco

        s = self.settings
        if self.nworkers == 1:
            self._local = _make_renderer(self.scene, self.view_w, s.height, s.quality, s.camera, s.aa)
            self._data = mujoco.MjData(self._local.model)
            self.gl_info = self._local.gl_info()
        else:
            from concurrent.futures import ProcessPoolExecutor
            from concurrent.futures.process import BrokenProcessPool

            self._pool = ProcessPoolExecutor(
                self.nworkers, mp_context=mp.get_context("spawn"), initializer=_worker_init,
                initargs=(self.scene, self.view_w, s.height, s.quality, s.camera, s.aa))
            try:
                self.gl_info = self._pool.submit(_worker_info).result()
            except BrokenProcessPool as exc:
                self._pool.shutdown(wait=False, cancel_futures=True)
                raise RuntimeError(
                    f"the {self.nworkers} rendering processes could not start ({exc}); from a script, "
                    "call render_video under `if __name__ == \"__main__\":` (they are spawned), or "
                    "pass workers=1") from None
        return self

    def map(self, tasks: Iterator[tuple[np.ndarray, np.ndarray | None]]) -> Iterator[np.ndarray]:
        if self._local is not None:
            for qpos, trace in tasks:
                yield _render_one(self._local, self._data, self.scene, qpos, trace)
            return
        window: deque = deque()
        for task in tasks:
            window.append(self._pool.submit(_worker_render, task))
            if len(window) >= 2 * self.nworkers:
                yield window.popleft().result()
        while window:
            yield window.popleft().result()

    def __exit__(self, *exc) -> None:
        if self._local is not None:
            self._local.close()
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=exc[0] is not None)


def header_text(system, speed: float | None = None) -> str:
    """The header lines of the text panel: the system, its parameters and the speed-up.

    The speed-up is there only given ``speed`` (model time units per second of video), e.g.
    ``×10 real time`` (one time unit as one second).
    """
    p = system.params
    info = LAWS.get(p.get("torque"))
    law = info.label if info is not None else ""
    l1 = f"MuJoCo twin · {law}".rstrip(" ·")
    parts = []
    for k, sym in (("mu", "μ"), ("nu", "ν"), ("r", "r"), ("W", "W₀")):
        if k in p and p[k] is not None:
            parts.append(f"{sym}={p[k]:g}")
    lines = [l1, " ".join(parts)]
    if speed is not None:
        lines.append(f"×{speed:.3g} real time" if abs(speed - 1.0) > 5e-4 else "real time")
    return "\n".join(lines)


class VideoJob:
    """One video of twin ``system``: the scene, layout, timing and overlay for ``settings``.

    ``simulate()`` steps the twin (lazily), ``frames(data)`` renders and composes the frames of
    any iterable of :class:`FrameData` (``(FrameData, (height, width, 3) uint8)`` pairs, in order).
    ``model``: render this MjModel instead of ``system.model`` (the same joints, e.g. the shipped
    ``scene.xml`` with its floor and lights).
    """

    def __init__(self, system, settings: VideoSettings, *, model=None):
        from linkage.render.backend import select_backend
        from linkage.render.scene import TwinScene

        self.system = system
        self.settings = settings.check()
        self.backend = select_backend()
        self.r, self.R = twin_params(system)
        self.scene = TwinScene.from_model(system.model if model is None else model, self.r, self.R)
        self.scene.check_camera(settings.camera)
        self.layout = Layout(settings.width, settings.height, settings.panel)
        timestep = float(getattr(system, "timestep", None) or system.default_dt)
        self.timing = frame_timing(settings, timestep)
        self.t_first = settings.start_time(system.params.get("torque"))
        self.t_last = self.t_first + (settings.nframes - 1) * self.timing.frame_dt
        self.nworkers = min(settings.n_workers(), settings.nframes)
        sample_dt = self.timing.frame_dt / self.timing.sub
        self.trace_n = min(MAX_TRACE, round(settings.trace / sample_dt)) if settings.trace > 0 else 0
        #: model time units per second of video (``speed`` rounded to whole engine steps per frame)
        self.speed = self.timing.frame_dt * settings.fps
        self.camera = self.scene.camera(settings.camera, self.layout.view_w / settings.height)
        self.disk_labels = self._disk_label_pixels()
        self.gl_info = ""

    def _disk_label_pixels(self) -> np.ndarray | None:
        """Pixel positions (3, 2) in the view of the disks' numbers (None for a fixed model camera)."""
        if self.camera.fixed is not None:
            return None
        from linkage.render.renderer import project_points

        fovy = self.camera.fovy if self.camera.fovy is not None else float(self.scene.model.vis.global_.fovy)
        return project_points(self.camera, fovy, self.layout.view_w, self.settings.height,
                              self.scene.label_points())

    def simulate(self, progress: Callable[[float], None] | None = None) -> Iterator[FrameData]:
        """The frames' simulation data (see :func:`simulate`)."""
        return simulate(self.system, self.settings, progress=progress)

    def frames(self, data) -> Iterator[tuple[FrameData, np.ndarray]]:
        """Render (in ``nworkers`` processes) and compose the frames of ``data`` (FrameData, in order)."""
        overlay = Overlay(self.layout, header_text(self.system, self.speed), t_start=self.t_first,
                          t_end=self.t_last, disk_labels=self.disk_labels)
        pending: deque = deque()
        trail: deque = deque(maxlen=max(self.trace_n + 1, 1))

        def tasks():
            for fd in data:
                trail.extend(fd.p0_new)
                pending.append(fd)
                yield fd.qpos, (np.array(trail) if self.trace_n > 0 else None)

        with _Frames(self.scene, self.settings, self.layout.view_w, self.nworkers) as fr:
            self.gl_info = fr.gl_info
            for view in fr.map(tasks()):
                fd = pending.popleft()
                yield fd, overlay.compose(view, fd.t, fd.W, fd.x[3:], fd.theta_new, fd.t_new)


def render_video(system, out, settings: VideoSettings, *, progress: bool | None = True,
                 file=None, steps: float | None = None) -> dict:
    """Render a video of twin ``system`` to ``out`` (.mp4); returns a summary dict.

    The summary has the path, frames, size, fps, the model times of the first and last frame,
    the effective speed, backend, GL renderer, workers, wall time and frames per second.
    ``progress``: tqdm bars on stderr (``file``); ``steps``: the planned engine steps, shown in
    the bar. The video is written under a temporary name and renamed onto ``out`` at the end
    (:class:`linkage.render.video.VideoWriter`): a failed render leaves no partial video.
    """
    from tqdm.auto import tqdm

    from linkage.outputs import steps_text
    from linkage.render.video import VideoWriter, check_output_path

    out = check_output_path(out)
    job = VideoJob(system, settings)
    settings = job.settings
    stream = file if file is not None else sys.stderr
    disable = not progress
    t0 = job.t_first
    start = time.perf_counter()
    frames = 0
    with tqdm(total=round(t0, 6), desc="transient", unit="t", file=stream, disable=disable or t0 == 0,
              leave=False, dynamic_ncols=True) as bar_skip, \
            VideoWriter(out, settings.width, settings.height, settings.fps, crf=settings.crf) as vw, \
            tqdm(total=settings.nframes, unit="frame", file=stream,
                 desc=f"render {out.name}" + ("" if steps is None else f" ({steps_text(steps)} steps)"),
                 disable=disable, leave=False, dynamic_ncols=True) as bar:
        data = job.simulate(progress=lambda dt: bar_skip.update(round(dt, 6)))
        for _fd, frame in job.frames(data):
            vw.add(frame)
            frames += 1
            bar.update(1)
    wall = time.perf_counter() - start
    return {
        "path": str(out), "frames": frames, "width": settings.width, "height": settings.height,
        "fps": settings.fps, "t_first": t0, "t_last": job.t_last,
        "speed": job.speed, "samples_per_frame": job.timing.sub,
        "backend": job.backend, "gl_renderer": job.gl_info, "workers": job.nworkers, "wall_s": wall,
        "frames_per_s": frames / wall if wall > 0 else float("nan"),
        "model_missing": list(job.scene.missing), "settings": asdict(settings),
    }
