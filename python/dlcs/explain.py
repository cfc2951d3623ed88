"""What a config field means: its description, default, allowed values and range.

    >>> print(dlcs.config.explain("lcs.l1.algorithm.beta"))
    $ dlcs config explain lcs.l1.algorithm.beta

Everything comes from the Rust core, the one owner of the config: the **meaning** is the field's
doc comment as schemars carries it into the JSON Schema (``dlcs._core.config_schema_json``), the
**default** is the preset's value (``dlcs.ExperimentConfig.preset``), and the **range** is what
the Rust validation says when given a value far outside it (the ``expected ...`` part of its
message; a field the validation never refuses has no stated range). A tagged section (``kind =
...``) is explained for the variant the preset uses and lists the other kinds. The config
reference of the documentation site (``docs/config.md``) is :func:`reference_markdown` of the
default preset (DECISIONS N2).
"""

from __future__ import annotations

import copy
import json
import re
from dataclasses import dataclass, field
from functools import cache
from typing import Any, Iterator

from . import _core
from ._schema_experiment import ExperimentConfig

ROOT = "ExperimentConfig"


@cache
def schema() -> dict[str, Any]:
    """The root JSON Schema (ExperimentConfig) with every ``$defs`` entry of the three roots."""
    raw = json.loads(_core.config_schema_json())
    roots = raw if ROOT in raw else {ROOT: raw}
    defs: dict[str, Any] = {}
    for name, s in roots.items():
        defs.update(s.get("$defs", {}))
        defs[name] = {k: v for k, v in s.items() if k not in ("$defs", "$schema")}
    return {"defs": defs, "root": defs[ROOT]}


def _resolve(node: dict[str, Any]) -> dict[str, Any]:
    """Follow ``$ref`` (a ref with siblings, e.g. a description, keeps them)."""
    defs = schema()["defs"]
    seen = 0
    while isinstance(node.get("$ref"), str) and seen < 50:
        target = defs[node["$ref"].rsplit("/", 1)[-1]]
        extra = {k: v for k, v in node.items() if k != "$ref"}
        node = {**target, **extra, "properties": {**target.get("properties", {}), **extra.get("properties", {})}}
        if not node["properties"]:
            del node["properties"]
        seen += 1
    return node


def _alternatives(node: dict[str, Any]) -> list[dict[str, Any]]:
    alts = node.get("oneOf") or node.get("anyOf") or []
    return [_resolve(a) for a in alts]


def _non_null(node: dict[str, Any]) -> dict[str, Any]:
    """The inner schema of an ``Option<T>``."""
    node = _resolve(node)
    alts = _alternatives(node)
    if alts and any(a.get("type") == "null" for a in alts):
        rest = [a for a in alts if a.get("type") != "null"]
        if len(rest) == 1:
            return {**rest[0], **{k: v for k, v in node.items() if k in ("description", "default")}}
    return node


def _tag(alts: list[dict[str, Any]]) -> str | None:
    keys: set[str] | None = None
    for a in alts:
        mine = {k for k, v in a.get("properties", {}).items() if "const" in v}
        keys = mine if keys is None else keys & mine
    return sorted(keys)[0] if keys else None


def _variant(node: dict[str, Any], value: Any) -> tuple[dict[str, Any], str | None, list[str]]:
    """The branch of a tagged union that ``value`` takes: (its schema, its tag text, every kind)."""
    alts = [a for a in _alternatives(node) if a.get("type") != "null"]
    objects = [a for a in alts if "properties" in a]
    tag = _tag(objects)
    kinds: list[str] = []
    for a in alts:
        if "const" in a:
            kinds.append(repr(a["const"]))
        kinds += [repr(v) for v in a.get("enum", [])]
    if tag is not None:
        kinds += [f'{tag} = "{a["properties"][tag]["const"]}"' for a in objects]
        for a in objects:
            if isinstance(value, dict) and value.get(tag) == a["properties"][tag]["const"]:
                return a, f'{tag} = "{value[tag]}"', kinds
    else:
        for a in objects:
            (key,) = a.get("required") or list(a["properties"])
            kinds.append(f"{{ {key} = ... }}")
            if isinstance(value, dict) and set(value) == {key}:
                return a, key, kinds
    return node, None, kinds


@dataclass
class FieldDoc:
    """One config field, explained."""

    path: str
    meaning: str
    default: Any
    type: str
    range: str = ""
    kinds: list[str] = field(default_factory=list)  # a tagged section: the kinds it may take
    kind: str | None = None  # ... and the one the preset uses
    fields: list[str] = field(default_factory=list)  # a section: its fields

    def __str__(self) -> str:
        lines = [self.path, f"  meaning: {self.meaning or '(no description in the Rust doc comments)'}"]
        lines.append(f"  type:    {self.type}")
        if self.fields:
            shown = json.dumps(self.default, ensure_ascii=False)
            lines.append(f"  default: {shown if len(shown) <= 200 else shown[:200] + ' ...'}")
        else:
            lines.append(f"  default: {json.dumps(self.default, ensure_ascii=False)}")
        if not self.fields:
            lines.append(f"  range:   {self.range or 'any value of its type (the validation states no bound)'}")
        if self.kinds:
            lines.append(f"  kinds:   {', '.join(self.kinds)}" + (f" (this preset: {self.kind})" if self.kind else ""))
        if self.fields:
            lines.append(f"  fields:  {', '.join(self.fields)}")
        return "\n".join(lines)


def _optional(node: dict[str, Any]) -> bool:
    node = _resolve(node)
    t = node.get("type")
    return (isinstance(t, list) and "null" in t) or any(a.get("type") == "null" for a in _alternatives(node))


def _type_name(node: dict[str, Any]) -> str:
    inner = _non_null(node)
    optional = _optional(node)
    t = inner.get("type")
    if isinstance(t, list):
        t = " | ".join(x for x in t if x != "null")
    if "const" in inner or "enum" in inner:
        values = [inner["const"]] if "const" in inner else inner["enum"]
        name = " | ".join(repr(v) for v in values)
    elif inner.get("oneOf") or inner.get("anyOf"):
        name = "one of the kinds below"
    elif t == "integer":
        fmt = inner.get("format", "")
        name = f"integer ({fmt})" if fmt else "integer"
    elif t == "number":
        name = "number"
    elif t == "array":
        name = f"list of {_type_name(inner.get('items', {})) if inner.get('items') else 'values'}"
    elif t == "object" and "properties" in inner:
        name = "section"
    elif t == "object":
        name = "table (name -> value)"
    else:
        name = str(t or "value")
    return f"{name} or none" if optional and not name.endswith("or none") else name


def _description(prop: dict[str, Any]) -> str:
    for node in (prop, _non_null(prop)):
        text = node.get("description")
        if text:
            # rustdoc's intra-doc links ([`crate::trials`]) read as plain code here.
            return re.sub(r"\[(`[^`]+`)\]", r"\1", " ".join(str(text).split()))
    return ""


def _walk(data: dict[str, Any], path: str) -> tuple[dict[str, Any], Any, str, dict[str, Any]]:
    """The schema node of ``path`` in ``data``: (property schema, value, the owner's text, owner's
    schema)."""
    node = schema()["root"]
    value: Any = data
    prop: dict[str, Any] = node
    parts = path.split(".") if path else []
    walked: list[str] = []
    owner: dict[str, Any] = node
    for part in parts:
        owner = _non_null(prop)
        if owner.get("oneOf") or owner.get("anyOf"):
            owner, _, _ = _variant(owner, value)
        props = owner.get("properties", {})
        if part not in props or not isinstance(value, dict):
            from ._config_base import unknown_field

            where = ".".join(walked) or "the config"
            names = [k for k in props] if props else []
            if not names:
                raise _core.ConfigError(f"config field '{path}': {where} is a value, not a section")
            raise unknown_field(f"config section '{where}'", part, names, what="has no field")
        prop = props[part]
        value = value.get(part)
        walked.append(part)
    return prop, value, ".".join(walked), owner


_EXPECTED = re.compile(r"expected (.*)$")


def _probe_values(node: dict[str, Any]) -> list[Any]:
    inner = _non_null(node)
    t = inner.get("type")
    if isinstance(t, list):
        t = next((x for x in t if x != "null"), None)
    if t == "integer":
        return [0, 1_000_000]
    if t == "number":
        return [-1e300, 1e300]
    return []


def _set(data: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    out = copy.deepcopy(data)
    parts = path.split(".")
    cur = out
    for p in parts[:-1]:
        cur = cur[p]
    cur[parts[-1]] = value
    return out


def _range(data: dict[str, Any], path: str, prop: dict[str, Any]) -> str:
    """What the Rust validation expects of the field, from its messages on values outside."""
    found: list[str] = []
    for probe in _probe_values(prop):
        try:
            _core.normalise_config_json(json.dumps(_set(data, path, probe)))
        except ValueError as e:
            msg = str(e)
            if f"'{path}'" not in msg and f"'{path.rsplit('.', 1)[-1]}'" not in msg:
                continue
            if "algorithm is xcs, which" in msg:
                # A strength-only field of an XCS slot: read by nothing, so any other value is
                # refused (docs/DECISIONS.md R3).
                return 'not read by XCS: set only under algorithm kind = "strength"'
            m = _EXPECTED.search(msg)
            if m and m.group(1) not in found:
                found.append(m.group(1))
    return "; ".join(found)


def explain(path: str, config: Any = None, preset: str = "default") -> FieldDoc:
    """The :class:`FieldDoc` of the config field ``path`` (dotted, e.g.
    ``"lcs.l1.algorithm.beta"``) in ``config`` (default: the ``preset``'s config)."""

    cfg = config if config is not None else ExperimentConfig.preset(preset)
    data = json.loads(cfg.to_json())
    try:
        return _explain(data, path)
    except _core.ConfigError:
        # A field of another kind of a tagged section (`...selection.tau` while the preset's
        # selection is a roulette): explained in a config that takes that kind.
        found = _with_kind(data, path.strip().strip("."))
        if found is None:
            raise
        other, kind = found
        doc = _explain(other, path)
        doc.meaning = f"(with {kind}, not this preset's kind) {doc.meaning}"
        return doc


def _with_kind(data: dict[str, Any], path: str) -> tuple[dict[str, Any], str] | None:
    """``data`` with the innermost tagged section on ``path`` switched to the kind that has the
    next field of ``path``, filled by the Rust core; None if no kind has it."""
    parts = path.split(".")
    for cut in range(len(parts) - 1, 0, -1):
        section, name = ".".join(parts[:cut]), parts[cut]
        try:
            prop, value, _, _ = _walk(data, section)
        except _core.ConfigError:
            continue
        objects = [a for a in _alternatives(_non_null(prop)) if "properties" in a]
        tag = _tag(objects)
        if tag is None:
            continue
        for variant in objects:
            if name in variant["properties"] and name != tag:
                kind = variant["properties"][tag]["const"]
                filled = _taking_kind(data, section, tag, kind)
                if filled is not None:
                    return filled, f'{section}.{tag} = "{kind}"'
    return None


def _taking_kind(data: dict[str, Any], section: str, tag: str, kind: str) -> dict[str, Any] | None:
    """``data`` with ``section`` set to ``{tag: kind}`` alone and filled by the Rust core (its
    defaults for that kind); None if the kind has required fields or is refused there."""
    try:
        return dict(json.loads(_core.normalise_config_json(json.dumps(_set(data, section, {tag: kind})))))
    except ValueError:
        return None


def _explain(data: dict[str, Any], path: str) -> FieldDoc:
    path = path.strip().strip(".")
    prop, value, walked, owner = _walk(data, path)
    inner = _non_null(prop)
    kinds: list[str] = []
    kind = None
    fields: list[str] = []
    if inner.get("oneOf") or inner.get("anyOf"):
        chosen, kind, kinds = _variant(inner, value)
        fields = [k for k in chosen.get("properties", {}) if "const" not in chosen["properties"][k]]
    elif "properties" in inner:
        fields = list(inner["properties"])
    meaning = _description(prop)
    if not meaning and (inner.get("oneOf") or inner.get("anyOf")):
        meaning = _description(_variant(inner, value)[0])
    if not meaning and "." in walked and owner.get("description") and _tag([owner]) is not None:
        # A parameter of one kind of a tagged section: that kind's description names it.
        meaning = f"A parameter of this kind: {_description(owner)}"
    doc = FieldDoc(path=walked or "(the whole config)", meaning=meaning, default=value, type=_type_name(prop),
                   kinds=kinds, kind=kind, fields=fields)
    if not fields and path:
        doc.range = _range(data, path, prop)
    return doc


def leaf_paths(config: Any = None, preset: str = "default") -> Iterator[str]:
    """Every field path of the config, sections first then their fields (the variants the
    config uses)."""

    cfg = config if config is not None else ExperimentConfig.preset(preset)
    data = json.loads(cfg.to_json())

    def walk(prefix: str, value: Any) -> Iterator[str]:
        if prefix:
            yield prefix
        if isinstance(value, dict):
            doc = _explain(data, prefix) if prefix else None
            names = doc.fields if doc is not None else list(value)
            for k in names:
                if k in value:
                    yield from walk(f"{prefix}.{k}" if prefix else k, value[k])

    yield from walk("", data)


_SLOT = re.compile(r"^(lcs\.(l1|l2|l3|c1|c2)|environment\.lcs)\.")


@dataclass
class OtherKind:
    """A kind of a tagged section that the preset does not use, with its fields' docs."""

    section: str  # generic path: ``lcs.<slot>.`` stands for every slot and ``environment.lcs``
    kind: str
    meaning: str
    fields: list[FieldDoc]


def other_kinds(config: Any = None, preset: str = "default") -> Iterator[OtherKind]:
    """Every kind of every tagged section that the config does not use, once per section of
    the same name in every slot, with the fields it brings: their meaning from the schema,
    default and range from the Rust core filling and validating a config that takes that kind
    (``{kind = "..."}`` alone; a kind with required fields shows them without a default)."""

    cfg = config if config is not None else ExperimentConfig.preset(preset)
    data = json.loads(cfg.to_json())
    seen: set[tuple[str, str]] = set()
    # A slot's sections before environment.lcs's: a robot config does not validate the latter.
    for path in sorted(leaf_paths(cfg), key=lambda p: p.startswith("environment.")):
        prop, value, _, _ = _walk(data, path)
        inner = _non_null(prop)
        objects = [a for a in _alternatives(inner) if "properties" in a]
        tag = _tag(objects)
        if tag is None or not isinstance(value, dict):
            continue
        generic = _SLOT.sub("lcs.<slot>.", path)
        for variant in objects:
            kind = variant["properties"][tag]["const"]
            if kind == value.get(tag) or (generic, kind) in seen:
                continue
            seen.add((generic, kind))
            names = [k for k, v in variant.get("properties", {}).items() if "const" not in v]
            filled = _taking_kind(data, path, tag, kind)
            docs: list[FieldDoc] = []
            for name in names:
                sub = variant["properties"][name]
                if filled is not None:
                    doc = _explain(filled, f"{path}.{name}")
                else:
                    doc = FieldDoc(path=f"{path}.{name}", meaning=_description(sub), default="(required)",
                                   type=_type_name(sub))
                doc.path = _SLOT.sub("lcs.<slot>.", doc.path)
                if doc.meaning.startswith("A parameter of this kind"):
                    doc.meaning = "a parameter of this kind (above)"
                docs.append(doc)
            yield OtherKind(section=generic, kind=f'{tag} = "{kind}"', meaning=_description(variant), fields=docs)


def _cell(text: Any) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def reference_markdown(preset: str = "default") -> str:
    """The config reference page: one row per field of the preset's config, with meaning,
    default and range (every section's table under its path)."""

    cfg = ExperimentConfig.preset(preset)
    data = json.loads(cfg.to_json())
    out = [
        "# Config reference",
        "",
        "Every field of the experiment config, as the `default` preset sets it. Generated at build time",
        "from the Rust types (their doc comments, carried into the JSON Schema) by `dlcs.explain`, the",
        "code behind `dlcs config explain FIELD`; a config file gives only the fields it changes, in",
        "TOML sections named by the path (`[lcs.l1.algorithm]` then `beta = 0.2`). A section with",
        "several kinds lists them; the fields shown are those of the kind the preset uses",
        "(`dlcs config explain PATH --preset thesis` shows another preset's).",
        "",
    ]
    sections: dict[str, list[FieldDoc]] = {}
    heads: dict[str, FieldDoc] = {}
    for path in leaf_paths(cfg):
        doc = _explain(data, path)
        parent = path.rsplit(".", 1)[0] if "." in path else ""
        if doc.fields:
            heads[path] = doc
        sections.setdefault(parent, []).append(doc)
    for section, docs in sections.items():
        head = heads.get(section)
        out.append(f"## `{section}`" if section else "## Top level")
        out.append("")
        if head is not None:
            if head.meaning:
                out += [head.meaning, ""]
            if head.kinds:
                out += [f"Kinds: {', '.join(f'`{k}`' for k in head.kinds)} (default: `{head.kind}`).", ""]
        out += ["| field | meaning | default | range |", "|---|---|---|---|"]
        for d in docs:
            name = d.path.rsplit(".", 1)[-1]
            default = "section" if d.fields else f"`{json.dumps(d.default, ensure_ascii=False)}`"
            if d.fields and d.kind:
                default = f"`{d.kind}`"
            out.append(f"| `{name}` | {_cell(d.meaning)} | {_cell(default)} | {_cell(d.range)} |")
        out.append("")
    out += [
        "# Kinds the default preset does not use",
        "",
        "The other kinds of every tagged section, with the fields each brings (`lcs.<slot>` stands",
        "for each of `lcs.l1` .. `lcs.c2` and for `environment.lcs`, which take the same sections).",
        "Defaults and ranges are the Rust core's for a config that chooses that kind alone",
        "(`[lcs.l1.algorithm.selection]` then `kind = \"tournament\"`); a parameterless kind has no table.",
        "",
    ]
    for other in other_kinds(cfg):
        out.append(f"## `{other.section}`: `{other.kind}`")
        out.append("")
        if other.meaning:
            out += [other.meaning, ""]
        if other.fields:
            out += ["| field | meaning | default | range |", "|---|---|---|---|"]
            for d in other.fields:
                name = d.path.rsplit(".", 1)[-1]
                default = f"`{d.kind}`" if d.fields and d.kind else (
                    "section" if d.fields else f"`{json.dumps(d.default, ensure_ascii=False)}`")
                out.append(f"| `{name}` | {_cell(d.meaning)} | {_cell(default)} | {_cell(d.range)} |")
            out.append("")
    return "\n".join(out) + "\n"


def cmd_config(args: Any) -> int:
    """`dlcs config explain FIELD`: print the field's meaning, default and range."""

    cfg = None
    if getattr(args, "config_file", None):
        cfg = ExperimentConfig.from_toml(args.config_file)
    print(explain(args.field or "", cfg, preset=args.preset or "default"))
    return 0


def cmd_config_show(args: Any) -> int:
    """`dlcs config show`: print a preset's (or a config file's) complete config, every field."""
    import tomli_w

    from ._config_base import _drop_none, to_dict

    if getattr(args, "config_file", None):
        cfg = ExperimentConfig.from_toml(args.config_file)
    else:
        cfg = ExperimentConfig.preset(args.preset or "default")
    if args.json:
        print(cfg.to_json())
    else:
        print(tomli_w.dumps(_drop_none(to_dict(cfg))), end="")
    return 0


__all__ = ["FieldDoc", "OtherKind", "explain", "leaf_paths", "other_kinds", "reference_markdown"]
