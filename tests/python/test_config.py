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
    cfg = dlcs.ExperimentConfig()
    assert [getattr(cfg.lcs, k).population for k in ("c1", "c2")] == [10, 10]
    assert all(getattr(cfg.lcs, k).population >= 30 for k in ("l1", "l2", "l3"))
    assert (cfg.lcs.c1.condition_len, cfg.lcs.c1.action_len) == (2, 1)
    assert (cfg.lcs.l3.condition_len, cfg.lcs.l3.action_len) == (4, 4)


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
