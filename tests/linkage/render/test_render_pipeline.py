"""Video timing and the simulation feeding the frames (no GL needed)."""

from __future__ import annotations

import numpy as np
import pytest

from linkage.render.pipeline import (
    DEFAULT_START_WITH_TORQUE,
    MAX_SAMPLE_DT,
    VideoSettings,
    frame_timing,
    header_text,
    simulate,
)


@pytest.mark.parametrize("speed", [0.05, 0.3, 1.0, 10.0, 37.0, 200.0])
@pytest.mark.parametrize("fps", [10.0, 24.0, 30.0, 60.0])
def test_frame_timing(speed, fps):
    dt = 1e-3
    tim = frame_timing(VideoSettings(speed=speed, fps=fps), dt)
    steps = tim.sample_steps()
    assert len(steps) == tim.sub and sum(steps) == tim.total and min(steps) >= 1
    # the model time per frame is speed / fps to within half an engine step (or one step, at least)
    assert abs(tim.frame_dt - speed / fps) <= max(dt / 2 + 1e-12, dt - speed / fps)
    # samples are at most MAX_SAMPLE_DT apart (up to 16 samples a frame)
    assert max(steps) * dt <= MAX_SAMPLE_DT + dt or tim.sub == 16


def test_start_default_skips_the_transient_only_with_a_torque_law():
    s = VideoSettings()
    assert s.start_time("none") == 0.0
    assert s.start_time("self") == s.start_time("energy") == DEFAULT_START_WITH_TORQUE
    assert VideoSettings(start=3.0).start_time("self") == 3.0


def test_frames_and_workers():
    assert VideoSettings(seconds=2.0, fps=30.0).nframes == 60
    assert VideoSettings(seconds=1.0, fps=10.0).n_workers() == 1  # short clip: no process pool
    assert VideoSettings(workers=3).n_workers() == 3
    with pytest.raises(ValueError, match="workers"):
        VideoSettings(workers=0).check()
    with pytest.raises(ValueError, match="start"):
        VideoSettings(start=-1.0).check()
    with pytest.raises(ValueError, match="trace"):
        VideoSettings(trace=float("nan")).check()
    with pytest.raises(ValueError, match="quality"):
        VideoSettings(quality="ultra").check()


def test_simulation_times_states_and_samples():
    from linkage.twin import make_twin

    twin = make_twin(torque="none", W=0.3)
    s = VideoSettings(fps=10.0, seconds=0.5, speed=4.0, start=1.0)
    tim = frame_timing(s, twin.timestep)
    data = list(simulate(twin, s))
    assert len(data) == 5
    t = np.array([fd.t for fd in data])
    assert np.allclose(t, 1.0 + tim.frame_dt * np.arange(5), atol=1e-9)
    # each frame's samples end at the frame's state, and W is the kinetic energy of theta_dot
    for fd in data[1:]:
        assert fd.theta_new.shape == (tim.sub, 3) and np.allclose(fd.theta_new[-1], fd.x[:3])
        assert fd.t_new[-1] == pytest.approx(fd.t)
        assert fd.W == pytest.approx(0.5 * float(fd.x[3:] @ fd.x[3:]))
    # the same seed gives the same clip (frames are reproducible)
    again = list(simulate(make_twin(torque="none", W=0.3), s))
    assert all(np.array_equal(a.qpos, b.qpos) for a, b in zip(data, again))


def test_header_names_the_law_and_parameters():
    from types import SimpleNamespace

    h = header_text(SimpleNamespace(params={"torque": "self", "mu": 0.06, "nu": 1.5, "r": 0.1}))
    assert "law (18)" in h and "μ=0.06" in h and "ν=1.5" in h and "r=0.1" in h
