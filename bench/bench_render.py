"""Frames per second of the video pipeline vs MuJoCo's renderer at its default quality, 640x480, same model.

Run: ``.venv/bin/python bench/bench_render.py [--frames N] [--size WxH] [--repeat K]``.

Both sides render the shipped ``models/triple_linkage/scene.xml`` (the twin with its lights,
floor and skybox) in the same poses, taken from one simulation of the twin, so physics is not
timed. Baseline: ``mujoco.Renderer`` with the model's default quality (shadows from both lights,
floor reflection, skybox, ``offsamples`` = 4) and the scene's ``top`` camera: update_scene +
render per frame. Ours: :class:`linkage.render.pipeline.VideoJob` (no shadows, reflections or
skybox; anti-aliasing by the fxaa edge blend or 4x multisampling; decorations, side panel, P0
trace) composed and encoded to H.264 MP4, in one process and in two; also the renderer alone.
The ratio is pipeline fps / baseline fps, all measured in this run, interleaved.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _baseline(model, qpos, width: int, height: int) -> float:
    import mujoco

    data = mujoco.MjData(model)
    with mujoco.Renderer(model, height, width) as r:
        def frame(q):
            data.qpos[:] = q
            mujoco.mj_kinematics(model, data)
            mujoco.mj_camlight(model, data)
            r.update_scene(data, camera="top")
            return r.render()

        frame(qpos[0])  # warm-up (shaders, shadow map)
        t = time.perf_counter()
        for q in qpos:
            frame(q)
        return len(qpos) / (time.perf_counter() - t)


def _renderer_only(model, qpos, width: int, height: int, scene, aa: str) -> float:
    import mujoco

    from linkage.render.renderer import FrameRenderer

    with FrameRenderer(scene.model, width, height, quality="fast", aa=aa,
                       camera=scene.camera("top", width / height)) as r:
        data = mujoco.MjData(r.model)

        def frame(q):
            data.qpos[:] = q
            mujoco.mj_kinematics(r.model, data)
            mujoco.mj_camlight(r.model, data)
            return r.render(data, scene.decorate)

        frame(qpos[0])
        t = time.perf_counter()
        for q in qpos:
            frame(q)
        return len(qpos) / (time.perf_counter() - t)


def _pipeline(system, model, data, settings) -> tuple[float, int]:
    from linkage.render.pipeline import VideoJob
    from linkage.render.video import VideoWriter, read_video

    job = VideoJob(system, settings, model=model)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.mp4"
        t = time.perf_counter()
        with VideoWriter(out, settings.width, settings.height, settings.fps, crf=settings.crf) as vw:
            for _fd, frame in job.frames(data):
                vw.add(frame)
        dt = time.perf_counter() - t
        n = read_video(out).shape[0]
    assert n == len(data), (n, len(data))
    return len(data) / dt, job.nworkers


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark with the command-line arguments ``argv``, print the results, return 0."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=90, help="frames per measurement (default: 90)")
    ap.add_argument("--size", default="640x480", help="WxH (default: 640x480)")
    ap.add_argument("--repeat", type=int, default=3,
                    help="interleaved measurements per variant; the median is shown (default: 3)")
    args = ap.parse_args(argv)
    width, height = (int(v) for v in args.size.lower().split("x"))

    from linkage.render.backend import select_backend

    backend = select_backend()
    import mujoco

    from linkage.render.pipeline import VideoJob, VideoSettings
    from linkage.twin import SCENE_XML, make_twin

    model = mujoco.MjModel.from_xml_path(str(SCENE_XML))
    # the poses: the conservative twin (same geometry as the shipped model) at W = 0.3
    system = make_twin(torque="none", W=0.3)
    assert system.model.nq == model.nq
    settings = VideoSettings(width=width, height=height, fps=30, seconds=args.frames / 30, speed=10,
                             panel=True)
    t = time.perf_counter()
    data = list(VideoJob(system, settings, model=model).simulate())
    t_sim = time.perf_counter() - t
    qpos = [fd.qpos for fd in data]
    scene = VideoJob(system, settings, model=model).scene
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    q = model.vis.quality
    print(f"backend {backend}, {cores} cores, {len(data)} frames at {width}x{height}; "
          f"model {SCENE_XML.name}: {model.nlight} lights, offsamples={q.offsamples}, "
          f"shadowsize={q.shadowsize}")
    print(f"(physics, not timed below: {len(data) / t_sim:.1f} frames/s of simulation)")

    nw = max(2, settings.n_workers())

    def pipe(**kw):
        return lambda: _pipeline(system, model, data, VideoSettings(**{**settings.__dict__, **kw}))[0]

    nbase = min(len(qpos), 30)  # the baseline is slow: fewer frames, same poses
    variants = {
        "base": ("baseline: mujoco.Renderer, default quality, render only",
                 lambda: _baseline(model, qpos[:nbase], width, height)),
        "r_fxaa": (f"ours: FrameRenderer fast + fxaa, render only, {width}x{height} view",
                   lambda: _renderer_only(model, qpos, width, height, scene, "fxaa")),
        "r_msaa": (f"ours: FrameRenderer fast + 4x msaa, render only, {width}x{height} view",
                   lambda: _renderer_only(model, qpos, width, height, scene, "msaa")),
        "p_panel": ("ours: pipeline (render+panel+encode MP4), fxaa, 1 process", pipe(workers=1)),
        "p_nopanel": ("ours: pipeline --no-panel (full-frame view), fxaa, 1 process",
                      pipe(workers=1, panel=False)),
        "p_msaa": ("ours: pipeline, 4x msaa, 1 process", pipe(workers=1, aa="msaa")),
        "p_par": (f"ours: pipeline, fxaa, {nw} processes", pipe(workers=nw)),
    }
    # interleaved repeats, so that a change of the machine's load hits every variant alike
    runs: dict[str, list[float]] = {k: [] for k in variants}
    for _ in range(max(1, args.repeat)):
        for k, (_name, fn) in variants.items():
            runs[k].append(fn())
    med = {k: statistics.median(v) for k, v in runs.items()}
    for k, (name, _fn) in variants.items():
        spread = ", ".join(f"{x:.1f}" for x in runs[k])
        print(f"  {name:62s} {med[k]:7.1f} fps  ({spread})")
    base = med["base"]
    auto = settings.n_workers()
    ours = med["p_panel"] if auto == 1 else med["p_par"]
    print(f"ratio, our pipeline as `linkage render` runs it by default here ({auto} process(es), "
          f"fxaa, panel) / MuJoCo's default renderer: {ours / base:.1f}x (target >= 5x)")
    print(f"       --no-panel (a {width}x{height} 3-D view like the baseline's): "
          f"{med['p_nopanel'] / base:.1f}x; 4x msaa: {med['p_msaa'] / base:.1f}x; "
          f"{nw} processes: {med['p_par'] / base:.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
