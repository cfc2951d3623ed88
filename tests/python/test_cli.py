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
