"""Choice of the off-screen GL backend: EGL first, OSMesa second, errors that name the packages."""

from __future__ import annotations

import pytest

from linkage.render import backend


@pytest.fixture
def fresh(monkeypatch):
    """No cached choice and no MUJOCO_GL / PYOPENGL_PLATFORM in the environment."""
    monkeypatch.setattr(backend, "_chosen", {})
    monkeypatch.setattr(backend, "_prefetched", {})
    for var in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "LINKAGE_GL_PROBED"):
        monkeypatch.delenv(var, raising=False)
    return monkeypatch


def test_auto_order_prefers_egl(fresh):
    tried = []

    def fake(name, timeout=60.0):
        tried.append(name)
        return name == "osmesa", "fake"

    fresh.setattr(backend, "probe", fake)
    assert backend.select_backend() == "osmesa"
    assert tried == ["egl", "osmesa"]
    import os

    assert os.environ["MUJOCO_GL"] == "osmesa" and os.environ["PYOPENGL_PLATFORM"] == "osmesa"


def test_error_names_the_system_packages(fresh):
    fresh.setattr(backend, "probe", lambda name, timeout=60.0: (False, f"{name}: no driver"))
    with pytest.raises(backend.BackendError) as exc:
        backend.select_backend()
    msg = str(exc.value)
    assert "apt-get install libegl1 libgl1-mesa-dri" in msg and "apt-get install libosmesa6" in msg
    assert "egl: no driver" in msg and "osmesa: no driver" in msg


def test_forced_backend_names_only_its_package(fresh):
    fresh.setenv("MUJOCO_GL", "osmesa")
    fresh.setattr(backend, "probe", lambda name, timeout=60.0: (False, f"{name}: missing"))
    with pytest.raises(backend.BackendError, match="libosmesa6") as exc:
        backend.select_backend()
    assert "libegl1" not in str(exc.value)


def test_invalid_backend_name(fresh):
    fresh.setenv("MUJOCO_GL", "vulkan")
    with pytest.raises(ValueError, match="MUJOCO_GL"):
        backend.select_backend()
    with pytest.raises(ValueError, match="backend must be one of"):
        backend.probe("dx12")


def test_conflicting_pyopengl_platform(fresh):
    fresh.setenv("PYOPENGL_PLATFORM", "glx")
    fresh.setattr(backend, "probe", lambda name, timeout=60.0: (True, "never called"))
    with pytest.raises(backend.BackendError, match="PYOPENGL_PLATFORM"):
        backend.select_backend()


@pytest.mark.render
def test_a_real_backend_works():
    name = backend.select_backend()
    assert name in backend.AUTO_ORDER or name == "glfw"
    ok, text = backend.probe(name)
    assert ok, text
    assert "|" in text  # "GL_RENDERER | GL_VERSION"
