"""What a new user trips on (issue 22): the sweep in a plain script, `dlcs rules` on a benchmark
run, `dlcs config explain`, the default seed, `dlcs --help`, the licences, the sweep file format."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time
from pathlib import Path

import polars as pl
import pytest

import dlcs
from dlcs.cli import main

ROOT = Path(__file__).resolve().parents[2]


def tiny() -> dlcs.ExperimentConfig:
    cfg = dlcs.ExperimentConfig.preset("thesis")
    cfg.schedule.phase_length = 150
    return cfg


# -- the sweep in a plain script -------------------------------------------------------------

SCRIPT = """
import dlcs
cfg = dlcs.ExperimentConfig.preset("thesis")
cfg.schedule.phase_length = 150
{body}
"""


def run_script(tmp_path: Path, body: str) -> subprocess.CompletedProcess[str]:
    script = tmp_path / "my_sweep.py"
    script.write_text(SCRIPT.format(body=textwrap.dedent(body)), encoding="utf-8")
    return subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300)


def test_an_unguarded_sweep_in_a_script_stops_at_once_saying_what_to_do(tmp_path: Path) -> None:
    t0 = time.monotonic()
    r = run_script(tmp_path, 'summary = dlcs.sweep({"a": cfg}, seeds=[1, 2], jobs=2, progress=False)\n')
    assert r.returncode != 0
    assert 'if __name__ == "__main__":' in r.stderr and "my_sweep.py (line 5)" in r.stderr, r.stderr
    assert "BrokenProcessPool" not in r.stderr
    assert time.monotonic() - t0 < 60


def test_an_unguarded_call_through_a_function_is_caught_too(tmp_path: Path) -> None:
    r = run_script(tmp_path, '''
        def go():
            return dlcs.sweep({"a": cfg}, seeds=[1, 2], jobs=2, progress=False)
        go()
    ''')
    assert r.returncode != 0 and 'if __name__ == "__main__":' in r.stderr, r.stderr


def test_every_call_that_spawns_workers_checks_the_guard(tmp_path: Path) -> None:
    # The check sits where processes are started (dlcs.runners), so run_many is caught as the
    # sweep is, and names itself.
    r = run_script(tmp_path, 'results = dlcs.run_many(cfg, seeds=[1, 2], jobs=2, progress=False)\n')
    assert r.returncode != 0
    assert "dlcs.run_many starts worker processes" in r.stderr and "my_sweep.py (line 5)" in r.stderr, r.stderr
    assert "BrokenProcessPool" not in r.stderr


def test_a_guarded_sweep_in_a_script_works(tmp_path: Path) -> None:
    r = run_script(tmp_path, '''
        if __name__ == "__main__":
            summary = dlcs.sweep({"a": cfg}, seeds=[1, 2], jobs=2, progress=False)
            print("rows", summary.height, sorted(set(summary["seed"])))
    ''')
    assert r.returncode == 0, r.stderr
    assert "rows" in r.stdout and "[1, 2]" in r.stdout


def test_an_unguarded_sweep_in_one_process_needs_no_guard(tmp_path: Path) -> None:
    r = run_script(tmp_path, 'print(dlcs.sweep({"a": cfg}, seeds=[1, 2], jobs=1, progress=False).height)\n')
    assert r.returncode == 0, r.stderr


def test_the_sweep_file_format_is_where_users_look(capsys: pytest.CaptureFixture[str]) -> None:
    assert "[configs.small]" in (dlcs.sweep.__doc__ or "")
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    text = capsys.readouterr().out
    assert "sweep file format" in text and "[configs.small]" in text and "seeds = { start = 1000" in text


def test_the_documented_sweep_file_loads(tmp_path: Path) -> None:
    doc = dlcs.sweep.__doc__ or ""
    block = textwrap.dedent(doc.split("::", 1)[1])
    (tmp_path / "s.toml").write_text(block, encoding="utf-8")
    from dlcs.sweep import load_sweep_file

    kwargs = load_sweep_file(tmp_path / "s.toml")
    assert set(kwargs["configs"]) == {"small", "large"}
    assert kwargs["configs"]["large"].lcs.l1.population == 200 and len(kwargs["seeds"]) == 15


# -- dlcs rules on a benchmark run -----------------------------------------------------------

def test_rules_on_a_benchmark_run_lists_its_learner(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "maze"
    assert main(["run", "--environment", "woods1", "--trials", "300", "--runs", "2", "--jobs", "1",
                 "--out", str(out), "--quiet", "--no-baseline"]) == 0
    capsys.readouterr()
    assert main(["rules", str(out), "--top", "5"]) == 0
    text = capsys.readouterr().out
    assert "learner: XCS" in text and "most used rules" in text
    assert (out / "rules" / "rules-learner-population.parquet").exists()
    assert main(["rules", str(out), "--lcs", "learner"]) == 0
    capsys.readouterr()
    assert main(["rules", str(out), "--lcs", "l1"]) == 2
    assert "has one learner, 'learner'" in capsys.readouterr().err
    listing = dlcs.rules(out, "learner")
    assert listing.rules.height > 0 and listing.algorithm == "xcs"


# -- config explain --------------------------------------------------------------------------

def test_config_explain_prints_meaning_default_and_range(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["config", "explain", "lcs.l1.algorithm.beta"]) == 0
    text = capsys.readouterr().out
    assert "learning rate" in text and "default: 0.2" in text
    assert "range:" in text and "expected" not in text.split("range:")[1][:3]
    doc = dlcs.config.explain("lcs.l1.algorithm.beta")
    assert doc.meaning.startswith("β") and doc.default == 0.2 and "1" in doc.range


def test_config_explain_says_a_strength_only_field_is_not_read_by_xcs() -> None:
    # The default's l1 is XCS: its tax section is read by nothing (docs/DECISIONS.md R3).
    assert "not read by XCS" in dlcs.config.explain("lcs.l1.tax.bid_tax").range
    thesis = dlcs.config.explain("lcs.l1.tax.bid_tax", preset="thesis")
    assert "not read" not in thesis.range and thesis.range


def test_config_explain_of_a_section_lists_fields_and_kinds(capsys: pytest.CaptureFixture[str]) -> None:
    doc = dlcs.config.explain("lcs.l1.algorithm")
    assert 'kind = "xcs"' in doc.kinds and 'kind = "strength"' in doc.kinds and "beta" in doc.fields
    thesis = dlcs.config.explain("lcs.l1.algorithm", preset="thesis")
    assert thesis.kind == 'kind = "strength"'


@pytest.mark.parametrize("preset", ["default", "thesis", "strength", "xcs", "worlds"])
def test_config_show_prints_the_preset_whole(preset: str, capsys: pytest.CaptureFixture[str],
                                             tmp_path: Path) -> None:
    # The presets are data files merged over the thesis (docs/DECISIONS.md RP1); `config show`
    # prints what one resolves to, every field, as a TOML file that reads back as the preset.
    import tomllib

    assert main(["config", "show", "--preset", preset]) == 0
    text = capsys.readouterr().out
    data = tomllib.loads(text)
    assert set(data) >= {"task", "learners", "lcs", "world", "schedule"}
    assert data["lcs"]["l1"]["algorithm"]["kind"] == ("strength" if preset in ("thesis", "strength") else "xcs")
    path = tmp_path / "shown.toml"
    path.write_text(text)
    assert dlcs.ExperimentConfig.from_toml(path) == dlcs.ExperimentConfig.preset(preset)
    assert main(["config", "show", "--config", str(path), "--json"]) == 0
    assert dlcs.ExperimentConfig.from_json(capsys.readouterr().out) == dlcs.ExperimentConfig.preset(preset)


def test_config_explain_names_a_misspelt_field(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["config", "explain", "lcs.l1.populaton"]) == 2
    assert "did you mean 'population'" in capsys.readouterr().err


def test_every_field_of_the_reference_is_explained() -> None:
    from dlcs.explain import leaf_paths, reference_markdown

    paths = list(leaf_paths())
    assert "lcs.l1.algorithm.beta" in paths and "schedule.phase_length" in paths and len(paths) > 100
    page = reference_markdown()
    assert "| `beta` |" in page and "## `lcs.l1.algorithm`" in page
    # Kinds the default does not use are documented too, with the fields they bring.
    other = page.split("# Kinds the default preset does not use", 1)[1]
    tournament = other.split('## `lcs.<slot>.algorithm.selection`: `kind = "tournament"`', 1)[1].split("\n## ", 1)[0]
    assert "| `tau` |" in tournament and "`0.4`" in tournament
    # The default trains on generated worlds: that kind's fields are in the main part.
    worlds = page.split("# Kinds the default preset does not use", 1)[0].split("## `schedule.worlds`\n", 1)[1]
    worlds = worlds.split("\n## ", 1)[0]
    assert "| `per` |" in worlds and "| `generator` |" in worlds and "| `episode_length` |" in worlds
    assert '`kind = "mutespec"`' in other and '`kind = "enhanced"`' in other


# -- seeds, help, licences -------------------------------------------------------------------

def test_experiment_takes_its_seed_positionally_and_defaults_to_the_cli_s() -> None:
    a = dlcs.Experiment(tiny(), 1000)
    assert a.seed == 1000 == dlcs.Experiment(tiny()).seed
    from dlcs.cli import build_parser

    assert build_parser().parse_args(["run"]).seed == 1000
    a.run(progress=False)
    b = dlcs.Experiment(tiny(), seed=1000)
    b.run(progress=False)
    assert a.summary().equals(b.summary())


def test_help_is_plain_text(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    assert "``" not in text and ":func:" not in text and "dlcs run --out out" in text


def test_the_declared_licences_are_there() -> None:
    assert "Permission is hereby granted" in (ROOT / "LICENSE-MIT").read_text()
    assert "Apache License" in (ROOT / "LICENSE-APACHE").read_text()
    assert 'license = "MIT OR Apache-2.0"' in (ROOT / "pyproject.toml").read_text()


def test_curves_and_summary_have_docstrings() -> None:
    for name in ("curves", "summary", "events", "trajectory"):
        assert len(getattr(dlcs.Experiment, name).__doc__ or "") > 80, name


# -- benchmark environments at the field's standard ------------------------------------------

def test_benchmark_environments_default_to_their_standard_trials() -> None:
    from dlcs.trials import STANDARD_TRIALS, set_environment

    cfg = set_environment(dlcs.ExperimentConfig(), "mux11")
    assert cfg.environment.trials == STANDARD_TRIALS["mux11"] == 60_000
    mine = dlcs.ExperimentConfig()
    mine.environment.trials = 1_234  # set by the user: kept
    assert set_environment(mine, "mux11").environment.trials == 1_234
    exp = dlcs.Experiment(cfg, 1)
    exp.run(progress=False)
    accuracy = exp.summary().filter(pl.col("metric") == "correct")["window"][0]
    assert accuracy > 0.99  # 4,000 trials left XCS at 0.82 (issue 22)


def test_config_fields_carry_their_meaning_where_editors_and_the_api_reference_look() -> None:
    # Each generated field is followed by its Rust doc comment as an attribute docstring.
    import ast
    import inspect

    from dlcs import _schema_lcs

    tree = ast.parse(inspect.getsource(_schema_lcs))
    xcs = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "AlgorithmXcs")
    docs: dict[str, str] = {}
    for field, after in zip(xcs.body, xcs.body[1:]):
        if (isinstance(field, ast.AnnAssign) and isinstance(field.target, ast.Name) and isinstance(after, ast.Expr)
                and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str)):
            docs[field.target.id] = after.value.value
    assert "learning rate" in docs["beta"] and "accuracy" in docs["alpha"], docs
    assert len(docs) >= 20


def test_config_explain_reaches_the_fields_of_other_kinds(capsys: pytest.CaptureFixture[str]) -> None:
    # The default's XCS selection is a roulette; tau belongs to the tournament kind.
    assert main(["config", "explain", "lcs.l1.algorithm.selection.tau"]) == 0
    out = capsys.readouterr().out
    assert 'selection.kind = "tournament"' in out and "default: 0.4" in out and "(0, 1]" in out
    assert main(["config", "explain", "lcs.l1.algorithm.selection.taux"]) == 2
    assert "has no field 'taux'" in capsys.readouterr().err
