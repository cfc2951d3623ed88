"""Machinery behind the generated config classes: fixed fields, Rust-side validation, TOML/JSON.

The Rust crates own the schema, the defaults and the validation; the dataclasses in
:mod:`dlcs._schema` are generated from the Rust types' JSON Schema (``scripts/gen_config.py``).
Loading goes through Rust, so a bad value raises :class:`dlcs.ConfigError` (a ``ValueError``)
with exactly the message the Rust core gives, naming the field, e.g. ``config field
'lcs.l1.ga.p_mut' = 1.5: expected a probability in [0, 1]``. Only the fields a file gives are
read from it; the rest keep their defaults, and an unknown key is an error.

Every config object has a fixed set of fields: assigning an unknown attribute raises
:class:`FieldError` (a ``ConfigError`` and an ``AttributeError``) naming it and the nearest field
(``cfg.lcs.l1.populaton = 5`` -> ``... did you mean 'population'?``). A dict assigned to a typed
field is built into its class (``cfg.lcs.l1.tax.rule = {"kind": "enhanced"}`` gives a
``TaxRuleEnhanced`` with serde's defaults for the fields it omits).
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import sys
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import tomli_w

from . import _core
from .io import read_toml, write_text
from .validation import check_finite

T = TypeVar("T")


class FieldError(_core.ConfigError, AttributeError):
    """An attribute or key that is not a field of the config class."""


_NORMALISE = {
    "ExperimentConfig": _core.normalise_config_json,
    "LcsConfig": _core.normalise_lcs_config_json,
    "WorldConfig": _core.normalise_world_config_json,
}


_HINTS: dict[type, dict[str, Any]] = {}


def _hints(cls: type) -> dict[str, Any]:
    """Field name -> resolved annotation of a generated class."""
    if cls not in _HINTS:
        hints = typing.get_type_hints(cls, vars(sys.modules[cls.__module__]))
        _HINTS[cls] = {f.name: hints[f.name] for f in dataclasses.fields(cls)}
    return _HINTS[cls]


def unknown_field(owner: str, name: str, fields: typing.Iterable[str], what: str = "has no field") -> FieldError:
    """``LcsConfig has no field 'populaton': did you mean 'population'? (fields: ...)``"""
    names = sorted(fields)
    near = difflib.get_close_matches(name, names, n=1, cutoff=0.5)
    hint = f": did you mean '{near[0]}'?" if near else f": expected one of {', '.join(names)}"
    return FieldError(f"{owner} {what} '{name}'{hint}")


class Record:
    """Base of every generated config class (a dataclass): its fields are fixed."""

    def __setattr__(self, name: str, value: Any) -> None:
        cls = type(self)
        hints = _hints(cls)
        if name not in hints:
            raise unknown_field(cls.__name__, name, hints)
        tag = getattr(cls, "TAG", None)
        if tag is not None and name == tag[0] and value != tag[1]:
            raise FieldError(f"{cls.__name__}.{name} is {tag[1]!r}: assign a variant of another kind instead")
        object.__setattr__(self, name, _coerce(hints[name], value, f"{cls.__name__}.{name}", False))


def _variants(tp: Any) -> list[Any]:
    if isinstance(tp, types.UnionType) or typing.get_origin(tp) is typing.Union:
        return [a for a in typing.get_args(tp)]
    return [tp]


def _coerce(tp: Any, value: Any, path: str, stale_hint: bool) -> Any:
    """``value`` as an instance of annotation ``tp`` when it is a dict (or a list of them)."""
    if isinstance(value, dict):
        records = [v for v in _variants(tp) if isinstance(v, type) and issubclass(v, Record)]
        for cls in records:
            tag, wraps = getattr(cls, "TAG", None), getattr(cls, "WRAPS", None)
            if (tag is not None and value.get(tag[0]) == tag[1]) or (wraps is not None and set(value) == {wraps}):
                return build(cls, value, path, stale_hint)
        plain = [c for c in records if getattr(c, "TAG", None) is None and getattr(c, "WRAPS", None) is None]
        if len(plain) == 1:
            return build(plain[0], value, path, stale_hint)
        if records:
            kinds = [c.TAG[1] if hasattr(c, "TAG") else getattr(c, "WRAPS") for c in records]
            got = value.get(records[0].TAG[0]) if hasattr(records[0], "TAG") else sorted(value)
            raise _core.ConfigError(f"{path}: {got!r}: expected one of {', '.join(map(repr, kinds))}")
    if isinstance(value, list):
        for v in _variants(tp):
            if typing.get_origin(v) is list:
                (item,) = typing.get_args(v)
                return [_coerce(item, x, f"{path}[{i}]", stale_hint) for i, x in enumerate(value)]
    return value


def build(cls: type[T], data: dict[str, Any], path: str = "", stale_hint: bool = False) -> T:
    """An instance of the generated ``cls`` from a (partial) JSON-shaped dict; fields it omits
    keep the class defaults. No validation here: that is Rust's (``validate``)."""
    hints = _hints(cls)
    tag = getattr(cls, "TAG", None)
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        if tag is not None and key == tag[0]:
            continue
        if key not in hints:
            where = path or cls.__name__
            err = unknown_field(where, key, hints)
            if stale_hint:
                err = FieldError(f"{err}; the Rust core knows it: the generated classes are stale "
                                 "(python3 scripts/gen_config.py)")
            raise err
        kwargs[key] = _coerce(hints[key], value, f"{path}.{key}" if path else key, stale_hint)
    try:
        return cls(**kwargs)
    except TypeError as e:
        raise _core.ConfigError(f"{path or cls.__name__}: {e}") from None


def to_dict(cfg: Any) -> dict[str, Any]:
    """The config as nested plain dicts (the JSON/TOML shape)."""
    return dataclasses.asdict(cfg)


def from_dict(cls: type[T], data: dict[str, Any], source: str | None = None) -> T:
    """Validate ``data`` in Rust (partial dicts allowed: missing fields take defaults).

    Errors carry the Rust core's message unchanged, prefixed with ``source`` (a file name) if given.
    """
    normalise = _NORMALISE[cls.__name__]
    try:
        if not isinstance(data, dict):
            raise _core.ConfigError(f"config: expected a table of fields, got {type(data).__name__}")
        check_finite(data)
        text = normalise(json.dumps(data, allow_nan=False))
    except (ValueError, TypeError) as e:
        msg = str(e) if isinstance(e, _core.ConfigError) else f"config: {e}"
        if source:
            # ``source`` is a TOML file whose table crossed as JSON: say what the user wrote (F4).
            msg = msg.replace("could not parse the JSON config", "could not read the TOML config")
        raise _core.ConfigError(f"{source}: {msg}" if source else msg) from None
    return build(cls, json.loads(text), stale_hint=True)


def validate(cfg: Any) -> None:
    """Raise ``ConfigError`` if the Rust core rejects ``cfg``."""
    normalised_json(cfg)


def normalised_json(cfg: Any) -> str:
    """The config as Rust reads it back (complete, validated, canonical key order)."""
    return _NORMALISE[type(cfg).__name__](to_json(cfg))


def digest(cfg: Any) -> str:
    """SHA-256 (hex) of the normalised config: equal configs, equal digests; any change, another."""
    canonical = json.dumps(json.loads(normalised_json(cfg)), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode()).hexdigest()


def to_json(cfg: Any) -> str:
    """The config as JSON text; a NaN or infinity (JSON has none) is a ConfigError naming it."""
    data = to_dict(cfg)
    check_finite(data)
    try:
        return json.dumps(data, allow_nan=False)
    except TypeError as e:  # a value of a type JSON does not know, set as an attribute
        raise _core.ConfigError(f"config: {e}") from None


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
    """Load/save/validate methods of the top-level config classes."""

    @classmethod
    def from_toml(cls: type[Self], path: str | Path) -> Self:
        """Read a (possibly partial) TOML file; missing fields keep their defaults."""
        return load_toml(cls, path)

    @classmethod
    def from_json(cls: type[Self], text: str) -> Self:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as e:
            raise _core.ConfigError(f"config JSON: {e}") from None
        if not isinstance(data, dict):
            raise _core.ConfigError(f"config JSON: expected an object, got {type(data).__name__}")
        return from_dict(cls, data)

    @classmethod
    def from_dict(cls: type[Self], data: dict[str, Any]) -> Self:
        return from_dict(cls, data)

    @classmethod
    def preset(cls: type[Self], name: str) -> Self:
        """A named experiment base: ``"default"``, ``"thesis"`` (the thesis's protocol, bit-identical),
        ``"strength"``, ``"xcs"`` (docs/DECISIONS.md T3) or ``"worlds"`` (``xcs`` trained on
        generated worlds, W13). Same as a TOML file holding ``preset = "NAME"``."""
        return from_dict(cls, {"preset": name})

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

    def digest(self) -> str:
        """SHA-256 of the normalised config (the run caches' key)."""
        return digest(self)
