"""``invpose listing fit`` / ``listing figure``: the CLI contract of ARCHITECTURE.md."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from invpose.cli import main
from invpose.eye import simulate_listing


def _write(path: Path, q: np.ndarray, header: str = "w,x,y,z") -> Path:
    np.savetxt(path, q, delimiter=",", header=header, comments="")
    return path


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "invpose", *args], capture_output=True, text=True, timeout=120)


def test_fit_json_through_a_subprocess(tmp_path):
    sim = simulate_listing(600, [0.97, 0.2, -0.12], 25.0, 0.5, outlier_fraction=0.05, seed=4)
    csv = _write(tmp_path / "fix.csv", sim.quaternions)
    before = csv.read_bytes()
    res = _run("listing", "fit", str(csv), "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert set(out) >= {"primary_position", "plane_normal", "thickness_deg", "degenerate"}
    p = np.array(out["primary_position"])
    assert np.degrees(np.arccos(min(p @ sim.primary_position, 1.0))) < 1.0
    assert out["thickness_deg"] == pytest.approx(0.5, rel=0.15)
    assert out["degenerate"] is False
    assert csv.read_bytes() == before  # never written over


def test_fit_text_and_column_order(tmp_path, capsys):
    sim = simulate_listing(200, [1, 0, 0], 20.0, 0.3, seed=1)
    q = sim.quaternions[:, [1, 0, 3, 2]]  # columns x,w,z,y plus one extra column
    csv = _write(tmp_path / "fix.csv", np.c_[q, np.arange(200)], header="x,w,z,y,time")
    assert main(["listing", "fit", str(csv)]) == 0
    text = capsys.readouterr().out
    assert "primary position" in text and "thickness" in text
    assert main(["listing", "fit", str(csv), "--json"]) == 0
    p = np.array(json.loads(capsys.readouterr().out)["primary_position"])
    assert np.degrees(np.arccos(min(p[0], 1.0))) < 1.0


def test_degenerate_exit_3(tmp_path, capsys):
    sim = simulate_listing(3, [1, 0, 0], 20.0, 0.3, seed=1)
    assert main(["listing", "fit", str(_write(tmp_path / "few.csv", sim.quaternions)), "--json"]) == 3
    out = json.loads(capsys.readouterr().out)
    assert out["degenerate"] is True and out["reason"] and out["primary_position"] == [None, None, None]
    one = np.tile([0.99, 0.0, 0.1, 0.05], (20, 1))  # every fixation at one orientation
    assert main(["listing", "fit", str(_write(tmp_path / "one.csv", one)), "--json"]) == 3
    assert "one gaze" in json.loads(capsys.readouterr().out)["reason"]


@pytest.mark.parametrize(
    "content",
    ["", "a,b,c,d\n1,2,3,4\n", "w,x,y,z\n", "w,x,y,z\n1,0,0,zero\n", "w,x,y,z\n0,0,0,0\n", "w,x,y,z\nnan,0,0,1\n"],
)
def test_bad_files_exit_2(tmp_path, capsys, content):
    f = tmp_path / "bad.csv"
    f.write_text(content)
    assert main(["listing", "fit", str(f), "--json"]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and len(cap.err.strip().splitlines()) == 1


def test_missing_file_exit_2(tmp_path):
    res = _run("listing", "fit", str(tmp_path / "nothere.csv"))
    assert res.returncode == 2 and res.stdout == "" and "Traceback" not in res.stderr


def test_figures(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    assert main(["listing", "figure", "--out", str(tmp_path / "figs"), "--json"]) == 0
    files = [Path(f) for f in json.loads(capsys.readouterr().out)["files"]]
    assert len(files) == 2
    for f in files:
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 10_000
    sim = simulate_listing(200, [1, 0, 0], 20.0, 0.3, seed=1)
    csv = _write(tmp_path / "fix.csv", sim.quaternions)
    assert main(["listing", "fit", str(csv), "--plot", str(tmp_path / "fit.png"), "--json"]) == 0
    assert (tmp_path / "fit.png").stat().st_size > 10_000
    capsys.readouterr()
    assert main(["listing", "fit", str(csv), "--plot", str(csv)]) == 2  # never over the input
