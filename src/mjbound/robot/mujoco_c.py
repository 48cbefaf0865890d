"""MuJoCo's C functions that compiled code calls (`sim.compiled_loop`, the log's
kinematics, the energetics replay), through ctypes on the library the Python bindings
loaded: the same functions the bindings call, on the same mjModel and mjData (their
`_address`), with no Python between two calls.

`functions()` is None where the library or an address cannot be found (another
package layout, another platform): the callers then run their Python loops, the same
arithmetic.
"""

from __future__ import annotations

import ctypes
import functools
import glob
import os
from typing import NamedTuple

import mujoco


class Functions(NamedTuple):
    mj_step: ctypes._CFuncPtr
    mj_getState: ctypes._CFuncPtr
    mj_setState: ctypes._CFuncPtr
    mj_kinematics: ctypes._CFuncPtr
    mj_comPos: ctypes._CFuncPtr
    mj_comVel: ctypes._CFuncPtr
    mj_subtreeVel: ctypes._CFuncPtr
    mj_forward: ctypes._CFuncPtr
    mj_integratePos: ctypes._CFuncPtr


def _library() -> str | None:
    """The libmujoco shared library next to the bindings, of their own version."""
    here = os.path.dirname(mujoco.__file__)
    names = [f"libmujoco.so.{mujoco.__version__}", "libmujoco.so", "libmujoco.dylib",
             f"libmujoco.{mujoco.__version__}.dylib", "mujoco.dll"]
    for name in names:
        path = os.path.join(here, name)
        if os.path.exists(path):
            return path
    found = sorted(glob.glob(os.path.join(here, "libmujoco*")))
    return found[0] if found else None


@functools.lru_cache(maxsize=1)
def functions() -> Functions | None:
    path = _library()
    if path is None or not hasattr(mujoco.MjData, "_address"):
        return None
    try:
        lib = ctypes.CDLL(path)
    except OSError:
        return None
    ptr, i = ctypes.c_void_p, ctypes.c_int
    found = []
    for name in Functions._fields:
        f = getattr(lib, name)
        # (model, data), the state functions' (state, signature), and
        # mj_integratePos's (model, qpos, qvel, dt)
        if name.endswith("State"):
            f.argtypes = [ptr, ptr, ptr, i]
        elif name == "mj_integratePos":
            f.argtypes = [ptr, ptr, ptr, ctypes.c_double]
        else:
            f.argtypes = [ptr, ptr]
        f.restype = None
        found.append(f)
    return Functions(*found)
