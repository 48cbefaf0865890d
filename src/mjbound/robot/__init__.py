"""The robot: the MJCF model (Table 2) with a config's parameters applied, and the
named addresses (`Layout`) every other layer uses instead of raw indices."""

from .mujoco_log import silence as _silence

_silence()
