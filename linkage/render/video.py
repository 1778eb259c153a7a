"""MP4 (H.264, yuv420p) writing and reading with mediapy and the ffmpeg of imageio-ffmpeg."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

_configured: list[str] = []


def ffmpeg_exe() -> str:
    """Path of the ffmpeg binary shipped by the Python package imageio-ffmpeg (never a system one)."""
    try:
        import imageio_ffmpeg
    except ImportError as exc:  # pragma: no cover - a declared dependency
        raise RuntimeError("imageio-ffmpeg is missing: run `bash scripts/setup.sh` "
                           "(pyproject pins imageio-ffmpeg>=0.5,<0.8)") from exc
    return imageio_ffmpeg.get_ffmpeg_exe()


def configure_mediapy():
    """Point mediapy at imageio-ffmpeg's ffmpeg; returns the ``mediapy`` module."""
    import mediapy

    if not _configured:
        _configured.append(ffmpeg_exe())
    mediapy.set_ffmpeg(_configured[0])
    return mediapy


def use_bundled_ffmpeg() -> str:
    """Make ``mediapy`` (``mediapy.read_video``, ``show_video``, ...) use the ffmpeg shipped by imageio-ffmpeg.

    Out of the box mediapy looks for a program ``ffmpeg`` on PATH, which the project does not
    install ("Program 'ffmpeg' is not found"); after this one call it reads and writes with the
    binary that ``linkage render`` uses. Returns that binary's path. Also available as
    ``linkage.render.use_bundled_ffmpeg``.
    """
    configure_mediapy()
    return _configured[0]


def check_output_path(path: str | os.PathLike) -> Path:
    """Validate an output video path: suffix ``.mp4``, an existing writable directory.

    Returns the path as :class:`Path`; raises ``ValueError`` / ``PermissionError`` /
    ``IsADirectoryError`` / ``FileNotFoundError`` / ``NotADirectoryError`` with a message saying
    how to fix it.
    """
    p = Path(path).expanduser()
    if p.is_dir():
        raise IsADirectoryError(f"--out {str(path)!r} is a directory; give a file name such as "
                                f"{str(p / 'linkage.mp4')!r}")
    if p.suffix.lower() != ".mp4":
        raise ValueError(f"--out must name an .mp4 file (H.264 in MP4), got {str(path)!r}")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        above = parent
        while not above.exists() and above != above.parent:
            above = above.parent
        if above.exists() and not above.is_dir():
            raise NotADirectoryError(f"--out {str(path)!r}: {str(above)!r} is a file, not a "
                                     "directory; choose another path")
        raise FileNotFoundError(f"--out {str(path)!r}: directory {str(parent)!r} does not exist "
                                "(create it first)")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise PermissionError(f"--out {str(path)!r}: directory {str(parent)!r} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise PermissionError(f"--out {str(path)!r}: the file exists and is not writable")
    return p


def check_crf(crf: float) -> None:
    """Raise ``ValueError`` unless ``crf`` is in x264's range 0..51."""
    if isinstance(crf, bool) or not isinstance(crf, (int, float, np.integer, np.floating)) \
            or not (np.isfinite(crf) and 0 <= crf <= 51):
        raise ValueError(f"crf (x264's constant rate factor) must be in 0..51, lower = better, got {crf!r}")


def check_size(width: int, height: int) -> None:
    """Raise ``ValueError`` unless width and height are even and in 16..4096 (yuv420p needs even)."""
    for name, v in (("width", width), ("height", height)):
        if not (isinstance(v, (int, np.integer)) and 16 <= v <= 4096):
            raise ValueError(f"video {name} must be an integer in 16..4096 pixels, got {v!r}")
        if v % 2:
            raise ValueError(f"video {name} must be even for H.264 yuv420p, got {v}; "
                             f"use {v + 1} or {v - 1}")


class VideoWriter:
    """Stream RGB frames (``(height, width, 3)`` uint8) into an H.264 yuv420p MP4.

    Use as a context manager; ``add(frame)`` appends one frame. ``crf`` is x264's constant
    rate factor (0..51, lower is better quality, 18..28 sensible), ``preset`` its speed preset.
    The frames go to a temporary file in the same folder (``.NAME.PID.partial.mp4``), renamed onto
    ``path`` when the block ends without an error and deleted when it fails, so a failed render
    leaves no partial video (and an earlier video at ``path`` stays as it was).
    """

    def __init__(self, path: str | os.PathLike, width: int, height: int, fps: float, *,
                 crf: float = 20.0, preset: str = "superfast") -> None:
        check_size(width, height)
        if not (np.isfinite(fps) and 1 <= fps <= 240):
            raise ValueError(f"fps must be in 1..240 frames per second, got {fps!r}")
        check_crf(crf)
        self.path = check_output_path(path)
        self.tmp_path = self.path.with_name(f".{self.path.stem}.{os.getpid()}.partial.mp4")
        self.width, self.height, self.fps = int(width), int(height), float(fps)
        self.frames = 0
        media = configure_mediapy()
        self._writer = media.VideoWriter(
            self.tmp_path, (self.height, self.width), codec="h264", fps=self.fps, crf=crf,
            encoded_format="yuv420p", ffmpeg_args=["-preset", preset, "-movflags", "+faststart"])

    def __enter__(self) -> VideoWriter:
        try:
            self._writer.__enter__()
        except BaseException:
            self.tmp_path.unlink(missing_ok=True)
            raise
        return self

    def add(self, frame: np.ndarray) -> None:
        """Append one ``(height, width, 3)`` uint8 frame."""
        if frame.shape != (self.height, self.width, 3) or frame.dtype != np.uint8:
            raise ValueError(f"frame must be ({self.height}, {self.width}, 3) uint8, "
                             f"got {frame.shape} {frame.dtype}")
        self._writer.add_image(frame)
        self.frames += 1

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            self._writer.__exit__(exc_type, exc, tb)
            if exc_type is None:
                os.replace(self.tmp_path, self.path)
        finally:
            self.tmp_path.unlink(missing_ok=True)


def read_video(path: str | os.PathLike) -> np.ndarray:
    """Decode a video into a ``(frames, height, width, 3)`` uint8 array (with the same ffmpeg)."""
    media = configure_mediapy()
    return np.asarray(media.read_video(Path(path)))


def read_frame(path: str | os.PathLike, index: int) -> np.ndarray:
    """Frame ``index`` (0-based; clipped to the last one) of a video, ``(height, width, 3)`` uint8.

    Decodes only up to it.
    """
    media = configure_mediapy()
    last = None
    with media.VideoReader(Path(path)) as r:
        for i, frame in enumerate(r):
            last = frame
            if i >= index:
                break
    if last is None:
        raise ValueError(f"{path} has no frames")
    return np.asarray(last)


def video_info(path: str | os.PathLike) -> dict:
    """``{"frames", "width", "height", "fps"}`` of a video, from its header (no full decode)."""
    media = configure_mediapy()
    with media.VideoReader(Path(path)) as r:
        h, w = r.shape
        return {"frames": int(r.num_images), "width": int(w), "height": int(h), "fps": float(r.fps)}
