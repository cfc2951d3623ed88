"""The generic classifier system from Python: messages, rules, errors, the batch runner."""

import pickle

import numpy as np
import polars as pl
import pytest
from hypothesis import given
from hypothesis import strategies as st

import dlcs

MUX6 = dlcs.LcsConfig(condition_len=6, action_len=1, population=100)


def perfect_set() -> list[str]:
    # Goldberg's perfect 6-multiplexer rules (address = the two rightmost bits in SCS), plus defaults.
    return [
        "###000:0", "###100:1", "##0#01:0", "##1#01:1",
        "#0##10:0", "#1##10:1", "0###11:0", "1###11:1",
        "######:0", "######:1",
    ]


def test_message_forms_agree() -> None:
    cfg = dlcs.LcsConfig(condition_len=4, action_len=4, population=20)
    a = dlcs.ClassifierSystem(cfg, seed=5)
    b = dlcs.ClassifierSystem(cfg, seed=5)
    c = dlcs.ClassifierSystem(cfg, seed=5)
    for value in [0b1011, 0, 15, 6]:
        text = format(value, "04b")
        arr = np.array([ch == "1" for ch in text])
        ra, rb, rc = a.step(value), b.step(text), c.step(arr)
        assert ra == rb == rc
        for cs in (a, b, c):
            cs.reinforce(1.0)
            cs.end_cycle()


def test_rules_round_trip_and_table() -> None:
    cfg = dlcs.LcsConfig(condition_len=6, action_len=1, population=10, initial_strength=10.0)
    cs = dlcs.ClassifierSystem.from_rules(perfect_set(), cfg)
    table = cs.rules()
    assert isinstance(table, pl.DataFrame)
    assert table.height == 10
    assert [f"{c}:{a}" for c, a in zip(table["condition"], table["action"])] == perfect_set()
    assert table["specificity"].to_list() == [3] * 8 + [0, 0]
    assert set(table.columns) >= {"strength", "bid", "effective_bid", "wins", "matches", "origin"}


def test_perfect_set_learns_multiplexer_in_batch() -> None:
    cfg = dlcs.LcsConfig(
        condition_len=6, action_len=1, population=10,
        tax={"bid_tax": 0.01, "life_tax": 0.0, "rule": {"kind": "standard"}},
        payment={"bucket_brigade": False, "rule": {"kind": "standard"}},
        ga={"trigger": {"kind": "never"}},
    )
    cs = dlcs.ClassifierSystem.from_rules(perfect_set(), dlcs.LcsConfig.from_dict(dlcs.config.to_dict(cfg)), seed=1)
    messages, actions = dlcs.multiplexer(2, 1000, seed=3)
    correct = cs.run_single_step(messages, actions, reward=1.0, punishment=0.0)
    assert correct.dtype == np.bool_ and correct.shape == (1000,)
    assert correct.mean() >= 0.9
    # The perfect rules gained strength over the two general ones.
    s = cs.rules()["strength"].to_numpy()
    assert s[:8].min() > s[8:].max()


def test_random_population_beats_chance_with_ga() -> None:
    cs = dlcs.ClassifierSystem(MUX6, seed=11)
    m, a = dlcs.multiplexer(2, 20_000, seed=4)
    correct = cs.run_single_step(m, a)
    assert correct[-5000:].mean() > 0.55  # chance is 0.5
    assert cs.counters()["ga_calls"] > 0


def test_same_seed_same_run_and_pickle_resumes() -> None:
    m, a = dlcs.multiplexer(2, 3000, seed=9)
    x = dlcs.ClassifierSystem(MUX6, seed=21)
    y = dlcs.ClassifierSystem(MUX6, seed=21)
    assert (x.run_single_step(m[:1500], a[:1500]) == y.run_single_step(m[:1500], a[:1500])).all()
    z = pickle.loads(pickle.dumps(y))
    rest_y = y.run_single_step(m[1500:], a[1500:])
    rest_z = z.run_single_step(m[1500:], a[1500:])
    assert (rest_y == rest_z).all()
    assert y.rules().equals(z.rules())


def test_frozen_system_does_not_change_strength() -> None:
    cs = dlcs.ClassifierSystem(MUX6, seed=2)
    cs.learning = False
    before = cs.total_strength
    m, a = dlcs.multiplexer(2, 500, seed=1)
    cs.run_single_step(m, a)
    assert cs.total_strength == before
    assert not cs.learning


@pytest.mark.parametrize(
    ("message", "match"),
    [("10110", "expected a string of 6 characters"), ("1011x0", "expected a string of 6"),
     (64, "expected a non-negative int < 2\\*\\*6"), (-1, "expected a non-negative int")],
)
def test_bad_messages_are_value_errors(message: object, match: str) -> None:
    cs = dlcs.ClassifierSystem(MUX6, seed=0)
    with pytest.raises(ValueError, match=match):
        cs.step(message)  # type: ignore[arg-type]


def test_bad_rules_and_configs_name_the_problem() -> None:
    cfg = dlcs.LcsConfig(condition_len=6, action_len=1, population=2)
    with pytest.raises(dlcs.ConfigError, match="rule"):
        dlcs.ClassifierSystem.from_rules(["###00:0", "######:1"], cfg)
    with pytest.raises(ValueError, match="rule"):
        dlcs.ClassifierSystem.from_rules(["###0x0:0", "######:1"], cfg)
    with pytest.raises(ValueError, match="p_mut"):
        dlcs.ClassifierSystem(dlcs.LcsConfig.from_dict({"ga": {"p_mut": 1.5}}))
    with pytest.raises(ValueError, match="condition_len"):
        dlcs.LcsConfig.from_dict({"condition_len": 0})
    with pytest.raises(ValueError, match="unknown field"):
        dlcs.LcsConfig.from_dict({"populaton": 3})


@given(st.integers(min_value=1, max_value=200), st.integers(min_value=0, max_value=2**32))
def test_long_conditions_accept_every_message_form(length: int, seed: int) -> None:
    cfg = dlcs.LcsConfig(condition_len=length, action_len=3, population=8)
    cs = dlcs.ClassifierSystem(cfg, seed=seed % 1000)
    rng = np.random.default_rng(seed)
    bits = rng.integers(0, 2, size=length).astype(bool)
    text = "".join("1" if b else "0" for b in bits)
    x = dlcs.ClassifierSystem(cfg, seed=seed % 1000)
    assert cs.step(bits) == x.step(text)
    assert 0 <= cs.step(text) < 8


def test_zcs_offers_the_strength_based_methods() -> None:
    # The ZCS stub runs the strength-based system (DECISIONS R8): run_ga, total_strength, last
    # and rules behave as strength's, step for step.
    m, a = dlcs.multiplexer(2, 2000, seed=9)
    cfg = dlcs.config.to_dict(MUX6)
    zcs = dlcs.ClassifierSystem(dlcs.LcsConfig.from_dict({**cfg, "algorithm": {"kind": "zcs"}}), seed=21)
    strength = dlcs.ClassifierSystem(dlcs.LcsConfig.from_dict({**cfg, "algorithm": {"kind": "strength"}}), seed=21)
    assert zcs.algorithm == "zcs"
    assert (zcs.run_single_step(m, a) == strength.run_single_step(m, a)).all()
    zcs.run_ga()
    strength.run_ga()
    assert zcs.total_strength == strength.total_strength > 0
    zcs.step(int(m[0]))
    strength.step(int(m[0]))
    assert zcs.last() == strength.last() and "winner" in zcs.last()
    assert zcs.rules().equals(strength.rules()) and "strength" in zcs.rules().columns
