"""`invpose camrot` and `invpose warp` through the command line (ARCHITECTURE.md contract)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera import warp_camera_rotation
from invpose.camera.synthetic import ellipse_region, polygon_region, render

imageio = pytest.importorskip("imageio.v3")

F_PX = 1000.0
SHAPE = (240, 320)
POLY = polygon_region(np.array([[130, 90], [200, 100], [190, 150], [160, 130], [140, 160]]) + [0.137, 0.291])
R_TRUE = Rotation.from_rotvec([0.012, -0.018, 0.6]).as_matrix()


def _cli(*args: str):
    return subprocess.run([sys.executable, "-m", "invpose", *args], capture_output=True, text=True, timeout=120)


def _png(path, img):
    imageio.imwrite(path, np.clip(np.rint(img * 255), 0, 255).astype(np.uint8))
    return str(path)


@pytest.fixture(scope="module")
def views(tmp_path_factory):
    d = tmp_path_factory.mktemp("camrot")
    a = _png(d / "a.png", render(POLY, SHAPE, F_PX))
    b = _png(d / "b.png", render(POLY, SHAPE, F_PX, R_TRUE))
    return d, a, b


def _angle(R1, R2):
    return np.degrees(Rotation.from_matrix(np.asarray(R1) @ R2.T).magnitude())


def test_camrot_json(views):
    _, a, b = views
    r = _cli("camrot", a, b, "--focal", "1000", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert _angle(out["rotation"], R_TRUE) <= 0.1
    assert out["equivalent"] is True and out["degenerate"] is False
    assert len(out["invariants_a"]) == 7 and len(out["invariants_b"]) == 7
    np.testing.assert_allclose(out["invariants_a"], out["invariants_b"], rtol=3e-3)


def test_camrot_threshold_and_text(views):
    _, a, b = views
    r = _cli("camrot", a, b, "--focal", "1000", "--threshold", "127", "--json")
    assert r.returncode == 0, r.stderr
    assert _angle(json.loads(r.stdout)["rotation"], R_TRUE) <= 0.5  # hard masks: more pixel noise
    t = _cli("camrot", a, b, "--focal", "1000")
    assert t.returncode == 0 and "equivalent: True" in t.stdout


def test_camrot_degenerate_disc_exits_3(tmp_path):
    disc = ellipse_region((159.51, 119.49), (28.0, 28.0))
    a = _png(tmp_path / "a.png", render(disc, SHAPE, F_PX))
    b = _png(tmp_path / "b.png", render(disc, SHAPE, F_PX, Rotation.from_rotvec([0, 0, 1.0]).as_matrix()))
    r = _cli("camrot", a, b, "--focal", "1000", "--json")
    assert r.returncode == 3
    out = json.loads(r.stdout)
    assert out["degenerate"] is True and out["reason"]


def test_camrot_different_regions_not_equivalent(views, tmp_path):
    _, a, _ = views
    other = _png(tmp_path / "o.png", render(ellipse_region((170.3, 110.2), (45.0, 20.0), 0.5), SHAPE, F_PX))
    out = json.loads(_cli("camrot", a, other, "--focal", "1000", "--json").stdout)
    assert out["equivalent"] is False and out["warnings"]


def test_camrot_bad_input(views, tmp_path):
    _, a, b = views
    for args in (("camrot", a, str(tmp_path / "missing.png"), "--focal", "1000"),
                 ("camrot", a, b, "--focal", "-5"),
                 ("camrot", a, str(tmp_path / "blank.png"), "--focal", "1000")):
        if "blank" in args[2]:
            imageio.imwrite(args[2], np.zeros((10, 10), np.uint8))
        r = _cli(*args, "--json")
        assert r.returncode == 2 and r.stdout == "" and len(r.stderr.strip().splitlines()) == 1


def test_warp_writes_the_turned_view_and_never_the_input(views, tmp_path):
    d, a, _ = views
    out = tmp_path / "w.npy"
    r = _cli("warp", a, "--rotation-vector", "0.012", "-0.018", "0.6", "--focal", "1000", "-o", str(out), "--json")
    assert r.returncode == 0, r.stderr
    got = np.load(out)
    src = imageio.imread(a).astype(float)
    # the CLI (a one-shot process) may take the numpy path where the API took the compiled one: the
    # same formula, rounded differently (the exactness goal is 1e-4 grey levels)
    np.testing.assert_allclose(got, warp_camera_rotation(src, R_TRUE, F_PX), rtol=0, atol=1e-10)
    assert 0 < json.loads(r.stdout)["valid_fraction"] <= 1
    rn = _cli("warp", a, "--rotation-vector", "0", "0", "30", "--degrees", "--focal", "1000", "--interp", "nearest",
              "-o", str(tmp_path / "n.png"))
    assert rn.returncode == 0 and (tmp_path / "n.png").exists()
    before = (d / "a.png").read_bytes()
    bad = _cli("warp", a, "--rotation-vector", "0", "0", "0.1", "--focal", "1000", "-o", a)
    assert bad.returncode == 2 and "overwrite" in bad.stderr and bad.stdout == ""
    assert (d / "a.png").read_bytes() == before



def test_camrot_warns_when_a_region_is_cut_off_by_the_border(tmp_path):
    mask = np.zeros((200, 300), dtype=np.uint8)
    mask[0:60, 100:180] = 255  # touches the top row
    f = tmp_path / "cut.png"
    imageio.imwrite(f, mask)
    p = _cli("camrot", str(f), str(f), "--focal", "1000", "--json")
    assert p.returncode in (0, 3)
    assert any("border" in w for w in json.loads(p.stdout)["warnings"])
