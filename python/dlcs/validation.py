"""The Python layer's check of a config dict before it crosses into Rust.

Everything else (types, ranges, sizes, shapes, unknown keys) is validated by the Rust core, whose
messages name the field. One thing cannot be said there well: NaN and infinities. JSON has no
such numbers, so they are named here (``config field 'world.p_danger' = nan: expected a finite
number``) instead of failing the encoding. Unknown keys, also beside a ``kind`` without
parameters (``{kind = "standard", kapa_b = 3}``), are refused by the Rust reader itself
(docs/DECISIONS.md R2), so every caller (Python, the CLI, ``dlcs-rs``) gets the same error.
"""

from __future__ import annotations

import math
from typing import Any

from . import _core


def _field(path: str) -> str:
    return path or "<root>"


def _key(key: object) -> str:
    """A key as it appears in a field path: itself if printable, else quoted with escapes."""
    text = str(key)
    return text if text.isprintable() and "'" not in text else repr(text)


def check_finite(value: Any, path: str = "") -> None:
    """Raise ConfigError at the first NaN or infinity in a JSON-shaped value."""
    if isinstance(value, float) and not math.isfinite(value):
        raise _core.ConfigError(f"config field '{_field(path)}' = {value}: expected a finite number")
    if isinstance(value, dict):
        for k, v in value.items():
            check_finite(v, f"{path}.{_key(k)}" if path else _key(k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            check_finite(v, f"{path}[{i}]")
