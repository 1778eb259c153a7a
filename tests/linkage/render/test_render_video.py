"""MP4 writing/reading with mediapy and imageio-ffmpeg's ffmpeg: round trip, codec, size and path checks."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from linkage.render import video


def _bars(n: int, h: int = 48, w: int = 64) -> np.ndarray:
    """N frames with a white bar moving right over a dark-blue background."""
    f = np.zeros((n, h, w, 3), np.uint8)
    f[...] = (20, 30, 90)
    for i in range(n):
        x0 = (i * 4) % (w - 8)
        f[i, :, x0:x0 + 8] = 255
    return f


def test_ffmpeg_comes_from_imageio_ffmpeg():
    import imageio_ffmpeg
    import mediapy

    exe = Path(video.ffmpeg_exe())
    pkg = Path(imageio_ffmpeg.__file__).parent
    assert exe.is_file() and pkg in exe.parents, f"{exe} is not imageio-ffmpeg's binary"
    major, minor = (int(p) for p in imageio_ffmpeg.__version__.split(".")[:2])
    assert (major, minor) < (0, 8), "imageio-ffmpeg 0.8 breaks mediapy.read_video (pyproject pins <0.8)"
    video.configure_mediapy()
    assert Path(mediapy._config.ffmpeg_name_or_path) == exe


def test_round_trip_h264_yuv420p(tmp_path):
    frames = _bars(12)
    out = tmp_path / "bars.mp4"
    with video.VideoWriter(out, 64, 48, fps=12) as w:
        for f in frames:
            w.add(f)
    assert w.frames == 12
    back = video.read_video(out)
    assert back.shape == frames.shape and back.dtype == np.uint8
    err = np.abs(back.astype(int) - frames.astype(int)).mean(axis=(1, 2, 3))
    assert err.max() < 8.0, f"decoded frames differ from the written ones: mean |error| {err}"
    # the bar is where it was written, frame by frame (decoding order and content)
    cols = back[:, 24, :, :].astype(int).sum(axis=-1).argmax(axis=1)
    assert np.all(np.abs(cols - np.array([(i * 4) % 56 + 3.5 for i in range(12)])) <= 4.5)
    info = video.video_info(out)
    assert info == {"frames": 12, "width": 64, "height": 48, "fps": 12.0}
    probe = subprocess.run([video.ffmpeg_exe(), "-hide_banner", "-i", str(out)],
                           capture_output=True, text=True).stderr
    assert "Video: h264" in probe and "yuv420p" in probe, probe


def test_frame_shape_is_checked(tmp_path):
    with video.VideoWriter(tmp_path / "a.mp4", 64, 48, fps=10) as w:
        w.add(_bars(1)[0])
        with pytest.raises(ValueError, match=r"\(48, 64, 3\) uint8"):
            w.add(np.zeros((48, 62, 3), np.uint8))


@pytest.mark.parametrize(("w", "h", "msg"), [(65, 48, "width must be even"), (64, 47, "height must be even"),
                                            (8, 48, "16..4096"), (64, 10000, "16..4096")])
def test_bad_sizes(tmp_path, w, h, msg):
    with pytest.raises(ValueError, match=msg):
        video.VideoWriter(tmp_path / "a.mp4", w, h, fps=10)


def test_bad_fps(tmp_path):
    with pytest.raises(ValueError, match="fps"):
        video.VideoWriter(tmp_path / "a.mp4", 64, 48, fps=0)


def test_bad_paths(tmp_path):
    with pytest.raises(ValueError, match=r"\.mp4"):
        video.check_output_path(tmp_path / "a.avi")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        video.check_output_path(tmp_path / "missing" / "a.mp4")
    with pytest.raises(IsADirectoryError, match="is a directory"):
        video.check_output_path(tmp_path)
    assert video.check_output_path(tmp_path / "ok.MP4") == tmp_path / "ok.MP4"


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_unwritable_directory(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(PermissionError, match="not writable"):
            video.check_output_path(ro / "a.mp4")
    finally:
        ro.chmod(0o700)
