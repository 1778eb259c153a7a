"""Choose the off-screen OpenGL backend (EGL from Mesa, else OSMesa) and create GL contexts."""

from __future__ import annotations

import os
import subprocess
import sys
from typing import Any

#: Backends tried, in order, when ``MUJOCO_GL`` is not set.
AUTO_ORDER = ("egl", "osmesa")
#: The backends this package can drive (``glfw`` needs a display).
SUPPORTED = ("egl", "osmesa", "glfw")
#: The Debian/Ubuntu packages that provide each backend.
PACKAGES = {
    "egl": "apt-get install libegl1 libgl1-mesa-dri",
    "osmesa": "apt-get install libosmesa6",
    "glfw": "apt-get install libglfw3 (and run under a display)",
}
_PYOPENGL_PLATFORM = {"egl": "egl", "osmesa": "osmesa", "glfw": None}

# The probe: create a 16x16 context, make it current and read back the renderer string.
_PROBE = """
import sys
name = sys.argv[1]
if name == "egl":
    from mujoco.egl import GLContext
elif name == "osmesa":
    from mujoco.osmesa import GLContext
else:
    from mujoco.glfw import GLContext
ctx = GLContext(16, 16)
ctx.make_current()
from OpenGL import GL
print(GL.glGetString(GL.GL_RENDERER).decode(), "|", GL.glGetString(GL.GL_VERSION).decode())
ctx.free()
"""

_chosen: dict[str, str] = {}


class BackendError(RuntimeError):
    """No off-screen OpenGL backend works on this machine."""


_prefetched: dict[str, subprocess.Popen] = {}


def _probe_cmd(name: str) -> tuple[list[str], dict[str, str]]:
    env = dict(os.environ, MUJOCO_GL=name)
    env.pop("PYOPENGL_PLATFORM", None)
    if _PYOPENGL_PLATFORM[name]:
        env["PYOPENGL_PLATFORM"] = _PYOPENGL_PLATFORM[name]
    return [sys.executable, "-c", _PROBE, name], env


def prefetch(name: str | None = None) -> None:
    """Start the probe of backend ``name`` in the background; :func:`probe` collects it.

    ``name`` defaults to the first one :func:`select_backend` tries. In the background the probe
    overlaps other start-up work.
    """
    want = (name or os.environ.get("MUJOCO_GL", "") or AUTO_ORDER[0]).strip().lower()
    if want not in SUPPORTED or want in _prefetched or want in _chosen \
            or os.environ.get("LINKAGE_GL_PROBED") == want:
        return
    cmd, env = _probe_cmd(want)
    _prefetched[want] = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                         text=True)


def probe(name: str, timeout: float = 60.0) -> tuple[bool, str]:
    """Try backend ``name`` in a subprocess; return ``(works, renderer-or-error text)``.

    A subprocess keeps a failing driver (or a crash) out of this process and leaves
    PyOpenGL's platform, which can be set only once per process, untouched.
    """
    if name not in SUPPORTED:
        raise ValueError(f"backend must be one of {', '.join(SUPPORTED)}, got {name!r}")
    proc = _prefetched.pop(name, None)
    if proc is None:
        cmd, env = _probe_cmd(name)
        proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        return False, f"{name}: probe timed out after {timeout:.0f} s"
    if proc.returncode == 0:
        return True, out.strip()
    lines = [ln for ln in (err or "").strip().splitlines() if ln.strip()]
    return False, f"{name}: {lines[-1] if lines else f'exit status {proc.returncode}'}"


def select_backend(prefer: str | None = None) -> str:
    """Pick the off-screen backend and export it as ``MUJOCO_GL`` / ``PYOPENGL_PLATFORM``.

    ``prefer`` (or an already-set ``MUJOCO_GL``) forces one backend; otherwise EGL is tried
    first and OSMesa second. The result is cached for the process (and inherited by worker
    processes through the environment). Raises :class:`BackendError` naming the system
    package to install when nothing works.
    """
    want = (prefer or os.environ.get("MUJOCO_GL", "")).strip().lower()
    if want in _chosen:
        return _chosen[want]
    if want and want not in SUPPORTED:
        raise ValueError(f"MUJOCO_GL / backend must be one of {', '.join(SUPPORTED)} for "
                         f"rendering, got {want!r}; unset MUJOCO_GL to choose automatically")
    pyopengl = os.environ.get("PYOPENGL_PLATFORM", "").strip().lower()
    candidates = (want,) if want else AUTO_ORDER
    errors = []
    for name in candidates:
        if pyopengl and _PYOPENGL_PLATFORM[name] and pyopengl != _PYOPENGL_PLATFORM[name]:
            errors.append(f"{name}: PYOPENGL_PLATFORM={pyopengl!r} conflicts (unset it)")
            continue
        if os.environ.get("LINKAGE_GL_PROBED") == name:
            ok, text = True, "probed by the parent process"
        else:
            ok, text = probe(name)
        if ok:
            _export(name)
            _chosen[want] = name
            _chosen[name] = name
            return name
        errors.append(text)
    hint = "; ".join(f"for {n}: {PACKAGES[n]}" for n in candidates)
    raise BackendError(
        "no off-screen OpenGL backend works (" + " | ".join(errors) + "). Install the system "
        f"libraries as root ({hint}), or `bash scripts/setup.sh` as root, then retry.")


def _export(name: str) -> None:
    os.environ["MUJOCO_GL"] = name
    os.environ["LINKAGE_GL_PROBED"] = name
    if _PYOPENGL_PLATFORM[name]:
        os.environ["PYOPENGL_PLATFORM"] = _PYOPENGL_PLATFORM[name]


def gl_context_class(name: str | None = None) -> Any:
    """The ``GLContext`` class of backend ``name`` (default: :func:`select_backend`).

    Imported from ``mujoco.egl`` / ``mujoco.osmesa`` directly, so it works even when
    ``mujoco`` itself was imported before ``MUJOCO_GL`` was set.
    """
    name = name or select_backend()
    if name == "egl":
        from mujoco.egl import GLContext
    elif name == "osmesa":
        from mujoco.osmesa import GLContext
    elif name == "glfw":
        from mujoco.glfw import GLContext
    else:
        raise ValueError(f"backend must be one of {', '.join(SUPPORTED)}, got {name!r}")
    return GLContext


def renderer_string() -> str:
    """``GL_RENDERER | GL_VERSION`` of the current context (call with a context current)."""
    from OpenGL import GL

    return f"{GL.glGetString(GL.GL_RENDERER).decode()} | {GL.glGetString(GL.GL_VERSION).decode()}"


def install(prefer: str | None = None) -> str:
    """:func:`select_backend`, and make ``mujoco.Renderer`` use it; returns the name.

    The renderer uses it even if ``mujoco`` was imported before ``MUJOCO_GL`` was set (its GL
    context class is bound at import time).
    """
    name = select_backend(prefer)
    if "mujoco" in sys.modules:
        import importlib

        cls = gl_context_class(name)
        for mod in ("mujoco.rendering.classic.gl_context", "mujoco.gl_context"):
            try:
                m = importlib.import_module(mod)
            except ImportError:  # pragma: no cover - other mujoco layouts
                continue
            if getattr(m, "GLContext", None) is not cls:
                m.GLContext = cls
    return name
