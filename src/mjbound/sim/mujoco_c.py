"""MuJoCo's C functions that a compiled loop calls (`compiled_loop`), through ctypes
on the library the Python bindings loaded: the same `mj_step` the bindings call, on
the same mjModel and mjData (their `_address`), with no Python between two steps.

`functions()` is None where the library or an address cannot be found (another
package layout, another platform): the loop then runs its Python ticks, the same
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
    ptr, num, i = ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int
    step, get, set_ = lib.mj_step, lib.mj_getState, lib.mj_setState
    step.argtypes, step.restype = [ptr, ptr], None
    get.argtypes, get.restype = [ptr, ptr, num, i], None
    set_.argtypes, set_.restype = [ptr, ptr, num, i], None
    return Functions(step, get, set_)
