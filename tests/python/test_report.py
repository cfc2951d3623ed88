"""The report: a reduced version of every experiment runs and every table and figure is in it."""

from __future__ import annotations

import re
import time
from pathlib import Path

import polars as pl
import pytest

from dlcs import ExperimentConfig
from dlcs.cli import main
from dlcs.experiments import EXPERIMENTS, Study, item_slug
from dlcs.report import build_report, enhancement_pairs, format_text, run_experiment
from test_experiments import standin_registry


def reduced_base() -> ExperimentConfig:
    """Short trajectories keep the 45 trajectory figures of the reduced report cheap to draw."""
    base = ExperimentConfig()
    base.recording.trajectory_iterations = 60
    return base


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Study]:
    out = tmp_path_factory.mktemp("report")
    study = Study(out, base=reduced_base(), runs=3, phase_length=200, jobs=2, progress=False,
                  configs=standin_registry())
    with study:
        build_report(study)
    return out, study


def test_report_has_every_table_and_figure(report: tuple[Path, Study]) -> None:
    out, study = report
    html = (out / "report.html").read_text(encoding="utf-8")
    ids = set(re.findall(r"id='([^']+)'", html))
    for exp in EXPERIMENTS.values():
        assert item_slug(exp.name) in ids
        for t in exp.tables:
            slug = item_slug(t.id)
            assert slug in ids, f"{t.id} missing from the report"
            csv = out / "tables" / f"{slug}.csv"
            assert csv.exists() and pl.read_csv(csv).height > 0
            assert (out / "tables" / f"{slug}.parquet").exists()
        for f in exp.figures:
            slug = item_slug(f.id)
            assert slug in ids, f"{f.id} missing from the report"
            png = out / "figures" / f"{slug}.png"
            assert png.exists() and png.stat().st_size > 5_000, f"{png} empty"
            assert f"src='figures/{slug}.png'" in html
    # 15 concrete configs x 3 seeds + the trajectory / scenario seeds (101..105)
    assert study.executed >= 45


def test_report_summary_names_every_enhancement(report: tuple[Path, Study]) -> None:
    out, _ = report
    html = (out / "report.html").read_text(encoding="utf-8")
    summary = html.split("<h2 id='summary'>", 1)[1].split("<h2", 1)[0]
    for before, after, _what in enhancement_pairs():
        assert f"{after}" in summary and "→" in summary
    assert "Helped" in summary and "Hurt" in summary and "No significant effect" in summary
    assert "p (Welch)" in summary and "Cohen&#x27;s d" in summary


def test_second_report_recomputes_nothing(report: tuple[Path, Study]) -> None:
    out, _ = report
    png = out / "figures" / "fig-5-3.png"
    mtime = png.stat().st_mtime_ns
    t0 = time.perf_counter()
    with Study(out, base=reduced_base(), runs=3, phase_length=200, jobs=1, progress=False,
               configs=standin_registry()) as again:
        result = run_experiment("E5.1", again)
        assert again.executed == 0
    assert time.perf_counter() - t0 < 20
    assert png.stat().st_mtime_ns == mtime  # same runs, same code: the PNG is not redrawn
    text = format_text(result)
    assert "Table 5.1" in text and "P_global (C)" in text and "±" in text


def test_performance_table_tests_against_the_reference(report: tuple[Path, Study]) -> None:
    out, _ = report
    table = pl.read_parquet(out / "tables" / "table-7-1.parquet")
    assert set(table["config"]) == {"SS", "CA", "CB", "CC", "CD"}
    assert table.filter(pl.col("config") == "SS")["p"].null_count() == 5  # the reference itself
    others = table.filter(pl.col("config") != "SS")
    assert others["p"].null_count() == 0 and others["p"].is_between(0, 1).all()
    assert (others["ci_low"] <= others["diff_vs_ref"]).all() and (others["diff_vs_ref"] <= others["ci_high"]).all()


def test_cli_lists_experiments(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["experiment", "--list"]) == 0
    text = capsys.readouterr().out
    for name, exp in EXPERIMENTS.items():
        assert name in text and exp.title in text
    assert main(["experiment", "E9.9", "--out", "/nonexistent"]) == 2


def test_cli_experiment_runs_s0_only_experiment_or_reports_missing_kind(tmp_path: Path,
                                                                        capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["experiment", "E5.1", "--runs", "2", "--phase-length", "150", "--out", str(tmp_path),
               "--jobs", "1", "--quiet"])
    captured = capsys.readouterr()
    if rc == 2:
        # the core lacks the enhanced tax still: the error names the configuration and the field
        assert "configuration T1" in captured.err and "unknown variant" in captured.err
        return
    assert rc == 0
    assert "Table 5.1" in captured.out
    assert (tmp_path / "figures" / "fig-5-3.png").exists()
