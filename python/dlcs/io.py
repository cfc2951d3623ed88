"""Files that are never half-written: write to a temporary file beside the target, fsync, rename."""

from __future__ import annotations

import os
import tempfile
import tomllib
from pathlib import Path
from typing import Any, Callable

import polars as pl


def atomic_write(path: str | Path, write: Callable[[Path], Any]) -> Path:
    """Call ``write(tmp)`` on a temporary path in the target's folder, then rename it into place.

    A crash at any point leaves either the old file or the new one, never a torn one.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        # mkstemp makes the file private (0600); the result is an ordinary data file, with the
        # mode a plain open() would give it.
        os.chmod(tmp, 0o666 & ~_umask())
        write(tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    dir_fd = os.open(target.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)
    return target


def _umask() -> int:
    """The process's file-creation mask (os.umask can only be read by setting it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_parquet(df: pl.DataFrame, path: str | Path) -> Path:
    return atomic_write(path, lambda tmp: df.write_parquet(tmp))


def write_text(text: str, path: str | Path) -> Path:
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def read_toml(path: str | Path, what: str, invalid: type[Exception] = ValueError) -> dict[str, Any]:
    """The TOML file ``path`` as a dict; a missing file is a FileNotFoundError naming ``what``
    (e.g. "config file"), a malformed one an ``invalid`` error naming the path."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileNotFoundError(f"{what} {path}: not found") from None
    except tomllib.TOMLDecodeError as e:
        raise invalid(f"{path}: not valid TOML: {e}") from None
