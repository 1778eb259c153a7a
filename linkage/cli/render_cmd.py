"""Render an MP4 video (H.264, yuv420p) of the MuJoCo twin off screen: disks, rods, P0's trace, readouts."""

from __future__ import annotations

import argparse
import re

from linkage.cli.common import (
    CLIError,
    add_max_steps_option,
    add_output_options,
    add_system_options,
    check_output_file,
    check_steps,
    emit,
    finite_float,
    float_in,
    int_in,
    seed_type,
)

DEFAULTS = {"seconds": 10.0, "fps": 30.0, "size": (640, 480), "speed": 10.0, "camera": "top"}


def size_type(text: str) -> tuple[int, int]:
    """Argparse type of ``--size``: ``WxH`` in pixels, both even (H.264 yuv420p)."""
    m = re.fullmatch(r"\s*(\d+)\s*[xX×]\s*(\d+)\s*", text)
    if not m:
        raise argparse.ArgumentTypeError(f"{text!r} is not WIDTHxHEIGHT in pixels, e.g. 640x480")
    w, h = int(m.group(1)), int(m.group(2))
    from linkage.render.video import check_size

    try:
        check_size(w, h)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return w, h


def register(p: argparse.ArgumentParser) -> None:
    """Add the options of ``linkage render``."""
    add_system_options(p, default_system="twin", systems=("twin",))
    g = p.add_argument_group("video")
    g.add_argument("--out", default="linkage.mp4", metavar="FILE.mp4",
                   help="output video file (default: linkage.mp4)")
    g.add_argument("--seconds", type=finite_float, default=DEFAULTS["seconds"],
                   help="video length in seconds (default: %(default)s)")
    g.add_argument("--fps", type=finite_float, default=DEFAULTS["fps"],
                   help="frames per second (default: %(default)s)")
    g.add_argument("--size", type=size_type, default=DEFAULTS["size"], metavar="WxH",
                   help="frame size in pixels, even numbers (default: 640x480)")
    g.add_argument("--speed", type=finite_float, default=DEFAULTS["speed"],
                   help="model time units per video second: < 1 slow motion, > 1 time lapse "
                        "(default: %(default)s)")
    g.add_argument("--start", type=finite_float, default=None,
                   help="model time skipped before the first frame, to pass the transient "
                        "(default: 80 with a torque law, 0 without)")
    g.add_argument("--camera", default=DEFAULTS["camera"],
                   help="top (down the axles) or oblique, the views of models/triple_linkage/"
                        "scene.xml (tilted: the same as oblique), or the name of a camera of the "
                        "model (default: %(default)s)")
    g.add_argument("--panel", action=argparse.BooleanOptionalAction, default=True,
                   help="side panel with the readouts and the trajectory over the Schwarz surface "
                        "(--no-panel: readouts over the view) (default: on)")
    g.add_argument("--trace", type=finite_float, default=30.0,
                   help="model time covered by the trace of P0; 0 for none (default: %(default)s)")
    g.add_argument("--quality", choices=("fast", "default"), default="fast",
                   help="fast: no shadows, reflections or skybox; default: MuJoCo's own settings "
                        "(much slower in software) (default: %(default)s)")
    g.add_argument("--aa", choices=("fxaa", "msaa", "none"), default="fxaa",
                   help="anti-aliasing with --quality fast: fxaa = a cheap edge blend after "
                        "rendering, msaa = 4x multisampling (about twice the rendering time in "
                        "software), none (default: %(default)s)")
    g.add_argument("--workers", type=int_in(1, 64, " (rendering processes)"), default=None,
                   help="rendering processes (default: min(4, cores/2) on 4+ cores for clips of "
                        "48+ frames, else 1)")
    g.add_argument("--seed", type=seed_type, default=0,
                   help="seed of the initial state, an integer >= 0 (default: 0)")
    g.add_argument("--crf", type=float_in(0, 51, " (x264's constant rate factor)"), default=20.0,
                   help="x264 constant rate factor, 0..51, lower = better (default: %(default)s)")
    add_max_steps_option(p)
    add_output_options(p)


def plan_steps(args: argparse.Namespace, system, settings) -> float:
    """Engine steps of the video (the skipped start, then every frame); CLIError beyond --max-steps."""
    from linkage.render.pipeline import frame_timing

    h = float(system.timestep)
    per_frame = frame_timing(settings, h).total
    start = settings.start_time(system.params.get("torque"))
    parts = [(f"--start {start:g}", start / h),
             (f"--seconds {settings.seconds:g} at --speed {settings.speed:g}", settings.nframes * per_frame)]
    return check_steps(args, parts, unit=f"engine steps of {h:g}",
                       fix="shorten --start, --seconds or --speed")


def run(args: argparse.Namespace) -> int:
    """Build the twin, render the video, print a summary."""
    from linkage.cli.common import make_system_from_args, system_params
    from linkage.render.backend import BackendError, prefetch, select_backend
    from linkage.render.pipeline import VideoSettings, render_video

    out = check_output_file(args.out, "--out", suffixes=(".mp4",))
    prefetch()  # the GL probe runs while the twin is built
    w, h = args.size
    settings = VideoSettings(width=w, height=h, fps=args.fps, seconds=args.seconds, speed=args.speed,
                             start=args.start, panel=args.panel, camera=args.camera,
                             quality=args.quality, aa=args.aa, workers=args.workers, trace=args.trace,
                             seed=args.seed, crf=args.crf).check()
    system = make_system_from_args(args)
    steps = plan_steps(args, system, settings)
    try:
        select_backend()
    except BackendError as exc:
        raise CLIError(str(exc)) from None
    summary = render_video(system, out, settings, progress=not args.quiet, steps=steps)
    summary["system"] = {"name": "twin", **system_params(args)}
    emit(summary, args)
    return 0
