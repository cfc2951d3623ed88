"""Machinery behind the config dataclasses: Rust-side validation, TOML and JSON I/O.

The Rust crates own the schema, the defaults and the validation; the dataclasses in
:mod:`dlcs._schema` mirror them (generated, and checked against Rust by a test). Loading goes through
Rust, so a bad value raises :class:`dlcs.ConfigError` (a ``ValueError``) with exactly the message
the Rust core gives, naming the field, e.g. ``config field 'lcs.l1.ga.p_mut' = 1.5: expected a
probability in [0, 1]``. Only the fields a file gives are read from it; the rest keep their
defaults, and an unknown key is an error.
"""

from __future__ import annotations

import dataclasses
import json
import typing
from pathlib import Path
from typing import Any, TypeVar

import tomli_w

from . import _core
from .io import read_toml, write_text


T = TypeVar("T")

_NORMALISE = {
    "ExperimentConfig": _core.normalise_config_json,
    "LcsConfig": _core.normalise_lcs_config_json,
    "WorldConfig": _core.normalise_world_config_json,
}


def to_dict(cfg: Any) -> dict[str, Any]:
    """The config as nested plain dicts (the JSON/TOML shape)."""
    return dataclasses.asdict(cfg)


def _build(cls: type[T], data: dict[str, Any]) -> T:
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        if f.name not in data:
            continue
        value = data[f.name]
        typ = hints[f.name]
        if dataclasses.is_dataclass(typ) and isinstance(value, dict):
            value = _build(typ, value)  # type: ignore[arg-type]
        kwargs[f.name] = value
    return cls(**kwargs)


def from_dict(cls: type[T], data: dict[str, Any], source: str | None = None) -> T:
    """Validate ``data`` in Rust (partial dicts allowed: missing fields take defaults).

    Errors carry the Rust core's message unchanged, prefixed with ``source`` (a file name) if given.
    """
    normalise = _NORMALISE[cls.__name__]
    try:
        text = normalise(json.dumps(data))
    except ValueError as e:
        if source is None:
            raise
        raise type(e)(f"{source}: {e}") from None
    return _build(cls, json.loads(text))


def validate(cfg: Any) -> None:
    """Raise ``ConfigError`` if the Rust core rejects ``cfg``."""
    _NORMALISE[type(cfg).__name__](json.dumps(to_dict(cfg)))


def to_json(cfg: Any) -> str:
    return json.dumps(to_dict(cfg))


def _drop_none(value: Any) -> Any:
    # TOML has no null: an unset optional field is simply left out.
    if isinstance(value, dict):
        return {k: _drop_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [_drop_none(v) for v in value]
    return value


def save_toml(cfg: Any, path: str | Path) -> Path:
    """Write the complete config (every field) as TOML, atomically."""
    return write_text(tomli_w.dumps(_drop_none(to_dict(cfg))), path)


def load_toml(cls: type[T], path: str | Path) -> T:
    """Read a (possibly partial) TOML config file."""
    data = read_toml(path, "config file", invalid=_core.ConfigError)
    return from_dict(cls, data, source=str(path))


Self = TypeVar("Self", bound="ConfigMixin")


class ConfigMixin:
    """Load/save/validate methods of the top-level config dataclasses."""

    @classmethod
    def from_toml(cls: type[Self], path: str | Path) -> Self:
        """Read a (possibly partial) TOML file; missing fields keep their defaults."""
        return load_toml(cls, path)

    @classmethod
    def from_json(cls: type[Self], text: str) -> Self:
        return from_dict(cls, json.loads(text))

    @classmethod
    def from_dict(cls: type[Self], data: dict[str, Any]) -> Self:
        return from_dict(cls, data)

    def to_toml(self, path: str | Path) -> Path:
        """Write every field as TOML, atomically."""
        return save_toml(self, path)

    def to_json(self) -> str:
        return to_json(self)

    def to_dict(self) -> dict[str, Any]:
        return to_dict(self)

    def validate(self) -> None:
        """Raise ``ConfigError`` (a ``ValueError``) if the Rust core rejects this config."""
        validate(self)
