#!/usr/bin/env bash
# Set up triple-linkage in a project-local virtual environment (.venv). Idempotent:
# a second run with an unchanged pyproject.toml only re-checks and returns in about a second.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
VENV=.venv

# 1. System libraries for off-screen rendering (EGL from Mesa). MuJoCo's renderer needs
#    libEGL + a Mesa driver; OSMesa (libosmesa6) is the fallback.
need_gl=0
if ! ldconfig -p 2>/dev/null | grep -q 'libEGL.so.1'; then need_gl=1; fi
if ! ls /usr/lib/*/dri/swrast_dri.so /usr/lib/*/dri/kms_swrast_dri.so /usr/lib/*/dri/libdril_dri.so >/dev/null 2>&1 \
   && ! ldconfig -p 2>/dev/null | grep -q 'libOSMesa'; then need_gl=1; fi
if [ "$need_gl" = 1 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "[setup] installing EGL/Mesa for off-screen rendering (apt-get install libegl1 libgl1-mesa-dri libosmesa6)" >&2
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libegl1 libgl1-mesa-dri libosmesa6 >/dev/null
  else
    echo "[setup] WARNING: off-screen rendering needs EGL from Mesa. Run as root:" >&2
    echo "          apt-get install libegl1 libgl1-mesa-dri libosmesa6" >&2
    echo "        Everything except 'linkage render' works without it." >&2
  fi
fi

# 2. The virtual environment and the package (editable), re-installed only when pyproject changes.
if [ ! -x "$VENV/bin/python" ]; then
  echo "[setup] creating $VENV" >&2
  "$PY" -m venv "$VENV"
fi
stamp="$VENV/.triple-linkage-installed"
want="$(sha256sum pyproject.toml | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "[setup] installing triple-linkage and its dependencies into $VENV" >&2
  "$VENV/bin/python" -m pip install -q --upgrade pip >&2
  "$VENV/bin/python" -m pip install -q -e ".[dev]" >&2
  echo "$want" > "$stamp"
fi
"$VENV/bin/python" -c "import linkage, analysis, mujoco" >/dev/null
echo "[setup] ready: $VENV (mujoco $("$VENV/bin/python" -c 'import mujoco; print(mujoco.__version__)'))" >&2
