"""Config field metadata (unit, source, valid range) and the check of one value."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import field
from typing import Any

from ..errors import ConfigError

INF = math.inf
DEG = math.pi / 180.0


def spec(default: Any, unit: str, source: str, lo: float | None = None,
         hi: float | None = None, *, lo_open: bool = False, choices: tuple = (),
         doc: str = "", why: str = "") -> Any:
    """A dataclass field with unit, source and valid range in its metadata; `why`, the
    reason for the range where it is physical rather than a plausible span, is said
    when a value is refused."""
    return field(default=default, metadata={
        "unit": unit, "source": source, "lo": lo, "hi": hi, "lo_open": lo_open,
        "choices": choices, "doc": doc, "why": why})


def check(section: str, f: dataclasses.Field, value: Any) -> None:
    """Raise ConfigError naming `section.field` if value is not valid for field f."""
    name = f"{section}.{f.name}"
    meta = f.metadata
    if isinstance(f.default, str) and not meta.get("choices"):
        if not isinstance(value, str):
            raise ConfigError(f"{name} = {value!r} must be text")
        return
    if meta.get("choices"):
        options = choices(meta)
        if value not in options:
            raise ConfigError(f"{name} = {value!r} is not valid: choose one of "
                              f"{', '.join(map(str, options))}")
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{name} = {value!r} is not a number")
    if not math.isfinite(value):
        raise ConfigError(f"{name} = {value!r} is not finite")
    lo, hi = meta.get("lo"), meta.get("hi")
    low_bad = lo is not None and (value <= lo if meta.get("lo_open") else value < lo)
    high_bad = hi is not None and value > hi
    if low_bad or high_bad:
        why = f" ({meta['why']})" if meta.get("why") else ""
        raise ConfigError((f"{name} = {value!r} is out of range: valid is {interval(meta)} "
                           f"{meta.get('unit', '')}").rstrip() + why)


def choices(meta) -> tuple:
    """A field's valid values; a registry's fields hold a function that lists them
    (controllers can be registered at run time)."""
    options = meta.get("choices") or ()
    return tuple(options() if callable(options) else options)


def interval(meta) -> str:
    """A field's valid range in interval notation, e.g. ``(0, 1e7]``."""
    lo, hi = meta.get("lo"), meta.get("hi")
    left = "(" if meta.get("lo_open") or lo is None else "["
    return (f"{left}{'-inf' if lo is None else lo}, "
            f"{'inf)' if hi is None else f'{hi}]'}")
