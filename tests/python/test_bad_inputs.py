"""Every bad input ends in a named error (or is a valid run): configs fuzzed with hypothesis, the
CLI through subprocess, damaged checkpoints, two runs racing for one folder. Inputs stay
byte-identical. Counts are printed (pytest -s) for the record."""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dlcs
from dlcs import _core

ENV = {**os.environ, "PYTHONHASHSEED": "0"}
TALLY: Counter[str] = Counter()


def _paths(value: Any, prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    out = [prefix] if prefix else []
    if isinstance(value, dict):
        for k, v in value.items():
            out += _paths(v, (*prefix, k))
    return out


DEFAULT = dlcs.ExperimentConfig().to_dict()
PATHS = _paths(DEFAULT)
WEIRD = st.one_of(
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([0, -1, 2**31, 2**32, 2**40, 2**63, 2**64 - 1, 2**64, 10**9, 10**18]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.booleans(),
    st.none(),
    st.lists(st.integers(-3, 3), max_size=3),
    st.dictionaries(st.sampled_from(["kind", "kapa_b", "power", "x", "period"]),
                    st.one_of(st.sampled_from(["standard", "enhanced", "roulette", "xcs", "period"]),
                              st.integers(-5, 5)), max_size=3),
)


def _set(data: dict[str, Any], path: tuple[str, ...], value: Any) -> None:
    node = data
    for p in path[:-1]:
        if not isinstance(node.get(p), dict):
            node[p] = {}
        node = node[p]
    node[path[-1]] = value


def _small(cfg: dlcs.ExperimentConfig) -> bool:
    """Small enough to build and run a few iterations in a test."""
    return all(getattr(cfg.lcs, k).population <= 5_000 for k in ("l1", "l2", "l3", "c1", "c2"))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(edits=st.lists(st.tuples(st.sampled_from(PATHS), WEIRD), min_size=1, max_size=3),
       extra=st.one_of(st.none(), st.tuples(st.sampled_from(PATHS), st.text(min_size=1, max_size=6))))
def test_fuzzed_config_dicts_end_in_a_named_error_or_a_valid_config(edits: list[Any], extra: Any) -> None:
    data = json.loads(json.dumps(DEFAULT))
    for path, value in edits:
        _set(data, path, value)
    if extra is not None:
        _set(data, (*extra[0][:-1], extra[1]), 1)
    try:
        cfg = dlcs.ExperimentConfig.from_dict(data)
    except dlcs.ConfigError as e:
        msg = str(e)
        assert msg and "\n" not in msg.strip(), msg
        TALLY["config: named error"] += 1
        return
    TALLY["config: valid"] += 1
    cfg.validate()
    assert dlcs.ExperimentConfig.from_json(cfg.to_json()) == cfg
    if _small(cfg):
        cfg.schedule.phase_length = 30
        cfg.recording.trajectory_iterations = 10
        try:
            exp = dlcs.Experiment(cfg, seed=1)
            exp.run(200, progress=False)
            TALLY["config: ran"] += 1
        except dlcs.ConfigError:
            TALLY["config: refused at construction"] += 1


@settings(max_examples=150, deadline=None)
@given(text=st.one_of(st.binary(max_size=64).map(lambda b: b.decode("latin-1")), st.text(max_size=60),
                      st.sampled_from(["[lcs.l1]\npopulation = nan\n", "[world]\np_danger = inf\n",
                                       "lcs = 5\n", "[lcs.l1.tax.rule]\nkind = 'standard'\nkapa_b = 3\n",
                                       "[schedule]\nphase_length = 0\n", "[lcs.l1]\npopulation = 1000000000\n",
                                       "[lcs.l1]\ncondition_len = 1099511627776\n", "preset = 'nope'\n"])))
def test_fuzzed_toml_files_end_in_a_named_error_and_stay_untouched(tmp_path_factory: pytest.TempPathFactory,
                                                                   text: str) -> None:
    path = tmp_path_factory.mktemp("toml") / "c.toml"
    path.write_bytes(text.encode("utf-8", "surrogatepass") if isinstance(text, str) else text)
    before = path.read_bytes()
    try:
        dlcs.ExperimentConfig.from_toml(path)
        TALLY["toml: valid"] += 1
    except dlcs.ConfigError as e:
        assert str(path) in str(e), str(e)
        TALLY["toml: named error"] += 1
    assert path.read_bytes() == before


@pytest.mark.parametrize(
    ("data", "needle"),
    [({"lcs": {"l1": {"population": "many"}}}, "lcs.l1.population"),
     ({"lcs": {"l1": {"population": 10**9}}}, "GiB"),
     ({"lcs": {"c1": {"condition_len": 2**40, "population": 10}}}, "lcs.c1.condition_len"),
     ({"world": {"p_danger": math.nan}}, "world.p_danger"),
     ({"lcs": {"l1": {"tax": {"rule": {"kind": "standard", "kapa_b": 3}}}}}, "kapa_b"),
     ({"schedule": {"phase_length": 0}}, "phase_length"),
     ({"schedule": {"phase_length": -1}}, "schedule.phase_length")],
)
def test_the_issues_examples_are_named_errors(data: dict[str, Any], needle: str) -> None:
    with pytest.raises(dlcs.ConfigError, match=needle.replace(".", r"\.")):
        dlcs.ExperimentConfig.from_dict(data)



# issue 21: texts the Rust reader once accepted with the key dropped (docs/DECISIONS.md R2).
ISSUE_21_TEXTS = [
    ("kind.toml", {"lcs": {"l1": {"tax": {"rule": {"kind": "standard", "kapa_b": 3.0}}}}},
     "[lcs.l1.tax.rule]\nkind = 'standard'\nkapa_b = 3.0\n", "lcs.l1.tax.rule", "kapa_b"),
    ("nokind.toml", {"preset": "thesis", "lcs": {"l1": {"tax": {"rule": {"kapa_b": 3.0}}}}},
     "preset = 'thesis'\n[lcs.l1.tax.rule]\nkapa_b = 3.0\n", "lcs.l1.tax.rule", "kapa_b"),
    ("covering.toml", {"lcs": {"l3": {"covering": {"kind": "none", "k": 3}}}},
     "[lcs.l3.covering]\nkind = 'none'\nk = 3\n", "lcs.l3.covering", "k"),
    ("xcs.toml", {"lcs": {"l2": {"algorithm": {"kind": "xcs", "bid_tax": 0.5}}}},
     "[lcs.l2.algorithm]\nkind = 'xcs'\nbid_tax = 0.5\n", "lcs.l2.algorithm", "bid_tax"),
]


@pytest.mark.parametrize(("name", "data", "toml", "field", "key"), ISSUE_21_TEXTS)
def test_issue_21_texts_are_refused_by_name_from_python_and_the_cli(tmp_path: Path, name: str,
                                                                     data: dict[str, Any], toml: str,
                                                                     field: str, key: str) -> None:
    needle = f"field '{field}.{key}': unknown field `{key}`"
    with pytest.raises(dlcs.ConfigError, match=re.escape(needle)):
        dlcs.ExperimentConfig.from_dict(data)
    path = tmp_path / name
    path.write_text(toml)
    with pytest.raises(dlcs.ConfigError, match=re.escape(needle)):
        dlcs.ExperimentConfig.from_toml(path)
    r = _cli("run", "--quiet", "--no-baseline", "--jobs", "1", "--phase-length", "40", "--config", str(path),
             "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert needle in r.stderr and name in r.stderr, r.stderr
    assert not (tmp_path / "o").exists()


# issue 21: a strength-only field over an XCS slot (the default preset's l1) is read by nothing:
# refused by name (docs/DECISIONS.md R3); the same over the thesis's strength slot runs.
def test_a_strength_only_field_on_an_xcs_slot_is_refused_by_name(tmp_path: Path) -> None:
    needle = ("config field 'lcs.l1.tax.bid_tax' = 0.5: the slot's algorithm is xcs, which has no bid or life tax; "
              'this field applies to algorithm kind = "strength"')
    with pytest.raises(dlcs.ConfigError, match=re.escape(needle)):
        dlcs.ExperimentConfig.from_dict({"lcs": {"l1": {"tax": {"bid_tax": 0.5}}}})
    path = tmp_path / "bid_tax.toml"
    path.write_text("[lcs.l1.tax]\nbid_tax = 0.5\n")
    with pytest.raises(dlcs.ConfigError, match=re.escape(needle)):
        dlcs.ExperimentConfig.from_toml(path)
    # An attribute edit reaches the same reader when the config crosses into Rust.
    cfg = dlcs.ExperimentConfig()
    cfg.lcs.l1.tax.bid_tax = 0.5
    with pytest.raises(dlcs.ConfigError, match=re.escape(needle)):
        dlcs.Experiment(cfg)
    with pytest.raises(dlcs.ConfigError, match=re.escape("'lcs.l1.ga.p_mut' = 0.5: the slot's algorithm is xcs")):
        dlcs.ExperimentConfig.from_dict({"lcs": {"l1": {"ga": {"p_mut": 0.5}}}})
    r = _cli("run", "--quiet", "--no-baseline", "--jobs", "1", "--phase-length", "40", "--config", str(path),
             "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert needle in r.stderr and "bid_tax.toml" in r.stderr, r.stderr
    assert not (tmp_path / "o").exists()
    # Read where it applies; a complete default config (its XCS slots carry the sections) reads back.
    thesis = dlcs.ExperimentConfig.from_dict({"preset": "thesis", "lcs": {"l1": {"tax": {"bid_tax": 0.5}}}})
    assert thesis.lcs.l1.tax.bid_tax == 0.5
    default = dlcs.ExperimentConfig()
    assert dlcs.ExperimentConfig.from_json(default.to_json()) == default


def test_python_api_refuses_what_would_wrap_or_go_silent() -> None:
    with pytest.raises(dlcs.ConfigError, match="seed"):
        dlcs.Experiment(seed=-1)
    with pytest.raises(dlcs.ConfigError, match="seed"):
        dlcs.Experiment(seed=2**64)
    exp = dlcs.Experiment(seed=2**64 - 1)
    with pytest.raises(dlcs.ConfigError, match="iterations = -5"):
        exp.run(-5)
    cs = dlcs.ClassifierSystem(dlcs.LcsConfig(condition_len=6, action_len=1, population=50), seed=1)
    for messages, actions, reward, needle in [([64], [0], 1.0, "wider than the 6-bit condition"),
                                              ([-1], [0], 1.0, "non-negative"),
                                              ([1], [2], 1.0, "wider than the 1-bit action"),
                                              ([1], [0], math.nan, "reward = NaN")]:
        total = cs.total_strength
        with pytest.raises(dlcs.ConfigError, match=needle):
            cs.run_single_step(np.array(messages), np.array(actions), reward=reward)
        assert cs.total_strength == total  # nothing ran


# -- the CLI through subprocess ------------------------------------------------------------------

def _cli(*args: str, cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "dlcs.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, env=ENV)


def _digest(folder: Path) -> dict[str, str]:
    return {str(p): hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.rglob("*") if p.is_file()}


def _corpus(d: Path) -> list[list[str]]:
    (d / "inputs").mkdir()
    files = {
        "binary.toml": bytes(range(256)), "nan.toml": b"[world]\np_danger = nan\n",
        "unknown.toml": b"[lcs.l1]\npopulaton = 3\n", "type.toml": b"[lcs.l1]\npopulation = 'many'\n",
        "huge.toml": b"[lcs.l1]\npopulation = 1000000000\n", "wide.toml": b"[lcs.c1]\ncondition_len = 1099511627776\n",
        "kapa.toml": b"[lcs.l1.tax.rule]\nkind = 'standard'\nkapa_b = 3\n", "syntax.toml": b"this is = = not toml",
        "sweep-bad.toml": b"[configs.a]\nlcs.l1.ga.p_mut = 2.0\n", "afile": b"not a folder\n",
    }
    for name, data in files.items():
        (d / "inputs" / name).write_bytes(data)
    i = d / "inputs"
    out = str(d / "o")
    run = ["run", "--quiet", "--no-baseline", "--jobs", "1", "--phase-length", "40"]
    return [
        [*run, "--seed", "-1", "--out", out], [*run, "--seed", str(2**64), "--out", out],
        [*run, "--seed", str(2**64 - 1), "--runs", "2", "--out", out], [*run, "--runs", "0", "--out", out],
        [*run, "--jobs", "-1", "--out", out], ["run", "--phase-length", "0", "--out", out],
        ["run", "--phase-length", "-3", "--out", out], [*run, "--checkpoint-every", "0", "--out", out],
        [*run, "--seed", "many", "--out", out], [*run, "--config", str(i), "--out", out],
        *([*run, "--config", str(i / n), "--out", out] for n in files if n.endswith(".toml")),
        [*run, "--config", str(i / "missing.toml"), "--out", out], [*run, "--out", str(i / "afile")],
        [*run, "--out", "/dev/null"], [*run, "--out", str(i / "afile" / "sub")],
        [*run, "--resume", str(i)], [*run, "--resume", str(i / "afile")], [*run, "--resume", str(d / "nowhere")],
        ["sweep", str(i)], ["sweep", str(i / "binary.toml")], ["sweep", str(i / "sweep-bad.toml")],
        ["sweep", str(i / "missing.toml")], ["experiment", "E9.9", "--out", out],
        ["report", "--only", "E9.9", "--out", out], ["report", "--backend", "spark"], ["frobnicate"],
    ]


def test_cli_corpus_every_bad_input_is_one_line_and_a_nonzero_exit(tmp_path: Path) -> None:
    cases = _corpus(tmp_path)
    before = _digest(tmp_path / "inputs")
    for args in cases:
        r = _cli(*args, cwd=tmp_path)
        lines = [line for line in r.stderr.splitlines() if line.strip()]
        assert r.returncode == 2, (args, r.returncode, r.stderr)
        assert len(lines) == 1 and lines[0].startswith("dlcs"), (args, r.stderr)
        assert "Traceback" not in r.stderr and "internal error" not in r.stderr, (args, r.stderr)
        TALLY["cli: named error"] += 1
    assert _digest(tmp_path / "inputs") == before  # every input byte-identical
    assert not (tmp_path / "o").exists()  # nothing was started
    # the largest seed is a valid run, and its seed survives the tables (u64, not i64)
    r = _cli("run", "--quiet", "--no-baseline", "--jobs", "1", "--phase-length", "40", "--runs", "1",
             "--seed", str(2**64 - 1), "--out", str(tmp_path / "max"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert pl.read_parquet(tmp_path / "max" / "summary.parquet")["seed"].unique().to_list() == [2**64 - 1]
    TALLY["cli: valid run"] += 1


# -- checkpoints ---------------------------------------------------------------------------------

def test_every_cut_and_every_byte_flip_of_a_checkpoint_is_refused(tmp_path: Path) -> None:
    cfg = dlcs.ExperimentConfig()
    cfg.schedule.phase_length = 60
    for k in ("l1", "l2", "l3"):
        getattr(cfg.lcs, k).population = 20
    exp = dlcs.Experiment(cfg, seed=5)
    exp.run(100, progress=False)
    good = exp.to_bytes()
    refused = 0
    for cut in range(len(good)):
        with pytest.raises(dlcs.CheckpointError):
            dlcs.Experiment.from_bytes(good[:cut])
        refused += 1
    for i in range(len(good)):
        for bit in (0x01, 0x80):
            bad = bytearray(good)
            bad[i] ^= bit
            with pytest.raises(dlcs.CheckpointError):
                dlcs.Experiment.from_bytes(bytes(bad))
            refused += 1
    TALLY["checkpoint: API refusals"] += refused
    assert refused == 3 * len(good)


def test_resume_refuses_damaged_checkpoints_with_one_line(tmp_path: Path) -> None:
    run = tmp_path / "run"
    args = ["run", "--quiet", "--no-baseline", "--jobs", "1", "--phase-length", "40", "--runs", "1"]
    assert _cli(*args, "--out", str(run), "--checkpoint-every", "100", cwd=tmp_path).returncode == 0
    (ckpt,) = sorted((run / "checkpoints" / "seed-1000").glob("*.dlcs"))[-1:]
    good = ckpt.read_bytes()
    positions = sorted({0, 3, 4, 8, 12, 20, 40, len(good) // 3, len(good) // 2, len(good) - 9, len(good) - 1})
    damages = [good[:n] for n in (0, 7, 30, len(good) // 2, len(good) - 1)]
    damages += [good[:i] + bytes([good[i] ^ 0x10]) + good[i + 1:] for i in positions]
    for bad in damages:
        ckpt.write_bytes(bad)
        r = _cli("run", "--resume", str(run), "--quiet", "--no-baseline", "--jobs", "1", cwd=tmp_path)
        lines = [line for line in r.stderr.splitlines() if line.strip()]
        assert r.returncode == 2 and len(lines) == 1 and "checkpoint" in lines[0], r.stderr
        assert ckpt.read_bytes() == bad  # refused, not rewritten
        TALLY["checkpoint: --resume refusals"] += 1


# -- two writers, one folder ---------------------------------------------------------------------

def test_two_runs_into_one_folder_one_fails_clearly_the_other_is_whole(tmp_path: Path) -> None:
    out = tmp_path / "shared"
    common = ["run", "--quiet", "--no-baseline", "--jobs", "1", "--runs", "2", "--out", str(out)]
    first = subprocess.Popen([sys.executable, "-m", "dlcs.cli", *common, "--phase-length", "4000", "--seed", "10"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path, env=ENV)
    deadline = time.monotonic() + 60
    while not (out / ".dlcs.lock").exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    t0 = time.monotonic()
    second = _cli(*common, "--phase-length", "40", "--seed", "500", cwd=tmp_path)
    assert time.monotonic() - t0 < 30  # it fails fast, it does not wait
    assert second.returncode == 2 and "in use by another dlcs process" in second.stderr, second.stderr
    assert len(second.stderr.strip().splitlines()) == 1
    _, err = first.communicate(timeout=600)
    assert first.returncode == 0, err
    meta = json.loads((out / "run.json").read_text())
    assert meta["finished"] and meta["seeds"] == [10, 11]
    for table in ("summary", "curves", "events"):
        assert sorted(pl.read_parquet(out / f"{table}.parquet")["seed"].unique().to_list()) == [10, 11]
    assert dlcs.ExperimentConfig.from_toml(out / "config.toml").schedule.phase_length == 4000
    TALLY["concurrency: second writer refused"] += 1


def test_zz_print_the_tally() -> None:
    print("\nbad-input tally:", dict(sorted(TALLY.items())))
