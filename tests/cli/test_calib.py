"""``invpose calibrate`` through the command line (subprocess)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera.selfcalib.simulate import synthetic_pair

K = np.array([[500.0, 0, 256], [0, 500, 256], [0, 0, 1]])


def _run(*args):
    return subprocess.run([sys.executable, "-m", "invpose", "calibrate", *args], capture_output=True, text=True)


def _write(tmp_path, name, pair, pose=True):
    m = tmp_path / f"{name}.csv"
    rows = ["x1,y1,x2,y2"] + [",".join(f"{v:.6f}" for v in (*a, *b)) for a, b in zip(pair.x1, pair.x2)]
    m.write_text("\n".join(rows) + "\n")
    if not pose:
        return str(m)
    p = tmp_path / f"{name}.json"
    p.write_text(json.dumps({"R": pair.R.tolist(), "t": pair.t.tolist()}))
    return f"{m},{p}"


def test_pascal_cli_json(tmp_path, rng):
    R = Rotation.from_euler("xyz", [6, 12, -5], degrees=True).as_matrix()
    pair = synthetic_pair(K, R, np.array([0.5, -0.4, 0.3]), 60, noise=0.2, rng=rng)
    r = _run("--pair", _write(tmp_path, "a", pair), "--method", "pascal", "--image-size", "512", "512", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["method"] == "pascal" and out["degenerate"] is False
    Kout = np.array(out["K"])
    assert abs(Kout[0, 0] - 500) < 25 and np.abs(Kout[:2, 2] - 256).max() < 15
    assert out["residual"] < 0.5


def test_kruppa_cli_three_pairs(tmp_path, rng):
    specs = []
    for i in range(3):
        R = Rotation.from_rotvec(rng.normal(0, 0.25, 3)).as_matrix()
        pair = synthetic_pair(K, R, rng.normal(0, 1, 3), 40, rng=rng)
        specs += ["--pair", _write(tmp_path, f"k{i}", pair, pose=False)]
    r = _run(*specs, "--method", "kruppa", "--image-size", "512", "512", "--json")
    assert r.returncode == 0, r.stderr
    assert np.abs(np.array(json.loads(r.stdout)["K"]) - K).max() < 1e-3


def test_critical_motion_exits_3_with_named_parameter(tmp_path, rng):
    specs = []
    for i in range(2):
        R = Rotation.from_euler("y", rng.uniform(8, 15), degrees=True).as_matrix()
        pair = synthetic_pair(K, R, np.array([rng.uniform(0.3, 0.6), 0.0, rng.uniform(0.2, 0.5)]), 30, rng=rng)
        specs += ["--pair", _write(tmp_path, f"c{i}", pair)]
    r = _run(*specs, "--method", "pascal", "--image-size", "512", "512", "--json")
    assert r.returncode == 3
    out = json.loads(r.stdout)
    assert out["degenerate"] is True and "k22" in out["undetermined"] and "k22" in out["reason"]
    r = _run(*specs, "--method", "pascal", "--image-size", "512", "512")
    assert r.returncode == 3 and "DEGENERATE" in r.stdout


@pytest.mark.parametrize(
    "content",
    ["", "a,b,c,d\n1,2,3,4\n", "x1,y1,x2,y2\n1,2,3\n", "x1,y1,x2,y2\n" + "1,2,3,4\n" * 5, "x1,y1,x2,y2\n1,2,nan,4\n"],
)
def test_bad_matches_exit_2(tmp_path, content):
    m = tmp_path / "m.csv"
    m.write_text(content)
    p = tmp_path / "p.json"
    p.write_text(json.dumps({"R": np.eye(3).tolist(), "t": [1, 0, 0]}))
    r = _run("--pair", f"{m},{p}", "--image-size", "512", "512", "--json")
    assert r.returncode == 2
    assert r.stdout == "" and r.stderr.count("\n") == 1


def test_missing_file_bad_pose_and_kruppa_with_one_pair_exit_2(tmp_path, rng):
    pair = synthetic_pair(K, np.eye(3), np.array([1.0, 0, 0.2]), 20, rng=rng)
    spec = _write(tmp_path, "a", pair)
    assert _run("--pair", str(tmp_path / "none.csv"), "--image-size", "512", "512").returncode == 2
    bad = tmp_path / "bad.json"
    bad.write_text('{"R": [[1, 0], [0, 1]], "t": [1, 0, 0]}')
    assert _run("--pair", f"{spec.split(',')[0]},{bad}", "--image-size", "512", "512").returncode == 2
    assert _run("--pair", spec.split(",")[0], "--method", "pascal", "--image-size", "512", "512").returncode == 2
    assert _run("--pair", spec, "--method", "kruppa", "--image-size", "512", "512").returncode == 2
