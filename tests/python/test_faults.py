"""Faults (issue 23, docs/DECISIONS.md F1-F5): a killed `dlcs run --jobs 2` leaves no process and
resumes to the uninterrupted run's files byte for byte; an output folder is a transaction; the
corpus of the newer surface's bad inputs ends in named errors only (tally printed, pytest -s)."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest

import dlcs
from dlcs.cli import main
from dlcs.io import check_claim, claim_output, holds_claim, ClaimLost

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "data" / "fault_corpus.json"
ENV = {**os.environ, "PYTHONHASHSEED": "0", "DLCS_NO_BROWSER": "1"}
# The files of a run folder that are not meant to be equal between two runs of one config:
# run.json holds the timing, the lock file the pid of its holder.
NOT_DETERMINISTIC = {"run.json", ".dlcs.lock"}


def _dlcs(*args: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "dlcs", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=ENV)


def _files(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _temporaries(folder: Path) -> list[Path]:
    return [p for p in folder.rglob(".*.tmp")]


def _descendants(pid: int) -> set[int]:
    """Every live process whose parent chain reaches ``pid`` (from /proc)."""
    parents: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            fields = stat[stat.rindex(")") + 2:].split()
            if fields[0] != "Z":
                parents[int(entry.name)] = int(fields[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, pp in parents.items() if pp in frontier} - found
        found |= frontier
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return state[state.rindex(")") + 2] != "Z"


def _in_session(sid: int) -> set[int]:
    """Live processes of the session ``sid`` (a run started with its own session)."""
    out = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and _alive(int(entry.name)):
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat[stat.rindex(")") + 2:].split()[3]) == sid:
                out.add(int(entry.name))
    return out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_killed_jobs_2_run_leaves_no_process_and_resumes_to_the_uninterrupted_files(tmp_path: Path) -> None:
    args = ["--runs", "2", "--jobs", "2", "--phase-length", "1500", "--checkpoint-every", "500",
            "--baselines", "random", "--quiet"]
    full = tmp_path / "full"
    done = _dlcs("run", *args, "--out", str(full), cwd=tmp_path)
    assert done.returncode == 0, done.stderr

    part = tmp_path / "part"
    proc = subprocess.Popen([sys.executable, "-m", "dlcs", "run", *args, "--out", str(part)], cwd=tmp_path,
                            env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    # Mid-training: once a worker has saved its first checkpoint.
    deadline = time.monotonic() + 240
    while not list((part / "checkpoints").glob("seed-*/ckpt-*.dlcs")):
        assert proc.poll() is None and time.monotonic() < deadline, "the run ended before its first checkpoint"
        time.sleep(0.01)
    workers = _descendants(proc.pid)
    assert len(workers) >= 2, workers  # the two spawned workers (and multiprocessing's helpers)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    t0 = time.monotonic()
    while (_in_session(proc.pid) or any(_alive(w) for w in workers)) and time.monotonic() - t0 < 10:
        time.sleep(0.05)
    left = sorted(_in_session(proc.pid) | {w for w in workers if _alive(w)})
    print(f"\nkilled pid {proc.pid} with {len(workers)} descendants; left after "
          f"{time.monotonic() - t0:.2f} s: {left}")
    assert not left, f"processes of the killed run still alive: {left}"
    meta = json.loads((part / "run.json").read_text())
    assert meta["finished"] is False
    assert len(list((part / "final").glob("*.dlcs"))) < 2 if (part / "final").exists() else True

    # What a kill can leave half-written: the next run into the folder removes it.
    (part / ".curves.parquet.k1ll3d.tmp").write_bytes(b"torn")
    resumed = _dlcs("run", "--resume", str(part), "--jobs", "2", "--quiet", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert not _temporaries(part), _temporaries(part)
    a, b = _files(full), _files(part)
    for name in NOT_DETERMINISTIC:
        a.pop(name, None)
        b.pop(name, None)
    assert sorted(a) == sorted(b)
    differ = [n for n in a if a[n] != b[n]]
    assert not differ, f"differ after resume: {differ}"
    assert json.loads((part / "run.json").read_text())["finished"] is True
    print(f"{len(a)} files equal byte for byte (excluded: {', '.join(sorted(NOT_DETERMINISTIC))})")


def test_a_worker_writes_only_while_its_parent_holds_the_folder(tmp_path: Path) -> None:
    out = tmp_path / "out"
    probe = [sys.executable, "-c", "import sys; from dlcs.io import holds_claim; "
             "print(holds_claim(sys.argv[1], int(sys.argv[2])))", str(out), str(os.getpid())]
    with claim_output(out):
        assert holds_claim(out, os.getpid())
        assert subprocess.run(probe, capture_output=True, text=True, env=ENV).stdout.strip() == "True"
        assert not holds_claim(out, os.getpid() + 1)  # held, but by another pid than the claimed one
    assert subprocess.run(probe, capture_output=True, text=True, env=ENV).stdout.strip() == "False"
    with pytest.raises(ClaimLost, match="no longer held"):
        check_claim(out, os.getpid(), out / "final" / "seed-1.dlcs")
    # A run task whose folder is not held writes nothing there.
    from dlcs.runners import Task, run_task

    cfg = dlcs.ExperimentConfig.from_dict({"schedule": {"phase_length": 20}})
    task = Task("run", cfg.to_json(), 1, final_path=str(out / "final" / "seed-1.dlcs"), claim=str(out),
                owner_pid=os.getpid())
    with pytest.raises(ClaimLost):
        run_task(task)
    assert not (out / "final" / "seed-1.dlcs").exists()


def test_a_worker_ends_when_its_parent_is_killed(tmp_path: Path) -> None:
    """die_with_parent: a process whose parent is SIGKILLed ends within a second or two."""
    code = ("import multiprocessing as mp, os, sys, time\n"
            "from dlcs.runners import die_with_parent\n"
            "def child(ppid):\n"
            "    die_with_parent(ppid)\n"
            "    print('ready', flush=True)\n"
            "    time.sleep(600)\n"
            "if __name__ == '__main__':\n"
            "    p = mp.get_context('spawn').Process(target=child, args=(os.getpid(),))\n"
            "    p.start(); print(p.pid, flush=True); time.sleep(600)\n")
    script = tmp_path / "parent.py"
    script.write_text(code)
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True, env=ENV)
    assert proc.stdout is not None
    child = int(proc.stdout.readline())
    assert proc.stdout.readline().strip() == "ready"  # the child has run die_with_parent
    assert _alive(child)
    proc.kill()
    proc.wait()
    t0 = time.monotonic()
    while _alive(child) and time.monotonic() - t0 < 10:
        time.sleep(0.05)
    print(f"\nchild {child} gone {time.monotonic() - t0:.2f} s after its parent's SIGKILL")
    assert not _alive(child)


def test_a_run_into_a_folder_of_another_run_refuses_or_replaces_it_all(tmp_path: Path,
                                                                      capsys: pytest.CaptureFixture[str]) -> None:
    small = ["--phase-length", "40", "--jobs", "1", "--quiet", "--no-baseline"]
    out = tmp_path / "out"
    assert main(["run", *small, "--runs", "2", "--seed", "2000", "--out", str(out)]) == 0
    before = _files(out)
    capsys.readouterr()
    assert main(["run", *small, "--runs", "1", "--seed", "1000", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "earlier run" in err and "run.json" in err and "--overwrite" in err, err
    assert _files(out) == before  # refused: nothing touched
    assert main(["run", *small, "--runs", "1", "--seed", "1000", "--out", str(out), "--overwrite"]) == 0
    assert sorted(p.name for p in (out / "final").iterdir()) == ["seed-1000.dlcs"]
    import polars as pl

    assert pl.read_parquet(out / "summary.parquet")["seed"].unique().to_list() == [1000]
    # A file dlcs does not write is never deleted, not even with --overwrite.
    (out / "notes.txt").write_text("mine")
    assert main(["run", *small, "--out", str(out), "--overwrite"]) == 2
    assert "notes.txt" in capsys.readouterr().err and (out / "notes.txt").read_text() == "mine"


def test_resume_keeps_the_interrupted_runs_references(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["run", "--phase-length", "40", "--runs", "1", "--jobs", "1", "--quiet", "--no-baseline",
                 "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["run", "--resume", str(out), "--jobs", "1", "--quiet"]) == 0
    # The references' table is the first one printed (the held-out test, after it, has a planner
    # oracle column of its own).
    text = capsys.readouterr().out.split("Frozen test phase C", 1)[0]
    assert "oracle" not in text and "random" not in text, text
    assert not list(out.glob("*_summary.parquet"))


def test_performance_parquet_holds_every_column_of_the_printed_table(tmp_path: Path) -> None:
    import polars as pl

    out = tmp_path / "out"
    assert main(["run", "--phase-length", "40", "--runs", "2", "--jobs", "1", "--quiet", "--baselines",
                 "random,oracle", "--out", str(out)]) == 0
    perf = pl.read_parquet(out / "performance.parquet")
    assert perf.columns[0] == "controller"
    assert perf["controller"].unique(maintain_order=True).to_list() == ["dlcs", "random", "oracle"]


def test_ctrl_c_stops_long_trials_within_a_second(tmp_path: Path) -> None:
    code = ("import sys, time, dlcs\n"
            "cs = dlcs.ClassifierSystem(dlcs.LcsConfig.from_dict({'condition_len': 16, 'action_len': 3, "
            "'population': 800, 'algorithm': {'kind': 'xcs'}}), seed=1)\n"
            "print('start', flush=True)\n"
            "try:\n"
            "    cs.run_trials('woods1', 10**8)\n"
            "except KeyboardInterrupt:\n"
            "    print('interrupted', flush=True)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, env=ENV)
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "start"
    time.sleep(2.0)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    elapsed = time.monotonic() - t0
    print(f"\nrun_trials('woods1', 10**8) stopped {elapsed:.2f} s after SIGINT")
    assert "interrupted" in out
    assert elapsed < 3.0  # measured well under 1 s; the margin is for a loaded machine


# --- the corpus ------------------------------------------------------------------------------

# A named error: a ValueError (dlcs.ConfigError), AssertionError, OSError or dlcs.DlcsError whose
# message names what the case expects (and no temporary file).
RUNNER = r"""
import json, sys
import numpy as np
import dlcs
case = json.loads(sys.argv[1])
try:
    exec(case["input"], {"dlcs": dlcs, "np": np})
except BaseException as e:
    print(json.dumps({"type": type(e).__name__, "mro": [c.__name__ for c in type(e).__mro__],
                      "message": str(e)}))
else:
    print(json.dumps({"type": None}))
"""


def _run_case(case: dict[str, Any], folder: Path) -> tuple[str, str]:
    folder.mkdir(parents=True)
    for name, text in case.get("files", {}).items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_text(text)
    if case["surface"] == "python":
        argv = [sys.executable, "-c", RUNNER, json.dumps(case)]
    else:
        argv = [sys.executable, "-m", "dlcs", *case["input"]]
    try:
        p = subprocess.run(argv, cwd=folder, capture_output=True, text=True, timeout=60, env=ENV)
    except subprocess.TimeoutExpired:
        return "hang", "no answer within 60 s"
    if p.returncode < 0 or "memory allocation" in p.stderr or "panicked" in p.stderr:
        return "abort", f"rc {p.returncode}: {p.stderr.strip()[-200:]}"
    if case["surface"] == "cli":
        if p.returncode == 0:
            return "silent", p.stdout.strip()[-200:]
        line = p.stderr.strip()
        named = (p.returncode == 2 and len(line.splitlines()) == 1 and line.startswith("dlcs: error:")
                 and all(n in line for n in case["expect"]))
        return ("named" if named else "unnamed"), line[-300:]
    if p.returncode != 0:
        return "abort", f"rc {p.returncode}: {p.stderr.strip()[-200:]}"
    got = json.loads(p.stdout.strip().splitlines()[-1])
    if got["type"] is None:
        return "silent", "no error"
    bare = got["type"] in ("TypeError", "OverflowError", "AttributeError", "KeyError", "IndexError")
    typed = any(t in got["mro"] for t in ("ValueError", "AssertionError", "OSError", "DlcsError"))
    if ".tmp" in got["message"]:
        return "unnamed", f"names a temporary file: {got['message'][:300]}"
    named = typed and not bare and all(n in got["message"] for n in case["expect"])
    return ("named" if named else "unnamed"), f"{got['type']}: {got['message'][:300]}"


def test_the_fault_corpus_ends_in_named_errors_only(tmp_path: Path) -> None:
    cases = json.loads(CORPUS.read_text())["cases"]
    assert len({c["id"] for c in cases}) == len(cases)
    with ThreadPoolExecutor(max_workers=2) as pool:
        outcomes = list(pool.map(lambda ic: _run_case(ic[1], tmp_path / f"case-{ic[0]}"), enumerate(cases)))
    tally = Counter(kind for kind, _ in outcomes)
    print(f"\nfault corpus, {len(cases)} inputs: " + ", ".join(
        f"{k} {tally.get(k, 0)}" for k in ("named", "unnamed", "silent", "abort", "hang")))
    bad = [f"{c['id']} [{kind}]: {detail}" for c, (kind, detail) in zip(cases, outcomes) if kind != "named"]
    for line in bad:
        print("  " + line)
    assert not bad, "\n".join(bad)
