"""Choose the headless OpenGL backend before `mujoco` is imported.

MuJoCo picks its GL platform from the environment variable MUJOCO_GL once, when it is
imported, and with no working GL library `import mujoco` itself fails for `egl` or
`osmesa`. So the backend is probed in a subprocess (which may fail without harm) and
MUJOCO_GL is set before this process imports mujoco. A user's own MUJOCO_GL is
honoured: it is probed, never replaced.
"""

from __future__ import annotations

import os
import subprocess
import sys
from typing import Callable

from ..errors import GLError  # noqa: F401 (re-exported)

#: Backends tried in order when the user has not set MUJOCO_GL.
ORDER = ("egl", "osmesa")
#: What each backend needs on Debian/Ubuntu.
PACKAGES = {"egl": "libegl1 libopengl0 libgl1-mesa-dri", "osmesa": "libosmesa6",
            "glfw": "a display (or xvfb) and libgl1"}

# A real (tiny) render, not only a context: with MUJOCO_GL=glx and no display a
# GLContext can be made while mjr_makeContext then fails.
_PROBE = ("import mujoco; m = mujoco.MjModel.from_xml_string('<mujoco/>'); "
          "r = mujoco.Renderer(m, 16, 16); r.render(); r.close()")



def probe(backend: str, timeout: float = 60.0) -> tuple[bool, str]:
    """(works, last error line) for rendering with MUJOCO_GL=backend, in a subprocess."""
    env = {**os.environ, "MUJOCO_GL": backend}
    if backend == "osmesa":
        env.setdefault("PYOPENGL_PLATFORM", "osmesa")
    try:
        proc = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True,
                              text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return False, f"probe timed out after {timeout:g} s"
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
    return proc.returncode == 0, lines[-1] if lines else ""


def choose(env: dict[str, str] | None = None,
           probe_fn: Callable[[str], tuple[bool, str]] = probe) -> str:
    """The backend to use: the user's MUJOCO_GL if set and working, else EGL, else OSMesa.

    Raises:
      GLError: naming what failed and the packages to install.
    """
    env = os.environ if env is None else env
    user = env.get("MUJOCO_GL", "").strip().lower()
    candidates = (user,) if user else ORDER
    errors = []
    for backend in candidates:
        ok, why = probe_fn(backend)
        if ok:
            return backend
        errors.append(f"{backend}: {why or 'failed'}")
    if user:
        hint = PACKAGES.get(user, "the libraries that backend needs")
        raise GLError(f"MUJOCO_GL={user} cannot render here ({errors[0]}); install {hint}, "
                      "or unset MUJOCO_GL to let mjbound try EGL then OSMesa")
    raise GLError("no headless OpenGL backend works here (" + "; ".join(errors) + "). "
                  "Install EGL (Debian/Ubuntu: apt-get install "
                  f"{PACKAGES['egl']}) or OSMesa (apt-get install {PACKAGES['osmesa']})")


def ensure(probe_fn: Callable[[str], tuple[bool, str]] = probe) -> str:
    """Select the backend for this process (before mujoco is imported) and return it.

    If mujoco is already imported its backend is fixed: then MUJOCO_GL must already
    name a headless backend, or rendering would try a window.
    """
    if "mujoco" in sys.modules:
        current = os.environ.get("MUJOCO_GL", "").strip().lower()
        if current in ("egl", "osmesa", "glx", "glfw", "cgl", "wgl"):
            return current
        if sys.platform == "darwin":  # CGL needs no variable
            return "cgl"
        raise GLError("mujoco was imported before a GL backend was chosen: set MUJOCO_GL=egl "
                      "(or osmesa) in the environment, or call mjbound.viz.gl.ensure() before "
                      "importing mujoco")
    if sys.platform == "darwin":
        return "cgl"
    backend = choose(probe_fn=probe_fn)
    os.environ["MUJOCO_GL"] = backend
    if backend == "osmesa":
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
    return backend


def _has_display() -> bool:
    return sys.platform != "linux" or bool(os.environ.get("DISPLAY")
                                           or os.environ.get("WAYLAND_DISPLAY"))


def ensure_imported(probe_fn: Callable[[str], tuple[bool, str]] = probe) -> str:
    """Make `mujoco.Renderer` work in a process that imported mujoco before choosing a
    backend (a Gymnasium user's): with MUJOCO_GL unset and no display on Linux,
    mujoco's GLFW default cannot render, so the headless backend `choose` finds takes
    its place, as MUJOCO_GL would have at import. A user's MUJOCO_GL, macOS and a
    display keep mujoco's own choice. Returns the backend.

    Raises:
      GLError: one line, naming what to install or set.
    """
    user = os.environ.get("MUJOCO_GL", "").strip().lower()
    if user or "mujoco" not in sys.modules:
        return ensure(probe_fn)
    if sys.platform == "darwin":
        return "cgl"
    if _has_display():
        return "glfw"
    backend = choose(env={}, probe_fn=probe_fn)
    if backend == "osmesa":
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
    try:
        if backend == "egl":
            from mujoco.egl import GLContext  # the backend's module: only the chosen one
        else:
            from mujoco.osmesa import GLContext  # the backend's module: only the chosen one
        from mujoco.rendering.classic import gl_context  # where mujoco.Renderer looks
    except (ImportError, OSError, RuntimeError) as exc:
        raise GLError(f"mujoco was imported without MUJOCO_GL and {backend} cannot be "
                      f"loaded now ({exc}); set MUJOCO_GL={backend} before importing "
                      "mujoco") from None
    gl_context.GLContext = GLContext
    os.environ["MUJOCO_GL"] = backend
    return backend
