"""`dlcs run`: the main job end to end on small settings, and its errors."""

from pathlib import Path

import polars as pl
import pytest

from dlcs.cli import main


def test_run_writes_table_data_and_plots(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    rc = main(["run", "--runs", "3", "--phase-length", "300", "--out", str(out), "--jobs", "2", "--quiet"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "test: global" in text and "random" in text and "± " in text
    for name in ["curves.parquet", "summary.parquet", "events.parquet", "performance.parquet",
                 "config.toml", "run.json", "curves.png", "curves_window.png", "trajectory.png",
                 "trajectory.parquet"]:
        assert (out / name).stat().st_size > 0, name
    summary = pl.read_parquet(out / "summary.parquet")
    assert sorted(summary["seed"].unique().to_list()) == [1000, 1001, 1002]
    perf = pl.read_parquet(out / "performance.parquet")
    assert perf.filter(pl.col("measure") == "test: global")["runs"][0] == 3
    assert not list(out.glob(".*.tmp"))  # atomic writes leave no temporary files
    # The frozen test on held-out generated layouts beside the own world (--held-out, default 10):
    # printed, and one row per run and world; the own world's row is the run's phase C bit for bit.
    assert "generated layouts of held-out seeds" in text and "\ngenerated " in text
    held = pl.read_parquet(out / "held_out_tests.parquet")
    assert held.group_by("seed").len()["len"].to_list() == [11, 11, 11]
    assert held.filter(pl.col("world").str.starts_with("generated")).height == 30
    own = held.filter(pl.col("world") == "own").sort("seed")
    phase_c = summary.filter((pl.col("phase") == "C") & (pl.col("metric") == "global")).sort("seed")
    assert own["global"].to_list() == phase_c["cumulative"].to_list()
    assert (own["oracle_deliveries"] > 0).all()
    # --held-out 0 tests nothing beyond phase C.
    none = tmp_path / "none"
    assert main(["run", "--runs", "1", "--phase-length", "200", "--out", str(none), "--jobs", "1", "--quiet",
                 "--no-baseline", "--held-out", "0"]) == 0
    assert "held-out" not in capsys.readouterr().out and not (none / "held_out_tests.parquet").exists()


def test_run_rejects_a_bad_config_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[lcs.l2]\npopulation = 0\n")
    rc = main(["run", "--config", str(bad), "--out", str(tmp_path / "o"), "--quiet"])
    assert rc == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "lcs.l2.population" in err
    assert not (tmp_path / "o").exists()  # nothing written


def test_help_documents_every_option(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = capsys.readouterr().out
    for option in ["--config", "--runs", "--seed", "--out", "--jobs", "--profile", "--phase-length"]:
        assert option in text


def test_checkpoint_every_and_resume_give_the_uninterrupted_results(tmp_path: Path) -> None:
    import json

    import dlcs

    args = ["--runs", "2", "--phase-length", "300", "--jobs", "1", "--quiet", "--no-baseline"]
    full = tmp_path / "full"
    assert main(["run", *args, "--out", str(full), "--checkpoint-every", "700"]) == 0
    assert sorted(p.name for p in (full / "checkpoints").iterdir()) == ["seed-1000", "seed-1001"]
    # An "interrupted" run: config and seeds on disk, seed 1000 stopped at iteration 950,
    # seed 1001 never started.
    part = tmp_path / "part"
    cfg = dlcs.ExperimentConfig.from_toml(full / "config.toml")
    cfg.to_toml(part / "config.toml")
    (part / "run.json").write_text(json.dumps({"seeds": [1000, 1001], "checkpoint_every": 700}))
    e = dlcs.Experiment(cfg, seed=1000)
    e.run(950, progress=False)
    e.save_rotating(part / "checkpoints" / "seed-1000")
    assert main(["run", "--resume", str(part), "--jobs", "1", "--quiet", "--no-baseline"]) == 0
    a = pl.read_parquet(full / "summary.parquet")
    b = pl.read_parquet(part / "summary.parquet")
    assert a.equals(b)
    assert pl.read_parquet(full / "curves.parquet").equals(pl.read_parquet(part / "curves.parquet"))


def test_preset_picks_the_base_a_config_file_is_merged_over(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import argparse

    from dlcs import ExperimentConfig
    from dlcs.cli import build_parser
    from dlcs.commands import _load_config

    part = tmp_path / "part.toml"
    part.write_text("[lcs.l1]\npopulation = 55\n")

    def load(*argv: str, preset: str = "default") -> ExperimentConfig:
        args: argparse.Namespace = build_parser().parse_args(["run", *argv])
        return _load_config(args, preset)

    thesis, default = ExperimentConfig.preset("thesis"), ExperimentConfig()
    assert load() == default and load("--preset", "thesis") == thesis
    over_thesis = load("--config", str(part), "--preset", "thesis")
    assert over_thesis.lcs.l1.population == 55 and over_thesis.lcs.c1 == thesis.lcs.c1
    assert load("--config", str(part)).task == default.task
    # The thesis's experiments default to the thesis's protocol.
    assert load(preset="thesis") == thesis
    named = tmp_path / "named.toml"
    named.write_text('preset = "thesis"\n')
    assert load("--config", str(named)) == thesis
    rc = main(["run", "--config", str(named), "--preset", "strength", "--out", str(tmp_path / "o"), "--quiet"])
    assert rc == 2 and "names preset 'thesis'" in capsys.readouterr().err
    rc = main(["run", "--preset", "nope", "--out", str(tmp_path / "o"), "--quiet"])
    assert rc == 2 and "preset" in capsys.readouterr().err and not (tmp_path / "o").exists()
