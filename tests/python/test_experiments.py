"""The experiment registry, its run cache, the selection rules and the B21 statistics."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl
import pytest

from dlcs import ConfigError, ExperimentConfig
from dlcs.analysis import (
    BASIC,
    GLOBAL,
    compare,
    iterations_to_criterion,
    regression,
    select_best,
)
from dlcs.configurations import CONCRETE, CONFIGS, LCS_NAMES, Config, Selection, Stage, per_lcs, set_field
from dlcs.experiments import EXPERIMENTS, item_slug
from dlcs.study import Study


def standin_registry() -> dict[str, Config]:
    """The registry's names and structure with every enhancement replaced by a knob the core has
    whatever stage engineer `enh` is at, so that the machinery (chain, selections, cache,
    report) is tested independently of the Rust enhancements."""
    edits: dict[str, tuple[Any, ...]] = {
        "T1": (per_lcs("tax.bid_tax", 0.02),),
        "R1": (set_field("reward.kind", "enhanced"),),
        "TR": (per_lcs("tax.bid_tax", 0.02), set_field("reward.kind", "enhanced")),
        "SS": (per_lcs("ga.trigger", {"kind": "period", "period": 50}),),
        "CA": (per_lcs("p_general", 0.3),),
        "CB": (per_lcs("p_general", 0.4),),
        "CC": (per_lcs("p_general", 0.1),),
        "CD": (per_lcs("p_general", 0.5),),
        "OS": (per_lcs("ga.p_mut", 0.05),),
        "DA": (per_lcs("auction.bid2", 0.1),),
        "DB": (per_lcs("auction.bid2", 0.2),),
        "DC": (per_lcs("auction.ebid2", 0.1),),
        "DD": (per_lcs("auction.cbid", 0.12),),
        "DE": (per_lcs("auction.bid_sigma", 0.05),),
    }
    out: dict[str, Config] = {}
    for name, c in CONFIGS.items():
        if isinstance(c, Stage) and name in edits:
            c = Stage(c.name, c.title, c.parent, edits[name], c.enhancement)
        out[name] = c
    return out


def summary_of(values: dict[str, list[float]]) -> pl.DataFrame:
    """A stacked per-run summary with final P_global (C) and P_basic (A) per seed."""
    rows = []
    for (phase, metric), key in ((("C", "global"), "global"), (("A", "basic"), "basic")):
        for seed, v in enumerate(values[key], start=1000):
            rows.append({"seed": seed, "phase": phase, "metric": metric, "cumulative": v})
    return pl.DataFrame(rows)


# ---------------------------------------------------------------------------------------------
# Statistics
# ---------------------------------------------------------------------------------------------


def test_regression_matches_hand_computed_example() -> None:
    # t = 0, 1000, 2000, 3000; P = .1 .3 .4 .6: Sxx = 5e6, Sxy = 800 -> b = 1.6e-4 per iteration,
    # a = .35 - 1.6e-4 * 1500 = .11; residuals -.01 .03 -.03 .01 -> SSE = .002, SST = .13,
    # R^2 = 1 - .002/.13; F = R^2 (n-2)/(1-R^2) = 128; p of F(1, 2) = 1 - sqrt(128/130).
    reg = regression([0, 1000, 2000, 3000], [0.1, 0.3, 0.4, 0.6])
    assert reg.a == pytest.approx(0.11)
    assert reg.b == pytest.approx(0.16)  # per 1000 iterations
    assert reg.r2 == pytest.approx(1 - 0.002 / 0.13)
    assert reg.f == pytest.approx(128.0)
    assert reg.p == pytest.approx(1 - math.sqrt(128 / 130))
    assert reg.n == 4
    assert reg.at(3000) == pytest.approx(0.59)


def test_regression_of_a_flat_curve_has_zero_slope_and_no_test() -> None:
    reg = regression([10, 20, 30], [0.5, 0.5, 0.5])
    assert (reg.a, reg.b) == (0.5, 0.0)
    assert math.isnan(reg.p)
    with pytest.raises(ValueError, match="3 points but p has 2"):
        regression([1, 2, 3], [0.1, 0.2])


def test_iterations_to_criterion() -> None:
    t = np.array([10, 20, 30, 40, 50])
    # stays >= .5 from t = 40 on (the dip at 30 resets it)
    assert iterations_to_criterion(t, np.array([0.6, 0.7, 0.4, 0.5, 0.8]), 0.5, 50) == 40
    assert iterations_to_criterion(t, np.array([0.6, 0.7, 0.6, 0.5, 0.8]), 0.5, 50) == 10
    # never: ends below the criterion -> N_phase
    assert iterations_to_criterion(t, np.array([0.6, 0.7, 0.6, 0.5, 0.4]), 0.5, 50) == 50


def test_welch_comparison_by_hand() -> None:
    # x = 1 2 3, y = 4 5 6: diff 3, SDs 1, se = sqrt(2/3), t = 3.674, df = 4,
    # 95% CI = 3 +- t_.975(4) se = 3 +- 2.776445 * 0.816497; Cohen's d = 3 / 1.
    c = compare([1, 2, 3], [4, 5, 6])
    se = math.sqrt(2 / 3)
    assert c.diff == pytest.approx(3.0)
    assert c.t == pytest.approx(3 / se)
    assert c.df == pytest.approx(4.0)
    assert c.ci_low == pytest.approx(3 - 2.776445 * se, rel=1e-5)
    assert c.ci_high == pytest.approx(3 + 2.776445 * se, rel=1e-5)
    assert c.d == pytest.approx(3.0)
    assert c.p < 0.05 and c.verdict() == "helped"
    assert compare([4, 5, 6], [1, 2, 3]).verdict() == "hurt"
    assert compare([1, 2, 3], [1.5, 2.5, 2.0]).verdict() == "no significant effect"


def test_selection_rule_highest_global_then_basic() -> None:
    summaries = {
        "CA": summary_of({"global": [0.10, 0.20], "basic": [0.9, 0.9]}),
        "CB": summary_of({"global": [0.30, 0.20], "basic": [0.1, 0.1]}),
        "CC": summary_of({"global": [0.05, 0.05], "basic": [1.0, 1.0]}),
    }
    assert select_best(summaries) == "CB"
    # a tie on mean P_global (0.25) goes to the higher mean P_basic
    tie = {
        "DA": summary_of({"global": [0.20, 0.30], "basic": [0.40, 0.40]}),
        "DB": summary_of({"global": [0.25, 0.25], "basic": [0.50, 0.30]}),
        "DC": summary_of({"global": [0.30, 0.20], "basic": [0.45, 0.45]}),
    }
    assert select_best(tie) == "DC"
    assert select_best(tie, score=BASIC, tie_break=GLOBAL) == "DC"
    with pytest.raises(ValueError):
        select_best({})


# ---------------------------------------------------------------------------------------------
# The registry
# ---------------------------------------------------------------------------------------------


def test_registry_names_and_numbers() -> None:
    assert list(EXPERIMENTS) == [
        "E5.1", "E5.2", "E5.3", "E5.4", "E5.5", "E5.6", "E5.7", "E6.1", "E6.2", "E6.3", "E6.4",
        "E7.1", "E7.2", "E7.3", "E7.4", "E7.5", "E7.6", "E7.7", "E7.8", "E7.9", "E7.10", "EA", "EB", "EC",
    ]
    ids = [x.id for e in EXPERIMENTS.values() for x in (*e.tables, *e.figures)]
    assert len(ids) == len(set(ids)), "table/figure ids must be unique"
    assert len({item_slug(i) for i in ids}) == len(ids)
    for expected in ("Table 5.1", "Fig 5.18", "Table 6.2", "Fig 7.55", "Table A.16", "Fig B.10", "Fig C.30"):
        assert expected in ids
    for e in EXPERIMENTS.values():
        for c in e.configs():
            assert c in CONFIGS, f"{e.name} needs unknown configuration {c}"
    # Appendix C: 5 scenarios x the 6 chain configurations, in caption order
    ec = EXPERIMENTS["EC"].figures
    assert [(f.configs[0], f.seed) for f in ec[:7]] == [
        ("S0", 101), ("TR", 101), ("SS", 101), ("CV*", 101), ("OS", 101), ("FULL", 101), ("S0", 102)]
    assert len(CONCRETE) == 15 and all(isinstance(CONFIGS[c], Stage) for c in CONCRETE)
    assert isinstance(CONFIGS["CV*"], Selection) and CONFIGS["CV*"].candidates == ("CA", "CB", "CC", "CD")


def test_enhancement_edits_touch_all_five_lcs() -> None:
    # The thesis's enhancements are strategies of the strength-based system: on the default
    # preset's XCS slots they would be read by nothing, and are refused (docs/DECISIONS.md R3).
    cfg = ExperimentConfig.preset("thesis")
    spec = CONFIGS["TR"]
    assert isinstance(spec, Stage)
    for edit in spec.edits:
        edit(cfg)
    for k in LCS_NAMES:
        assert getattr(cfg.lcs, k).tax.rule.kind == "enhanced"
        assert getattr(cfg.lcs, k).payment.rule.kind == "gated"
    assert cfg.reward.kind == "enhanced" and cfg.reward.r_plus == 1.0  # R+ kept
    os_ = CONFIGS["OS"]
    assert isinstance(os_, Stage) and os_.parent == "CV*"
    for edit in os_.edits:
        edit(cfg)
    assert all(getattr(cfg.lcs, k).oscillation.kind == "mutespec" for k in LCS_NAMES)
    cfg.validate()
    xcs = ExperimentConfig()
    for edit in spec.edits:
        edit(xcs)
    with pytest.raises(ConfigError, match="algorithm is xcs"):
        xcs.validate()


def test_stale_schema_is_detected() -> None:
    from dlcs.config import FieldError, LcsConfig, build

    with pytest.raises(FieldError, match="stale"):
        build(LcsConfig, {"population": 5, "not_yet_generated": {"kind": "x"}}, stale_hint=True)


@pytest.mark.parametrize("name", CONCRETE)
def test_registry_configs_build_where_the_core_has_the_kind(name: str, tmp_path: Path) -> None:
    study = Study(tmp_path, runs=1, phase_length=100, jobs=1, progress=False)
    try:
        resolved, cfg = study.config(name)
    except ConfigError as e:
        if "unknown variant" in str(e) or "unknown field" in str(e):
            pytest.skip(f"the core does not have this enhancement yet: {e}")
        raise
    assert resolved == name
    spec = CONFIGS[name]
    assert isinstance(spec, Stage)
    if spec.parent is not None and spec.edits:
        assert cfg.digest() != study.config(spec.parent)[1].digest()


# ---------------------------------------------------------------------------------------------
# Cache and selections
# ---------------------------------------------------------------------------------------------


def test_runs_are_cached_and_reused(tmp_path: Path) -> None:
    reg = standin_registry()
    with Study(tmp_path, runs=2, phase_length=150, jobs=1, progress=False, configs=reg) as study:
        first = study.runs("T1")
        assert study.executed == 2
        folder = first.folder
        assert folder.parent == tmp_path / "runs" and folder.name.startswith("T1-")
        for seed in (1000, 1001):
            for suffix in ("curves.parquet", "summary.parquet", "events.parquet", "trajectory.parquet"):
                f = folder / f"seed-{seed}.{suffix}"
                assert f.exists() and f.stat().st_size > 0
        mtime = (folder / "seed-1000.curves.parquet").stat().st_mtime_ns
    t0 = time.perf_counter()
    with Study(tmp_path, runs=2, phase_length=150, jobs=1, progress=False, configs=reg) as again:
        second = again.runs("T1")
        assert again.executed == 0
    assert time.perf_counter() - t0 < 5
    assert (folder / "seed-1000.curves.parquet").stat().st_mtime_ns == mtime
    assert second.summary.equals(first.summary) and second.curves.equals(first.curves)
    # a changed config (here the phase length) gets a new folder and new runs
    with Study(tmp_path, runs=1, phase_length=160, jobs=1, progress=False, configs=reg) as other:
        assert other.folder("T1") != folder
        other.runs("T1")
        assert other.executed == 1


def test_selections_resolve_by_the_rule_and_share_runs(tmp_path: Path) -> None:
    reg = standin_registry()
    with Study(tmp_path, runs=2, phase_length=150, jobs=2, progress=False, configs=reg) as study:
        chosen = study.resolve("CV*")
        assert study.executed == 8  # CA-CD x 2 seeds, run to decide
        expected = select_best({c: study.runs(c).summary for c in ("CA", "CB", "CC", "CD")})
        assert chosen == expected
        cv = study.runs("CV*")
        assert study.executed == 8  # the selection reuses its candidate's runs
        assert cv.folder == study.folder(chosen) and cv.label == f"CV* (= {chosen})"
        # OS builds on the chosen covering approach
        assert study.config("OS")[1].lcs.l1.p_general == study.config(chosen)[1].lcs.l1.p_general


def test_holm_adjustment_by_hand() -> None:
    from dlcs.analysis import holm

    # sorted 0.01, 0.02, 0.03, 0.5 -> x4, x3, x2, x1 = 0.04, 0.06, 0.06 (running max), 0.5
    assert holm([0.03, 0.01, 0.5, 0.02]) == pytest.approx([0.06, 0.04, 0.5, 0.06])
    out = holm([float("nan"), 0.2, 0.9])
    assert math.isnan(out[0]) and out[1:] == pytest.approx([0.4, 0.9])
    assert holm([0.6, 0.7]) == pytest.approx([1.0, 1.0])
