"""The rule inspector (`dlcs rules`, `dlcs.rules`, `Experiment.inspect_rules`): every slot's
population of a finished default run grouped by visited message, the default / exception pairs,
XCS slots, non-LCS slots refused clearly."""

from pathlib import Path

import polars as pl
import pytest

import dlcs
from dlcs.cli import main
from dlcs.rules import SLOTS, NotAClassifierSystem, NotCompactable, default_exception_pairs, listing


@pytest.fixture(scope="module")
def runs() -> dict[int, dlcs.Experiment]:
    # The strength preset (the default is XCS, whose accurate coordinators hold complete maps,
    # not default hierarchies), whole schedule: 30,000 iterations, ~0.2 s a run.
    out = {}
    for seed in (1000, 1010, 1017):
        exp = dlcs.Experiment(dlcs.ExperimentConfig.preset("strength"), seed=seed)
        exp.run(progress=False)
        out[seed] = exp
    return out


def test_subset_pairs_follow_the_definition() -> None:
    conds = ["#1", "11", "1#", "11", "##"]
    acts = ["0", "1", "1", "0", "0"]
    pairs = set(default_exception_pairs(conds, acts))
    # 11:1 is an exception to #1:0 and ##:0 (strict subsets, other action); 11:0 is an
    # exception to 1#:1; 1#:1 to ##:0. Same action (11:0 under #1:0) or equal conditions
    # (11:1 / 11:0) are no pairs.
    assert pairs == {(0, 1), (4, 1), (2, 3), (4, 2)}


def test_every_lcs_of_the_default_xcs_run_is_listed() -> None:
    exp = dlcs.Experiment(dlcs.ExperimentConfig(), seed=1000)
    exp.run(progress=False)
    for lcs in SLOTS:
        found = exp.inspect_rules(lcs)
        assert found.algorithm == "xcs" and found.rules.height > 0, lcs
        assert {"prediction", "error", "fitness", "numerosity"} <= set(found.rules.columns), lcs
        assert f"{lcs}: " in found.format()


def test_every_lcs_of_a_strength_based_run_is_listed(runs: dict[int, dlcs.Experiment]) -> None:
    exp = runs[1000]
    for lcs in SLOTS:
        found = exp.inspect_rules(lcs)
        assert found.algorithm == "strength"
        raw = exp.rules(lcs)
        assert found.rules.height == raw.height > 0
        # Every classifier appears: under the visited messages it matches, or under none.
        assert set(found.by_message["index"].to_list()) == set(range(raw.height))
        visited = found.by_message.filter(pl.col("message_bits").is_not_null())
        assert visited.height > 0
        # Every row's rule matches its message.
        for m, r in zip(visited["message_bits"].to_list(), visited["rule"].to_list()):
            assert all(c in ("#", b) for c, b in zip(r.split(":")[0], m)), (lcs, m, r)
        # Shares of one message's frozen auctions add up to 1 (someone always bids there).
        sums = visited.group_by("message_bits").agg(pl.col("share").sum())["share"]
        assert ((sums - 1.0).abs() < 1e-9).all(), lcs
        # Visits per message are the phase-C ceiling counts.
        ceil = exp.ceilings().filter((pl.col("phase") == "C") & (pl.col("slot") == lcs))
        per_msg = visited.select("message_bits", "visits").unique()
        assert per_msg["visits"].sum() == ceil["visits"][0]
        text = found.format()
        assert f"{lcs}: strength-based" in text and "strength" in text


def test_coordinators_default_exception_pairs_are_marked(runs: dict[int, dlcs.Experiment]) -> None:
    # Seed 1010's C1 (default #0:0) and seed 1017's C2 (default #0:0) learned a default
    # hierarchy: a general rule and a more specific one with the other action, each winning
    # somewhere (DECISIONS V1 lists the seeds that have one).
    for seed, lcs in ((1010, "c1"), (1017, "c2")):
        found = runs[seed].inspect_rules(lcs)
        assert found.pairs.height >= 1, (seed, lcs)
        by_index = {r["index"]: r for r in found.rules.iter_rows(named=True)}
        winners = {}
        visited = found.by_message.filter(pl.col("message_bits").is_not_null())
        for m in visited["message_bits"].unique().to_list():
            rows = visited.filter(pl.col("message_bits") == m).sort("share", descending=True)
            winners[m] = rows["index"][0]
        for p in found.pairs.iter_rows(named=True):
            g, e = by_index[p["default"]], by_index[p["exception"]]
            assert g["action"] != e["action"] and g["specificity"] < e["specificity"]
            assert f"exception to {p['default']}" in e["role"] and f"default for {p['exception']}" in g["role"]
            won = {i for i in winners.values()}
            assert p["default"] in won and p["exception"] in won
        assert "default / exception pairs" in found.format()


def test_xcs_slot_lists_prediction_error_fitness_numerosity() -> None:
    cfg = dlcs.ExperimentConfig.from_dict({
        "schedule": {"phase_length": 300},
        "lcs": {"c1": {"population": 200, "algorithm": {"kind": "xcs"}}},
    })
    exp = dlcs.Experiment(cfg, seed=3)
    exp.run(progress=False)
    found = exp.inspect_rules("c1")
    assert found.algorithm == "xcs"
    for col in ("prediction", "error", "fitness", "numerosity"):
        assert col in found.rules.columns and col in found.by_message.columns
    assert "XCS" in found.format() and "fitness" in found.format()


def test_a_slot_without_a_classifier_system_is_refused_clearly() -> None:
    cfg = dlcs.ExperimentConfig.from_dict({"schedule": {"phase_length": 200},
                                           "learners": {"l2": {"kind": "table"}}})
    exp = dlcs.Experiment(cfg, seed=1)
    exp.run(progress=False)
    with pytest.raises(NotAClassifierSystem, match="slot l2 is not a classifier system.*table"):
        listing(exp, "l2")
    with pytest.raises(dlcs.ConfigError, match="lcs 'l7'"):
        listing(exp, "l7")


def test_cli_rules_reads_the_final_state_dlcs_run_saves(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["run", "--preset", "strength", "--runs", "1", "--phase-length", "300", "--jobs", "1",
                 "--quiet", "--no-baseline", "--out", str(out)]) == 0
    assert (out / "final" / "seed-1000.dlcs").stat().st_size > 0
    capsys.readouterr()
    assert main(["rules", str(out), "--lcs", "all"]) == 0
    text = capsys.readouterr().out
    for lcs in SLOTS:
        assert f"{lcs}: strength-based" in text
        for suffix in (".parquet", "-population.parquet", "-pairs.parquet", ".png"):
            assert (out / "rules" / f"rules-{lcs}{suffix}").stat().st_size > 0
    table = pl.read_parquet(out / "rules" / "rules-c1.parquet")
    assert {"message_bits", "visits", "rule", "strength", "bid", "effective_bid", "share", "wins",
            "specificity", "correct", "role"} <= set(table.columns)
    # Same listing from the Python side.
    same = dlcs.rules(out, "c1")
    assert same.by_message.equals(table)
    assert main(["rules", str(tmp_path / "nothing")]) == 2
    assert "no such run folder" in capsys.readouterr().err


def _ga_l1_run(seed: int) -> dlcs.Experiment:
    # The `xcs` preset (one world, where phase C runs every slot) with the GA on in L1 (its rules
    # generalise), short phases.
    cfg = dlcs.ExperimentConfig.from_dict({
        "preset": "xcs",
        "schedule": {"phase_length": 600},
        "lcs": {"l1": {"algorithm": {"kind": "xcs", "do_ga": True, "mu_action": 0.0}}},
    })
    exp = dlcs.Experiment(cfg, seed=seed)
    exp.run(progress=False)
    return exp


def test_compacted_listing_answers_every_message_as_the_whole_population() -> None:
    exp = _ga_l1_run(1000)
    whole = exp.inspect_rules("l1")
    small = exp.inspect_rules("l1", compact=True)
    c = small.compaction
    assert c is not None and whole.compaction is None
    assert c["agreement"] == 1.0
    assert c["before"] == whole.rules.height and c["after"] == small.rules.height
    assert 1 <= 4 * c["after"] <= c["before"]
    # The kept rules are rows of the whole population (same index, same rule and parameters).
    cols = ["index", "rule", "prediction", "error", "fitness", "numerosity"]
    assert small.rules.select(cols).join(whole.rules.select(cols), on=cols, how="anti").height == 0
    # On every visited message both frozen auctions give all their share to the same action.
    def best(listing: "dlcs.rules.RuleListing") -> dict[str, set[str]]:
        bm = listing.by_message.filter(pl.col("message_bits").is_not_null() & (pl.col("share") > 0))
        out: dict[str, set[str]] = {}
        for m, a in zip(bm["message_bits"].to_list(), bm["action"].to_list()):
            out.setdefault(m, set()).add(a)
        return out
    whole_best, small_best = best(whole), best(small)
    assert small_best.keys() == whole_best.keys()
    for m, actions in small_best.items():
        # The compacted set answers greedily with the lowest of tied actions (G5); the whole
        # population's best actions include it.
        assert len(actions) == 1 and actions <= whole_best[m], m
    text = small.format()
    assert f"compacted (docs/DECISIONS.md G5): {c['before']} -> {c['after']} rules" in text
    assert "agreement 1.0000" in text
    # Compact every XCS slot at once; the copy's frozen test runs the compacted rules.
    copy, found = exp.compacted(list(SLOTS))
    assert [f["slot"] for f in found] == list(SLOTS)
    assert all(f["agreement"] == 1.0 and f["after"] <= f["before"] for f in found)
    assert copy.rules("l1").height == c["after"] and exp.rules("l1").height == c["before"]


def test_compact_refuses_strength_and_table_slots_by_name() -> None:
    cfg = dlcs.ExperimentConfig.from_dict({"preset": "strength", "schedule": {"phase_length": 200},
                                           "learners": {"l2": {"kind": "table"}}})
    exp = dlcs.Experiment(cfg, seed=1)
    exp.run(progress=False)
    with pytest.raises(NotCompactable, match="lcs.l1.algorithm.*strength-based"):
        exp.inspect_rules("l1", compact=True)
    with pytest.raises(NotAClassifierSystem, match="slot l2 is not a classifier system.*table"):
        dlcs.rules(exp, "l2", compact=True)
    with pytest.raises(dlcs.ConfigError, match="lcs.l1.algorithm"):
        exp.compacted("l1")


def test_cli_rules_compact(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    # `--preset xcs`: under the default's `path` sensors a 300-iteration phase C may never hand
    # the robot to L2 (it is rarely blocked), and a slot C never ran has nothing to compact.
    assert main(["run", "--preset", "xcs", "--runs", "1", "--phase-length", "300", "--jobs", "1", "--quiet",
                 "--no-baseline", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["rules", str(out), "--lcs", "all", "--compact"]) == 0
    text = capsys.readouterr().out
    for lcs in SLOTS:
        assert f"{lcs}: XCS" in text
        assert (out / "rules" / f"rules-{lcs}-compact-population.parquet").stat().st_size > 0
    assert text.count("compacted (docs/DECISIONS.md G5): ") == len(SLOTS)
    assert text.count("agreement 1.0000") == len(SLOTS)
    # A strength-based run: every slot refused by name, nothing listed.
    strength = tmp_path / "strength"
    assert main(["run", "--preset", "strength", "--runs", "1", "--phase-length", "100", "--jobs", "1", "--quiet",
                 "--no-baseline", "--out", str(strength)]) == 0
    capsys.readouterr()
    assert main(["rules", str(strength), "--lcs", "l3", "--compact"]) == 2
    assert "lcs.l3.algorithm' = strength: slot l3 is a strength-based" in capsys.readouterr().out


def _thesis_run(l1: dict[str, object]) -> dlcs.Experiment:
    cfg = dlcs.ExperimentConfig.from_dict({"preset": "thesis", "schedule": {"phase_length": 400},
                                           "lcs": {"l1": {"algorithm": l1}}})
    exp = dlcs.Experiment(cfg, seed=5)
    exp.run(progress=False)
    return exp


def test_a_zcs_slot_lists_its_rules_as_the_strength_based_system() -> None:
    # The ZCS stub delegates to the strength-based system (DECISIONS R8): its listing is a
    # strength-based one, row for row the same as the same run with `strength` in that slot.
    zcs, strength = _thesis_run({"kind": "zcs"}), _thesis_run({"kind": "strength"})
    assert zcs._exp.learner_kind("l1") == "zcs"
    found, same = zcs.inspect_rules("l1"), strength.inspect_rules("l1")
    assert found.algorithm == "strength" and found.rules.height > 0
    assert found.rules.equals(same.rules)
    assert found.by_message.equals(same.by_message) and found.by_message.height > 0
    assert found.pairs.equals(same.pairs)
    assert "l1: strength-based" in found.format() and found.format() == same.format()
    with pytest.raises(NotCompactable, match="lcs.l1.algorithm.*zcs: slot l1 is a strength-based"):
        zcs.inspect_rules("l1", compact=True)


def test_cli_rules_lists_a_zcs_slot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "zcs.toml").write_text('preset = "thesis"\n[lcs.l1.algorithm]\nkind = "zcs"\n')
    out = tmp_path / "run"
    assert main(["run", "--config", str(tmp_path / "zcs.toml"), "--runs", "1", "--phase-length", "300",
                 "--jobs", "1", "--quiet", "--no-baseline", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["rules", str(out), "--lcs", "l1"]) == 0
    assert "l1: strength-based" in capsys.readouterr().out
    table = pl.read_parquet(out / "rules" / "rules-l1.parquet")
    assert {"strength", "bid", "effective_bid", "share"} <= set(table.columns) and table.height > 0
