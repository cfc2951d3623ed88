"""Checkpoints from Python: exact resume in a fresh process, pickling, bad files, killed saves."""

import os
import pickle
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import dlcs
from dlcs import Experiment

ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(
    p for p in [str(Path(dlcs.__file__).parent.parent), os.environ.get("PYTHONPATH", "")] if p))


def cfg() -> dlcs.ExperimentConfig:
    c = dlcs.ExperimentConfig()
    c.schedule.phase_length = 300
    c.recording.curve_stride = 25
    return c


def all_strategies() -> dlcs.ExperimentConfig:
    """Every enhancement on in every LCS, so that all their state goes through the checkpoint: the
    thesis's strength-based slots, which read them (an XCS slot refuses them, DECISIONS R3)."""
    c = dlcs.ExperimentConfig.preset("thesis")
    c.schedule.phase_length = 300
    c.recording.curve_stride = 25
    for name in ("l1", "l2", "l3", "c1", "c2"):
        lcs = getattr(c.lcs, name)
        lcs.tax.rule = {"kind": "enhanced"}
        lcs.payment.rule = {"kind": "gated"}
        lcs.ga.trigger = {"kind": "steady_state"}
        lcs.covering = {"kind": "random"}
        lcs.oscillation = {"kind": "mutespec"}
        lcs.auction.rule = {"kind": "variance_sensitive"}
    c.reward = {"kind": "enhanced"}
    return dlcs.ExperimentConfig.from_dict(c.to_dict())


@pytest.mark.parametrize("make", [cfg, all_strategies], ids=["defaults", "every-strategy"])
def test_save_load_in_a_fresh_process_resumes_bit_identically(tmp_path: Path, make: object) -> None:
    config = make()  # type: ignore[operator]
    whole = Experiment(config, seed=42)
    whole.run(progress=False)
    half = Experiment(config, seed=42)
    n = half.total_iterations // 2 + 17  # inside a phase
    half.run(n, progress=False)
    path = half.save(tmp_path / "half.dlcs")
    script = textwrap.dedent(f"""
        from dlcs import Experiment
        e = Experiment.load({str(path)!r})
        assert e.iterations == {n}
        e.run(progress=False)
        e.curves().write_parquet({str(tmp_path / "c.parquet")!r})
        e.summary().write_parquet({str(tmp_path / "s.parquet")!r})
        e.trajectory().write_parquet({str(tmp_path / "t.parquet")!r})
    """)
    subprocess.run([sys.executable, "-c", script], check=True, env=ENV)
    import polars as pl

    assert pl.read_parquet(tmp_path / "c.parquet").equals(whole.curves())
    assert pl.read_parquet(tmp_path / "s.parquet").equals(whole.summary())
    assert pl.read_parquet(tmp_path / "t.parquet").equals(whole.trajectory())


def test_pickle_goes_through_the_checkpoint_state() -> None:
    e = Experiment(cfg(), seed=3)
    e.run(700, progress=False)
    f = pickle.loads(pickle.dumps(e))
    assert f.iterations == 700 and f.config == e.config
    e.run(progress=False)
    f.run(progress=False)
    assert e.curves().equals(f.curves())


def test_rotation_keeps_the_newest(tmp_path: Path) -> None:
    e = Experiment(cfg(), seed=1)
    for _ in range(5):
        e.run(100, progress=False)
        e.save_rotating(tmp_path / "ck", keep=2)
    names = sorted(p.name for p in (tmp_path / "ck").iterdir())
    assert names == ["ckpt-000000000400.dlcs", "ckpt-000000000500.dlcs"]
    r = Experiment.resume(tmp_path / "ck")
    assert r is not None and r.iterations == 500
    (tmp_path / "empty").mkdir()
    assert Experiment.resume(tmp_path / "empty") is None
    # A folder that is not there is named, not taken for "no checkpoint yet" (DECISIONS F4).
    with pytest.raises(FileNotFoundError, match="missing"):
        Experiment.resume(tmp_path / "missing")


@pytest.mark.parametrize("damage", ["truncate", "flip", "magic", "version"])
def test_bad_files_raise_a_clear_error_and_stay_untouched(tmp_path: Path, damage: str) -> None:
    e = Experiment(cfg(), seed=1)
    e.run(200, progress=False)
    path = e.save(tmp_path / "x.dlcs")
    data = bytearray(path.read_bytes())
    if damage == "truncate":
        data = data[: len(data) // 2]
    elif damage == "flip":
        data[-10] ^= 0xFF
    elif damage == "magic":
        data[:4] = b"NOPE"
    else:
        data[4] = 0xFF  # format version (u16 little-endian after the magic)
        data[5] = 0x7F
    path.write_bytes(bytes(data))
    before = path.read_bytes()
    with pytest.raises(dlcs.CheckpointError) as err:
        Experiment.load(path)
    assert str(path) in str(err.value)
    assert path.read_bytes() == before


def test_a_save_killed_midway_leaves_the_previous_checkpoint_intact(tmp_path: Path) -> None:
    path = tmp_path / "live.dlcs"
    script = textwrap.dedent(f"""
        import dlcs
        from dlcs import Experiment
        c = dlcs.ExperimentConfig()
        c.schedule.phase_length = 100000
        c.lcs.l1.population = 20000          # a big state, so that saves take a while
        e = Experiment(c, seed=9)
        e.save({str(path)!r})
        print("saved", flush=True)
        while True:
            e.run(50, progress=False)
            e.save({str(path)!r})
    """)
    for attempt in range(3):
        proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, env=ENV)
        assert proc.stdout is not None and proc.stdout.readline().strip() == "saved"
        time.sleep(0.3 + 0.17 * attempt)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        loaded = Experiment.load(path)  # whatever moment the kill hit, the file is a whole checkpoint
        assert loaded.config.lcs.l1.population == 20000
