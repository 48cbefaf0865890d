"""Searched values packaged as presets: JSON files of dotted config fields.

A preset holds values that a search found (the open-loop gait's free parameters, the
tracking controller's gains). The config's dataclasses take their defaults from
here, so a new search result becomes the default by replacing a JSON file, and the
value is kept at full precision (JSON floats round-trip exactly).
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources
from typing import Any

#: The packaged presets, by name (files presets/<name>.json).
NAMES = ("default_gait", "tracking_gains", "bound_gains")


@lru_cache(maxsize=None)
def load(name: str) -> dict[str, Any]:
    """The preset's {"name", "description", "values": {dotted field: value}}."""
    if name not in NAMES:
        raise KeyError(f"unknown preset {name!r}: one of {', '.join(NAMES)}")
    text = resources.files(__package__).joinpath("presets", f"{name}.json").read_text()
    return json.loads(text)


def value(name: str, dotted: str) -> Any:
    """One field's value from a packaged preset (a dataclass default)."""
    return load(name)["values"][dotted]
