"""The report: a reduced version of every experiment runs and every table and figure is in it."""

from __future__ import annotations

import re
import time
from pathlib import Path

import polars as pl
import pytest

import dlcs.config
from dlcs import ConfigError, ExperimentConfig
from dlcs.cli import main
from dlcs.experiments import EXPERIMENTS, item_slug
from dlcs.figures import ga_intervals
from dlcs.report import build_report, enhancement_pairs, format_text, run_experiment
from dlcs.report_tables import LEARNING_PHASE
from dlcs.study import Study
from dlcs.runners import run_one
from test_experiments import standin_registry


def reduced_base() -> ExperimentConfig:
    """Short trajectories keep the 45 trajectory figures of the reduced report cheap to draw."""
    base = ExperimentConfig.preset("thesis")  # the base `dlcs report` uses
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
            assert f"data-file='figures/{slug}.png'" in html  # inline (a data URI), saved beside it too
            if f.kind == "trajectory":  # its animated replay inline under the caption, saved beside it too
                assert (out / "figures" / f"{slug}.replay.html").stat().st_size > 5_000
                assert f"data-file='figures/{slug}.replay.html'><summary>animated replay</summary><iframe" in html
    # 15 concrete configs x 3 seeds + the trajectory / scenario seeds (101..105)
    assert study.executed >= 45


def test_report_is_one_file_naming_its_preset(report: tuple[Path, Study]) -> None:
    out, _ = report
    html = (out / "report.html").read_text(encoding="utf-8")
    assert "base config: the <code>thesis</code> preset" in html
    # Every image and every replay is inline: the report links no file at all.
    assert re.findall(r"<img src='([^']{0,22})", html) and all(
        s.startswith("data:image/png;base64,") for s in re.findall(r"<img src='([^']{0,22})", html))
    assert all(h.startswith("#") for h in re.findall(r"href='([^']+)'", html))
    frames = re.findall(r"<iframe loading='lazy' title='[^']*' srcdoc='([^']*)'", html)
    assert frames and all("&lt;canvas" in f or "&lt;svg" in f for f in frames), "a replay is inlined whole"
    assert not re.findall(r"(?:src|href)=['\"](?!data:|#)[^'\"]+\.(?:png|html|js)['\"]", html)


def test_report_only_runs_what_the_chosen_experiments_read(tmp_path: Path) -> None:
    from dlcs.study import experiment_requests

    study = Study(tmp_path, base=reduced_base(), runs=2, phase_length=100, jobs=2, progress=False,
                  configs=standin_registry())
    with study:
        build_report(study, names=["E5.1"], preset="thesis")
    wanted = {(study.config(c)[0], s) for c, s, _ in experiment_requests(EXPERIMENTS["E5.1"], study)}
    assert study.executed == len(wanted)
    html = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "only E5.1" in html and item_slug("E5.2") not in re.findall(r"id='([^']+)'", html)


def test_report_summary_names_every_enhancement(report: tuple[Path, Study]) -> None:
    out, _ = report
    html = (out / "report.html").read_text(encoding="utf-8")
    summary = html.split("<h2 id='summary'>", 1)[1].split("<h2", 1)[0]
    for before, after, _what in enhancement_pairs():
        assert f"{after}" in summary and "→" in summary
    assert "Helped" in summary and "Hurt" in summary and "No significant effect" in summary
    assert "p (Welch)" in summary and "p (Holm)" in summary and "Cohen&#39;s d" in summary
    assert "a random controller in the same worlds (RANDOM" in summary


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


def test_cli_experiment_writes_tables_and_figures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["experiment", "E5.1", "--runs", "2", "--phase-length", "150", "--out", str(tmp_path), "--jobs", "1",
            "--quiet"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "Table 5.1" in out and "P_escape (A3)" in out and "4 runs computed" in out
    for f in ("figures/fig-5-3.png", "figures/fig-5-4.png", "tables/table-5-1.csv", "tables/table-5-1.parquet"):
        assert (tmp_path / f).stat().st_size > 0
    assert main(args) == 0
    assert "0 runs computed" in capsys.readouterr().out


def test_ga_intervals_count_from_the_phase_start() -> None:
    rec = pl.DataFrame({"lcs": ["l1"] * 4 + ["l2"], "t": [100, 101, 250, 300, 7],
                        "ga_called": [True, False, True, False, True]})
    assert ga_intervals(rec, "l1").tolist() == [100.0, 150.0]
    assert ga_intervals(rec, "l2").tolist() == [7.0]
    assert ga_intervals(rec, "c1").size == 0


def test_steady_state_record_agrees_with_the_run(tmp_path: Path) -> None:
    try:
        cfg = Study(tmp_path, runs=1, phase_length=300, jobs=1, progress=False).config("SS")[1]
    except ConfigError as e:
        pytest.skip(f"the core lacks an enhancement of SS: {e}")
    traced = run_one(cfg.to_json(), 1001, trace=True)
    rec = traced.steady_state
    assert rec is not None
    events = run_one(cfg.to_json(), 1001).events
    assert traced.events.equals(events) and traced.summary.equals(run_one(cfg.to_json(), 1001).summary)
    trigger = cfg.lcs.l1.ga.trigger
    assert isinstance(trigger, dlcs.config.GaTriggerSteadyState)
    for lcs, phase in LEARNING_PHASE.items():
        mine = rec.filter(pl.col("lcs") == lcs)
        assert mine.height == 300 and mine["t"].to_list() == list(range(1, 301))
        assert set(mine["phase"]) == {phase}
        # stepping one iteration at a time gives the same run as running it through
        assert mine["ga_called"].sum() == events.filter(pl.col("phase") == phase)[f"ga_calls_{lcs}"][0]
        steady = mine.filter(pl.col("steady"))
        assert (steady["delta_s"] < trigger.eps_strength).all()
        assert (steady["delta_b"] < trigger.eps_bid).all()
        assert mine["delta_s"].is_not_nan().sum() > 0
    # the B14 trigger forces a call at T_max at the latest
    assert ga_intervals(rec, "l1").max() <= trigger.t_max


def test_report_on_dask_gives_the_same_data_as_the_local_backend(tmp_path: Path) -> None:
    pytest.importorskip("distributed")
    args = ["report", "--runs", "2", "--phase-length", "150", "--only", "E5.1,EB", "--jobs", "2", "--quiet"]
    assert main([*args, "--out", str(tmp_path / "local")]) == 0
    assert main([*args, "--out", str(tmp_path / "dask"), "--backend", "dask"]) == 0  # LocalCluster, 127.0.0.1
    tables = sorted(p.name for p in (tmp_path / "local" / "tables").glob("*.parquet"))
    assert "table-5-1.parquet" in tables and "table-b-1.parquet" in tables
    assert tables == sorted(p.name for p in (tmp_path / "dask" / "tables").glob("*.parquet"))
    for name in tables:
        local = pl.read_parquet(tmp_path / "local" / "tables" / name)
        dask = pl.read_parquet(tmp_path / "dask" / "tables" / name)
        assert local.equals(dask), name
    runs = sorted(p.relative_to(tmp_path / "local") for p in (tmp_path / "local" / "runs").rglob("*.parquet"))
    assert len(runs) >= 4 * 5  # S0, T1, RANDOM, TR, SS x 2 seeds (+ the Appendix B runs)
    for rel in runs:
        assert pl.read_parquet(tmp_path / "local" / rel).equals(pl.read_parquet(tmp_path / "dask" / rel)), rel
    html = (tmp_path / "dask" / "report.html").read_text(encoding="utf-8")
    assert "dask backend" in html and "fig-b-1" in html
