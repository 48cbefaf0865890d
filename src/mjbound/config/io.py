"""Configs from text: dotted field names, ``--set`` assignments, JSON files, and the
field reference that `mjbound fields` prints."""

from __future__ import annotations

import dataclasses
import json
import typing
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from .fields import choices, interval
from .sections import SECTIONS, RunConfig


def _section_classes() -> dict[str, type]:
    hints = typing.get_type_hints(RunConfig)
    return {name: hints[name] for name in SECTIONS}


def parse_value(name: str, f: dataclasses.Field, text: str) -> Any:
    """The typed value of field f written as text (a whole number for int fields)."""
    kind = f.type if isinstance(f.type, type) else {"float": float, "int": int,
                                                     "str": str}[str(f.type)]
    if kind is str:
        return text
    try:
        value = float(text)
    except ValueError:
        raise ConfigError(f"{name} = {text!r} is not a number") from None
    if kind is int:
        if value != int(value):
            raise ConfigError(f"{name} = {text!r} must be a whole number")
        return int(value)
    return value


def field_of(dotted: str) -> tuple[str, dataclasses.Field]:
    """The (section, field) a dotted name like ``robot.spring_k`` refers to."""
    section, _, name = dotted.partition(".")
    classes = _section_classes()
    if section not in classes or not name:
        raise ConfigError(f"unknown config field {dotted!r}: use section.field with section "
                          f"one of {', '.join(classes)}")
    fields = {f.name: f for f in dataclasses.fields(classes[section])}
    if name not in fields:
        raise ConfigError(f"unknown config field {dotted!r}: {section} has "
                          f"{', '.join(fields)}")
    return section, fields[name]


def replace(config: RunConfig, values: dict[str, Any]) -> RunConfig:
    """A copy of config with dotted-name fields set to already-typed values."""
    per_section: dict[str, dict[str, Any]] = {}
    for dotted, value in values.items():
        section, f = field_of(dotted)
        per_section.setdefault(section, {})[f.name] = value
    sections = {s: dataclasses.replace(getattr(config, s), **kv) for s, kv in per_section.items()}
    return dataclasses.replace(config, **sections)


def apply_overrides(config: RunConfig, assignments: list[str]) -> RunConfig:
    """Apply ``section.field=value`` strings (from ``--set``) to config."""
    values: dict[str, Any] = {}
    for item in assignments:
        dotted, eq, text = item.partition("=")
        if not eq:
            raise ConfigError(f"--set {item!r} is not of the form section.field=value")
        dotted = dotted.strip()
        _, f = field_of(dotted)
        values[dotted] = parse_value(dotted, f, text.strip())
    return replace(config, values)


def from_dict(data: dict[str, Any], base: RunConfig | None = None) -> RunConfig:
    """A RunConfig from a nested dict (as written in summary.json's ``config``)."""
    if not isinstance(data, dict):
        raise ConfigError(f"a config must be a JSON object, not {type(data).__name__}")
    flat: dict[str, Any] = {}
    for section, values in data.items():
        if not isinstance(values, dict):
            raise ConfigError(f"config section {section!r} must be an object")
        for name, value in values.items():
            dotted = f"{section}.{name}"
            _, f = field_of(dotted)
            if isinstance(value, str) and f.type not in (str, "str"):
                value = parse_value(dotted, f, value)
            flat[dotted] = value
    return replace(base or RunConfig(), flat)


def read_json(path: str | Path, what: str) -> Any:
    """A JSON file's content; ConfigError naming `what` (e.g. "--config 'x.json'") and
    the problem in one line if it cannot be read or parsed."""
    path = Path(path)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{what}: no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"{what} is a folder, not a JSON file") from None
    except PermissionError:
        raise ConfigError(f"{what}: permission denied") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{what} is not a UTF-8 text file") from None
    except OSError as exc:
        raise ConfigError(f"{what} cannot be read: {exc.strerror or exc}") from None
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{what} is not valid JSON: {exc}") from None


def load(path: str | Path, base: RunConfig | None = None) -> RunConfig:
    """Read a config file (JSON, nested like ``summary.json``'s ``config``)."""
    data = read_json(path, f"--config {str(path)!r}")
    if isinstance(data, dict) and "config" in data and isinstance(data["config"], dict):
        data = data["config"]
    return from_dict(data, base)


def describe_fields() -> list[dict[str, Any]]:
    """One row per config field: dotted name, default, unit, source, range."""
    rows = []
    defaults = RunConfig()
    for section, cls in _section_classes().items():
        for f in dataclasses.fields(cls):
            m = f.metadata
            if m.get("choices"):
                rng = ", ".join(map(str, choices(m)))
            elif isinstance(f.default, str):
                rng = "text"
            else:
                rng = interval(m)
            rows.append({"name": f"{section}.{f.name}",
                         "default": getattr(getattr(defaults, section), f.name),
                         "unit": m["unit"], "source": m["source"], "range": rng})
    return rows
