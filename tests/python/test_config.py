"""Configs: generated dataclasses mirror Rust, TOML round trips, errors name file and field."""

import subprocess
import sys
from pathlib import Path

import pytest

import dlcs
from dlcs import _core
from dlcs.config import to_dict

ROOT = Path(__file__).resolve().parents[2]


def test_schema_module_is_up_to_date() -> None:
    # The dataclasses are generated from the Rust defaults; a stale file means drift.
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "gen_config.py"), "--check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_python_defaults_equal_rust_defaults() -> None:
    import json

    rust = json.loads(_core.default_config_json())
    assert to_dict(dlcs.ExperimentConfig()) == rust["ExperimentConfig"]
    assert to_dict(dlcs.LcsConfig()) == rust["LcsConfig"]
    assert to_dict(dlcs.WorldConfig()) == rust["WorldConfig"]


def test_sizes_of_the_hierarchy() -> None:
    cfg = dlcs.ExperimentConfig.preset("thesis")
    assert [getattr(cfg.lcs, k).population for k in ("c1", "c2")] == [10, 10]
    assert all(getattr(cfg.lcs, k).population >= 30 for k in ("l1", "l2", "l3"))
    assert (cfg.lcs.c1.condition_len, cfg.lcs.c1.action_len) == (2, 1)
    assert (cfg.lcs.l3.condition_len, cfg.lcs.l3.action_len) == (4, 4)
    assert cfg.task.sensors == "thesis" and cfg.task.coordinator_inputs == "flags"


def test_the_default_preset_is_the_worlds_preset_over_xcs() -> None:
    # docs/DECISIONS.md W13: XCS in every slot trained on generated worlds with the path sensors.
    cfg = dlcs.ExperimentConfig()
    assert cfg == dlcs.ExperimentConfig.preset("worlds") == dlcs.ExperimentConfig.preset("default")
    assert cfg != dlcs.ExperimentConfig.preset("thesis") and cfg != dlcs.ExperimentConfig.preset("strength")
    assert all(getattr(cfg.lcs, s).algorithm.kind == "xcs" for s in ("l1", "l2", "l3", "c1", "c2"))
    assert (cfg.task.sensors, cfg.task.judge, cfg.task.coordinator_inputs) == ("path", "geodesic", "sensors")
    assert (cfg.schedule.worlds.kind, cfg.schedule.worlds.per) == ("generated", "episode")
    # The `xcs` preset is the same learners in the default layout with the `feasible` sensors.
    xcs = dlcs.ExperimentConfig.preset("xcs")
    assert (xcs.task.sensors, xcs.task.judge, xcs.schedule.worlds.kind) == ("feasible", "local", "fixed")
    assert xcs.lcs == cfg.lcs
    # L2 and L3 read the 4 thesis bits and the 8-bit infeasible-move mask.
    assert (cfg.lcs.l2.condition_len, cfg.lcs.l3.condition_len, cfg.lcs.l1.condition_len) == (12, 12, 4)
    with pytest.raises(dlcs.ConfigError, match="preset"):
        dlcs.ExperimentConfig.preset("nope")


def test_toml_round_trip(tmp_path: Path) -> None:
    cfg = dlcs.ExperimentConfig()
    cfg.lcs.l2.population = 44
    cfg.world.p_danger = 0.05
    path = cfg.to_toml(tmp_path / "c.toml")
    back = dlcs.ExperimentConfig.from_toml(path)
    assert back == cfg


def test_partial_toml_keeps_defaults_per_lcs(tmp_path: Path) -> None:
    p = tmp_path / "partial.toml"
    p.write_text("[lcs.c1]\npopulation = 20\n\n[world]\np_danger = 0.0\n")
    cfg = dlcs.ExperimentConfig.from_toml(p)
    assert cfg.lcs.c1.population == 20
    assert (cfg.lcs.c1.condition_len, cfg.lcs.c1.action_len) == (2, 1)  # C1's shape, not L1's
    assert cfg.world.p_danger == 0.0
    assert cfg.lcs.l1.population == dlcs.ExperimentConfig().lcs.l1.population


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[lcs.l1.ga]\np_mut = 1.5\n", "lcs.l1.ga.p_mut"),
        ("[world]\np_danger = -0.1\n", "p_danger"),
        ("[lcs.l2]\npopulaton = 3\n", "populaton"),
        ("[world.layout]\nstart = [9.0, 10.0]\n", "start"),  # inside obstacle O1
        ("this is = = not toml", "not valid TOML"),
    ],
)
def test_bad_files_name_the_file_and_field(tmp_path: Path, text: str, needle: str) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(dlcs.ConfigError) as err:
        dlcs.ExperimentConfig.from_toml(p)
    assert needle in str(err.value)
    assert str(p) in str(err.value)
    assert isinstance(err.value, ValueError)


def test_validate_catches_edits_made_in_python() -> None:
    cfg = dlcs.ExperimentConfig()
    cfg.lcs.l3.tax.bid_tax = -1.0
    with pytest.raises(ValueError, match="lcs.l3.tax.bid_tax"):
        cfg.validate()


def test_missing_file_is_clear(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="nope.toml"):
        dlcs.ExperimentConfig.from_toml(tmp_path / "nope.toml")


# -- the generated classes against the Rust schema -----------------------------------------------

import dataclasses
import json
import typing

from dlcs import config as C
from dlcs._config_base import FieldError, Record


def _schema() -> dict[str, typing.Any]:
    roots = json.loads(_core.config_schema_json())
    defs: dict[str, typing.Any] = {}
    for name, s in roots.items():
        defs.update(s.get("$defs", {}))
        defs[name] = s
    return defs


def _fields(cls: type) -> set[str]:
    tag = getattr(cls, "TAG", None)
    return {f.name for f in dataclasses.fields(cls)} - ({tag[0]} if tag else set())


def test_every_schema_type_has_its_class_with_exactly_its_fields() -> None:
    checked = 0
    for name, node in _schema().items():
        if "properties" in node:
            assert _fields(getattr(C, name)) == set(node["properties"]), name
            checked += 1
        for alt in node.get("oneOf", []):
            props = alt.get("properties", {})
            tags = [k for k, v in props.items() if "const" in v]
            if tags:
                cls = getattr(C, name + "".join(p.title() for p in props[tags[0]]["const"].split("_")))
                assert cls.TAG == (tags[0], props[tags[0]]["const"])
                assert _fields(cls) == set(props) - {tags[0]}, cls.__name__
                checked += 1
    assert checked >= 35


def _variants(tp: typing.Any) -> list[type]:
    return [a for a in typing.get_args(tp) or [tp] if isinstance(a, type) and issubclass(a, Record)]


def _sample(cls: type) -> typing.Any:
    """An instance of a variant class, required fields filled with 1."""
    hints = typing.get_type_hints(cls, vars(__import__(cls.__module__, fromlist=["_"])))
    required = {f.name: (1 if hints[f.name] is int else 1.0)
                for f in dataclasses.fields(cls)
                if f.init and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING}
    return cls(**required)


def _walk(obj: typing.Any, path: str, out: list[tuple[str, typing.Any]]) -> None:
    hints = typing.get_type_hints(type(obj), vars(__import__(type(obj).__module__, fromlist=["_"])))
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        out.append((f"{path}.{f.name}".lstrip("."), hints[f.name]))
        if isinstance(value, Record):
            _walk(value, f"{path}.{f.name}", out)


def test_every_field_is_an_attribute_and_every_variant_round_trips_through_rust() -> None:
    cfg = dlcs.ExperimentConfig()
    fields: list[tuple[str, typing.Any]] = []
    _walk(cfg, "", fields)
    assert len(fields) > 150  # the five LCSs, the world, schedule, recording, reward
    variants = 0
    for path, tp in fields:
        *parents, leaf = path.split(".")
        owner = cfg
        for p in parents:
            owner = getattr(owner, p)
        original = getattr(owner, leaf)
        setattr(owner, leaf, original)  # attribute access at every level
        for variant in _variants(tp):
            if variant is type(original) or getattr(variant, "TAG", None) is None:
                continue
            setattr(owner, leaf, _sample(variant))
            try:
                back = dlcs.ExperimentConfig.from_json(cfg.to_json())
            except dlcs.ConfigError as e:  # a variant Rust refuses in this place must say where
                assert path in str(e) or leaf in str(e), (path, variant, e)
            else:
                node = back
                for p in path.split("."):
                    node = getattr(node, p)
                assert node == getattr(owner, leaf), (path, variant)  # serde's defaults = the class's
            variants += 1
            setattr(owner, leaf, original)
    assert variants > 40
    assert cfg == dlcs.ExperimentConfig()


def test_nested_attributes_work_and_reach_rust() -> None:
    cfg = dlcs.ExperimentConfig.preset("thesis")  # strength-based slots read ga and tax (XCS refuses them, R3)
    cfg.schedule.phase_length = 20_000
    cfg.lcs.l1.ga.trigger = C.GaTriggerSteadyState(t_max=400)
    cfg.lcs.l2.tax.rule = {"kind": "enhanced", "kappa_b": 3.0}  # a dict is built into its class
    assert isinstance(cfg.lcs.l2.tax.rule, C.TaxRuleEnhanced) and cfg.lcs.l2.tax.rule.kappa_l == 9.0
    back = json.loads(_core.normalise_config_json(cfg.to_json()))
    assert back["schedule"]["phase_length"] == 20_000
    assert back["lcs"]["l1"]["ga"]["trigger"] == {"kind": "steady_state", "window": 20, "eps_strength": 0.01,
                                                  "eps_bid": 0.05, "t_min": 50, "t_max": 400}
    assert back["lcs"]["l2"]["tax"]["rule"]["kappa_b"] == 3.0


@pytest.mark.parametrize(
    ("target", "name", "suggestion"),
    [("", "populaton", None), ("lcs.l1", "populaton", "population"), ("schedule", "phase_lenght", "phase_length"),
     ("", "algorithm", None), ("lcs.l1.ga.trigger", "perod", "period")],
)
def test_unknown_attributes_raise_naming_the_nearest_field(target: str, name: str, suggestion: str | None) -> None:
    cfg = dlcs.ExperimentConfig()
    owner: typing.Any = cfg
    for p in filter(None, target.split(".")):
        owner = getattr(owner, p)
    with pytest.raises(FieldError) as err:
        setattr(owner, name, 5)
    assert f"'{name}'" in str(err.value)
    if suggestion:
        assert f"did you mean '{suggestion}'" in str(err.value)
    assert isinstance(err.value, AttributeError) and isinstance(err.value, dlcs.ConfigError)
    assert cfg == dlcs.ExperimentConfig()


def test_the_tag_of_a_variant_is_fixed() -> None:
    with pytest.raises(FieldError, match="kind"):
        C.TaxRuleEnhanced().kind = "standard"  # type: ignore[assignment]


def test_digest_follows_the_normalised_config() -> None:
    a, b = dlcs.ExperimentConfig(), dlcs.ExperimentConfig()
    assert a.digest() == b.digest()
    b.lcs.c2.population = 11
    assert a.digest() != b.digest()
    same = a.lcs.l1.population
    assert a.digest() == dlcs.ExperimentConfig.from_dict({"lcs": {"l1": {"population": same}}}).digest()


def test_the_generator_and_the_key_check_take_a_newtype_variant() -> None:
    """A kind-tagged enum whose variant wraps a struct (the shape of a future
    `algorithm = { kind = "xcs", ... }`) becomes a class with the struct's fields, no hand edits."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("gen_config", ROOT / "scripts" / "gen_config.py")
    assert spec is not None and spec.loader is not None
    gen = importlib.util.module_from_spec(spec)
    sys.modules["gen_config"] = gen  # dataclasses look their module up
    spec.loader.exec_module(gen)
    defs = {
        "Algorithm": {"oneOf": [
            {"type": "object", "properties": {"kind": {"type": "string", "const": "scs"}}, "required": ["kind"],
             "additionalProperties": False},
            {"type": "object", "$ref": "#/$defs/XcsConfig", "properties": {"kind": {"type": "string", "const": "xcs"}},
             "required": ["kind"]},
        ]},
        "XcsConfig": {"type": "object", "additionalProperties": False,
                      "properties": {"beta": {"type": "number", "default": 0.2}, "n": {"type": "integer", "default": 400}}},
    }
    lcs = {"type": "object", "additionalProperties": False, "$defs": defs,
           "properties": {"algorithm": {"$ref": "#/$defs/Algorithm", "default": {"kind": "scs"}}}}
    empty = {"type": "object", "additionalProperties": False, "properties": {}}
    files = gen.Generator({"LcsConfig": lcs, "WorldConfig": empty, "ExperimentConfig": empty},
                          {"LcsConfig": {"algorithm": {"kind": "scs"}}, "WorldConfig": {}, "ExperimentConfig": {}}).run()
    text = files["_schema_lcs"]
    assert "class AlgorithmXcs(Record):" in text and "beta: float = 0.2" in text and "n: int = 400" in text
    assert "Algorithm: TypeAlias = AlgorithmScs | AlgorithmXcs" in text
    assert "algorithm: Algorithm = field(default_factory=lambda: AlgorithmScs())" in text
    # The Rust reader names a misspelt field of a newtype variant (the real schema's XCS).
    dlcs.LcsConfig.from_dict({"algorithm": {"kind": "xcs", "beta": 0.1}})
    with pytest.raises(dlcs.ConfigError, match="unknown field `bta`"):
        dlcs.LcsConfig.from_dict({"algorithm": {"kind": "xcs", "bta": 0.1}})
