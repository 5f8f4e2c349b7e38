"""A table write killed with kill -9 leaves its temporary file; the next write of the same output
removes it (its name carries host and pid: the process is gone), never a running writer's file. And
an error during a batch leaves stderr to the one-line error (the progress bar is not printed)."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from invpose import _files
from invpose.cli import main
from invpose.errors import InputError
from invpose.retrieval import batch
from invpose.retrieval.batch import BatchOptions, read_table, run_batch

KILLED_WRITER = """
import sys, time
from invpose._files import atomic_write
def write(tmp):
    open(tmp, "w").write("file,ok\\npartial")
    print("writing", flush=True)
    time.sleep(120)
atomic_write(sys.argv[1], write)
"""


@pytest.fixture
def inputs(tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    for k in range(3):
        np.save(folder / f"b{k}.npy", np.random.default_rng(k).random((6, 7, 8)))
    return folder


def _temps(folder, name):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(f".{name}.tmp-"))


@pytest.mark.parametrize("name", ["T.csv", "T.parquet"])
def test_a_rerun_removes_what_a_killed_write_left(inputs, tmp_path, name):
    if name.endswith(".parquet"):
        pytest.importorskip("pyarrow")
    out = tmp_path / name
    proc = subprocess.Popen([sys.executable, "-c", KILLED_WRITER, str(out)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "writing"
    proc.kill()  # SIGKILL: no finally, no cleanup
    proc.wait(timeout=30)
    proc.stdout.close()
    left = _temps(tmp_path, name)
    assert len(left) == 1 and f"-{proc.pid}-" in left[0] and not out.exists()
    s = run_batch(inputs, out, BatchOptions(invariants=3), progress=False)
    assert s.processed == 3 and len(read_table(out)) == 3
    assert _temps(tmp_path, name) == []


def test_files_of_running_writers_and_other_hosts_are_kept(tmp_path):
    out = tmp_path / "T.csv"
    host = _files._host()
    mine_now = tmp_path / f".T.csv.tmp-{host}-{os.getpid()}-abc.csv"
    mine_old = tmp_path / f".T.csv.tmp-{host}-{os.getpid()}-old.csv"
    parent = tmp_path / f".T.csv.tmp-{host}-{os.getppid()}-par.csv"
    other_host = tmp_path / f".T.csv.tmp-not{host}x-1-xyz.csv"
    other_output = tmp_path / f".U.csv.tmp-{host}-999999999-xyz.csv"
    user_file = tmp_path / ".T.csv.notes"
    for p in (mine_now, mine_old, parent, other_host, other_output, user_file):
        p.write_text("x")
    old = _files._STARTED - 3600
    os.utime(mine_old, (old, old))
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    gone = tmp_path / f".T.csv.tmp-{host}-{int(dead.stdout)}-gone.csv"
    gone.write_text("x")
    removed = _files.remove_stale_temps(out)
    assert sorted(p.name for p in removed) == sorted([mine_old.name, gone.name])
    for p in (mine_now, parent, other_host, other_output, user_file):
        assert p.exists(), p.name
    assert socket.gethostname()  # the host part is the machine's name, sanitized


def test_an_error_during_a_batch_leaves_one_line_on_stderr(inputs, tmp_path, monkeypatch, capfd):
    calls = []

    def failing_write(rows, path, cols, meta=None):
        calls.append(len(rows))
        raise InputError(f"{path}: cannot write (disk full)")

    monkeypatch.setattr(batch, "write_table", failing_write)
    capfd.readouterr()
    code = main(["batch", str(inputs), "--out", str(tmp_path / "T.csv"), "--invariants", "3"])
    out, err = capfd.readouterr()
    assert calls and code == 2 and err.count("\n") == 1 and "disk full" in err, err
    monkeypatch.undo()
    started = time.time()
    assert main(["batch", str(inputs), "--out", str(tmp_path / "T.csv"), "--invariants", "3"]) == 0
    assert "batch" in capfd.readouterr().err and time.time() - started < 60  # the bar is printed on success
