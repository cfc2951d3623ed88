#!/usr/bin/env python3
"""Generate python/dlcs/_schema.py: typed dataclasses mirroring the Rust configs.

The Rust crates own the config schema and its defaults (serde). This script reads the default
configs from the built extension (``dlcs._core.default_config_json``) and writes one dataclass per
JSON object, with the defaults as field defaults. Strategy choices (objects with a ``kind`` tag)
stay plain dicts, since their fields depend on the kind. ``tests/python/test_config.py`` re-runs
the generator and fails if the committed file is stale.

    python3 scripts/gen_config.py            # rewrite python/dlcs/_schema.py
    python3 scripts/gen_config.py --check    # exit 1 if it would change
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

OUT = Path(__file__).resolve().parent.parent / "python" / "dlcs" / "_schema.py"


def class_name(path: list[str]) -> str:
    return "".join(p.replace("_", " ").title().replace(" ", "") for p in path) + "Config"


def py_type(value: Any) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "float"
    if isinstance(value, str):
        return "str"
    if isinstance(value, list):
        inner = {py_type(v) for v in value}
        if inner == {"int", "float"}:
            inner = {"float"}
        return f"list[{inner.pop()}]" if len(inner) == 1 else "list[Any]"
    if isinstance(value, dict):
        return "dict[str, Any]"
    return "Any"


def is_record(value: Any) -> bool:
    """A nested config object (not a tagged strategy choice, not a map)."""
    return isinstance(value, dict) and bool(value) and "kind" not in value


class Generator:
    """Emits one dataclass per distinct record shape; equal shapes share a class."""

    def __init__(self) -> None:
        self.classes: list[str] = []
        self.by_keys: dict[frozenset[str], tuple[str, dict[str, Any]]] = {}

    def construct(self, name: str, value: dict[str, Any]) -> str:
        """Python expression building class `name` with `value` (only fields that differ)."""
        defaults = next(d for n, d in self.by_keys.values() if n == name)
        args = []
        for key, v in value.items():
            if v == defaults[key]:
                continue
            if is_record(v):
                sub = self.by_keys[frozenset(v)][0]
                args.append(f"{key}={self.construct(sub, v)}")
            else:
                args.append(f"{key}={v!r}")
        return f"{name}({', '.join(args)})"

    def record(self, parent: str, key: str, value: dict[str, Any]) -> str:
        """The class for a nested record, emitting it first if its shape is new."""
        shape = frozenset(value)
        if shape in self.by_keys:
            return self.by_keys[shape][0]
        name = class_name([key])
        if any(n == name for n, _ in self.by_keys.values()):
            name = parent.removesuffix("Config") + name  # e.g. ExperimentLcsConfig
        self.emit(name, value)
        return name

    def emit(self, name: str, obj: dict[str, Any], root: bool = False) -> None:
        self.by_keys.setdefault(frozenset(obj), (name, obj))
        lines = ["@dataclass", f"class {name}(ConfigMixin):" if root else f"class {name}:"]
        for key, value in obj.items():
            if is_record(value):
                sub = self.record(name, key, value)
                expr = self.construct(sub, value)
                factory = sub if expr == f"{sub}()" else f"lambda: {expr}"
                lines.append(f"    {key}: {sub} = field(default_factory={factory})")
            elif isinstance(value, (list, dict)):
                lines.append(f"    {key}: {py_type(value)} = field(default_factory=lambda: {value!r})")
            else:
                lines.append(f"    {key}: {py_type(value)} = {value!r}")
        self.classes.append("\n".join(lines))


def load_core() -> Any:
    """Import the built extension without running dlcs/__init__ (which needs this file)."""
    import importlib.machinery
    import importlib.util

    spec = importlib.util.find_spec("dlcs")
    if spec is None or not spec.submodule_search_locations:
        raise SystemExit("dlcs is not importable: build it first (pip install . or maturin develop)")
    for folder in spec.submodule_search_locations:
        for so in sorted(Path(folder).glob("_core*.so")) + sorted(Path(folder).glob("_core*.pyd")):
            loader = importlib.machinery.ExtensionFileLoader("dlcs._core", str(so))
            core_spec = importlib.util.spec_from_loader("dlcs._core", loader)
            assert core_spec is not None
            module = importlib.util.module_from_spec(core_spec)
            loader.exec_module(module)
            return module
    raise SystemExit("dlcs._core extension not found next to the dlcs package")


def generate() -> str:
    _core = load_core()
    roots = json.loads(_core.default_config_json())
    gen = Generator()
    # Leaf configs first, so that the experiment's nested records reuse their classes.
    order = ["LcsConfig", "WorldConfig", "ExperimentConfig"]
    for root_name in order + sorted(set(roots) - set(order)):
        root = roots[root_name]
        if frozenset(root) not in gen.by_keys:
            gen.emit(root_name, root, root=True)
    header = (
        '"""Typed mirrors of the Rust configs. GENERATED by scripts/gen_config.py: do not edit."""\n\n'
        "from __future__ import annotations\n\n"
        "from dataclasses import dataclass, field\n"
        "from typing import Any\n\n"
        "from ._config_base import ConfigMixin\n\n\n"
    )
    return header + "\n\n\n".join(gen.classes) + "\n"


def main() -> int:
    text = generate()
    if "--check" in sys.argv:
        current = OUT.read_text() if OUT.exists() else ""
        if current != text:
            print(f"{OUT} is stale: run scripts/gen_config.py", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(text)
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
