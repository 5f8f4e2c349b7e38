"""Camera rotation under real imaging (issue 13 part 2): background level, noise, gain, offset, JPEG, clipping.

Two views of one textured region are ray-cast exactly (``synthetic.render``) under a known camera
rotation; only view B is perturbed, as a second exposure of the same scene would be.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera import (
    equivalence,
    estimate_camera_rotation,
    estimate_region_model,
    pair_weights,
    rotation_features,
)
from invpose.camera.synthetic import polygon_region, render
from invpose.errors import InputError

F_PX = 1000.0
SHAPE = (360, 480)
CENTRE = np.array([239.5, 179.5])
R_TRUE = Rotation.from_rotvec([0.03, -0.04, 0.45]).as_matrix()  # 26.6 deg, mostly a roll


def _angle(R1, R2) -> float:
    return float(np.degrees(Rotation.from_matrix(np.asarray(R1) @ np.asarray(R2).T).magnitude()))


@pytest.fixture(scope="module")
def texture() -> np.ndarray:
    skdata = pytest.importorskip("skimage.data")
    return skdata.camera().astype(float)


def _region(texture=None, fill=None):
    t = np.linspace(0, 2 * np.pi, 9, endpoint=False) + [0.1, 0.3, -0.2, 0.1, 0.25, -0.1, 0.2, 0.0, -0.3]
    r = 55 * np.array([1.0, 0.7, 1.3, 0.9, 1.2, 0.65, 1.1, 0.8, 1.25])
    reg = polygon_region(CENTRE + np.c_[r * np.cos(t), r * np.sin(t)])
    if texture is not None:
        return reg.with_texture(texture, (CENTRE[0] - 250.0, CENTRE[1] - 300.0))
    return reg.with_texture(fill, (CENTRE[0] - fill.shape[1] / 2, CENTRE[1] - fill.shape[0] / 2))


def _views(region):
    a = render(region, SHAPE, F_PX)
    b = render(region, SHAPE, F_PX, R_TRUE)
    return np.clip(np.rint(a), 0, 255), b


def _perturb(b, gain=1.0, offset=0.0, sigma=0.0, jpeg=None, seed=0):
    out = b * gain + offset + (np.random.default_rng(seed).normal(0, sigma, b.shape) if sigma else 0.0)
    out = np.clip(np.rint(out), 0, 255).astype(np.uint8)
    if jpeg is not None:
        cv2 = pytest.importorskip("cv2")
        out = cv2.imdecode(cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, jpeg])[1], cv2.IMREAD_GRAYSCALE)
    return out.astype(float)


def _solve(a, b, background="auto"):
    wa, wb, models = pair_weights(a, b, F_PX, background=background)
    fa, fb = (rotation_features(im, F_PX, background=m) if m is not None else rotation_features(w, F_PX)
              for im, w, m in zip((a, b), (wa, wb), models))
    est = estimate_camera_rotation(fa, fb, images=(wa, wb))
    return est, equivalence(fa, fb), models


@pytest.fixture(scope="module")
def textured(texture):
    return _views(_region(texture))


def test_background_level_and_noise_are_measured_from_the_border(textured):
    _, b = textured
    clean = estimate_region_model(_perturb(b))
    assert clean.level == 0 and clean.noise == pytest.approx(1 / np.sqrt(12))  # quantization only
    assert estimate_region_model(_perturb(b, offset=3)).level == 3
    noisy = estimate_region_model(_perturb(b, offset=20, sigma=2.0))  # not clipped at 0: two-sided
    assert noisy.level == pytest.approx(20, abs=0.5) and noisy.noise == pytest.approx(2.0, rel=0.15)
    clipped = estimate_region_model(_perturb(b, sigma=1.0))  # black + noise, clipped at 0: one-sided
    assert clipped.noise == pytest.approx(1.0, rel=0.2)
    assert clipped.threshold < 3 * clipped.noise  # on the smoothed image: dark texture stays in


def test_weights_are_gain_and_offset_free_where_nothing_clips(textured):
    _, b = textured
    ref = estimate_region_model(b)
    w_ref = ref.weights(b)
    for gain, offset in ((0.6, 0.0), (1.2, 7.0)):
        img = b * gain + offset
        m = estimate_region_model(img)
        assert m.scale == pytest.approx(gain * ref.scale, rel=1e-3)
        inside = b > 20  # the gate (a few noise sigmas) is the only non-equivariant part
        np.testing.assert_allclose(m.weights(img)[inside], w_ref[inside], rtol=1e-3)


@pytest.mark.parametrize(
    "perturbation",
    [dict(), dict(gain=0.6), dict(gain=1.5), dict(offset=1.0), dict(sigma=1.0), dict(jpeg=70),
     dict(gain=1.5, offset=1.0, sigma=1.0, jpeg=70)],
    ids=["clean", "gain0.6", "gain1.5-clipped", "offset1", "noise1", "jpeg70", "all"],
)
def test_rotation_and_equivalence_under_real_imaging(textured, perturbation):
    a, b = textured
    est, eq, _ = _solve(a, _perturb(b, **perturbation))
    assert _angle(est.rotation, R_TRUE) <= 0.15
    assert eq.equivalent and not est.degenerate


def test_raw_values_take_the_whole_frame_in_as_weight(textured):
    """The failure this background model removes: one grey level of offset over the frame."""
    a, b = textured
    est, eq, _ = _solve(a, _perturb(b, offset=1.0), background=None)
    assert _angle(est.rotation, R_TRUE) > 10 and not eq.equivalent


def test_clipping_caps_both_views_at_one_intensity(textured):
    a, b = textured
    bc = _perturb(b, gain=1.5)
    _, _, (ma, mb) = _solve(a, bc)
    assert mb.clipped_fraction > 0.02 and mb.cap is not None and mb.cap < 255
    assert ma.cap == pytest.approx(mb.cap / 1.5, rel=0.02)  # the same scene intensity in view a


@pytest.mark.parametrize("kind", ["uniform", "gradient"])
def test_textureless_regions(kind):
    yy, xx = np.mgrid[0:300, 0:300].astype(float)
    fill = np.full((300, 300), 190.0) if kind == "uniform" else 120.0 + 0.6 * (xx - 150) + 0.3 * (yy - 150)
    a, b = _views(_region(fill=fill))
    for pert in (dict(gain=1.5, sigma=1.0), dict(offset=1.0, jpeg=70)):
        est, eq, _ = _solve(a, _perturb(b, **pert))
        assert _angle(est.rotation, R_TRUE) <= 0.15 and eq.equivalent


def test_masks_stay_masks_and_blank_frames_are_refused():
    mask = np.zeros((50, 60), np.uint8)
    mask[10:30, 15:40] = 255
    wa, _, models = pair_weights(mask, mask, F_PX)
    np.testing.assert_array_equal(wa, mask / 255.0)
    assert models == (None, None)
    noise = np.clip(np.rint(np.random.default_rng(1).normal(5, 1, (50, 60))), 0, 255)
    with pytest.raises(InputError, match="no region"):
        pair_weights(noise, noise, F_PX)


def _cli(*args: str):
    return subprocess.run([sys.executable, "-m", "invpose", *args], capture_output=True, text=True, timeout=120)


def test_camrot_default_handles_a_lifted_jpeg_view(textured, tmp_path):
    imageio = pytest.importorskip("imageio.v3")
    a, b = textured
    pa, pb = tmp_path / "a.png", tmp_path / "b.png"
    imageio.imwrite(pa, a.astype(np.uint8))
    imageio.imwrite(pb, _perturb(b, gain=1.5, offset=1.0, jpeg=70).astype(np.uint8))
    r = _cli("camrot", str(pa), str(pb), "--focal", "1000", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert _angle(out["rotation"], R_TRUE) <= 0.15 and out["equivalent"] is True
    assert out["inputs"][1]["background"]["level"] == 1.0
    assert any("clipped" in w for w in out["warnings"])
    bad = _cli("camrot", str(pa), str(pb), "--focal", "1000", "--background", "dark")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and bad.stdout == ""


@pytest.mark.parametrize("stretch", [1.03, 1.06])
def test_a_stretched_region_is_still_told_apart(texture, stretch):
    """The imaging allowance of the threshold does not swallow a 3% anisotropic stretch (same area)."""
    region = _region(texture)
    S = np.diag([stretch, 1.0 / stretch])
    other = polygon_region(CENTRE + (region.params - CENTRE) @ S.T).with_texture(texture, region.texture_origin)
    a = np.clip(np.rint(render(region, SHAPE, F_PX)), 0, 255)
    b = render(other, SHAPE, F_PX, R_TRUE)
    _, eq, _ = _solve(a, _perturb(b, sigma=1.0, jpeg=70))
    assert not eq.equivalent and eq.score > (1.1 if stretch < 1.05 else 2.0) * eq.threshold


def test_camrot_images_of_different_sizes_need_a_principal_point_each(textured, tmp_path):
    """A padded copy of view B has another centre: exit 2 asking for --principal-point; with one per view
    (CX CY CX_B CY_B) the rotation is the unpadded one."""
    imageio = pytest.importorskip("imageio.v3")
    a, b = textured
    pad = 40
    bp = np.pad(b, ((0, pad), (0, 2 * pad)))
    pa, pb, pp = tmp_path / "a.png", tmp_path / "b.png", tmp_path / "b_padded.png"
    imageio.imwrite(pa, a.astype(np.uint8))
    imageio.imwrite(pb, b.astype(np.uint8))
    imageio.imwrite(pp, bp.astype(np.uint8))
    r = _cli("camrot", str(pa), str(pp), "--focal", "1000")
    assert r.returncode == 2 and "--principal-point" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    H, W = a.shape
    c = [str((W - 1) / 2), str((H - 1) / 2)]
    ref = json.loads(_cli("camrot", str(pa), str(pb), "--focal", "1000", "--json").stdout)
    out = _cli("camrot", str(pa), str(pp), "--focal", "1000", "--json", "--principal-point", *c, *c)
    assert out.returncode == 0, out.stderr
    assert _angle(json.loads(out.stdout)["rotation"], np.array(ref["rotation"])) < 1e-6
    bad = _cli("camrot", str(pa), str(pb), "--focal", "1000", "--principal-point", "1", "2", "3")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


def test_binary_mask_against_its_interpolated_warp_is_equivalent(tmp_path):
    """A 0/255 mask (read as a 0/1 mask) and its bilinear warp (0..255, soft edges): both views are
    weighted alike, so they are equivalent and the rotation is the warp's."""
    imageio = pytest.importorskip("imageio.v3")
    y, x = np.mgrid[0:480, 0:640]
    m = (((x - 300) / 120.0) ** 2 + ((y - 250) / 70.0) ** 2 < 1) | ((abs(x - 380) < 40) & (abs(y - 300) < 60))
    imageio.imwrite(tmp_path / "mask.png", (m * 255).astype(np.uint8))
    rv = [0.02, 0.05, 0.01]
    w = _cli("warp", str(tmp_path / "mask.png"), "--rotation-vector", *map(str, rv), "--focal", "1000",
             "-o", str(tmp_path / "warped.png"))
    assert w.returncode == 0, w.stderr
    out = _cli("camrot", str(tmp_path / "mask.png"), str(tmp_path / "warped.png"), "--focal", "1000", "--json")
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    assert res["equivalent"] is True
    assert np.linalg.norm(np.array(res["rotation_vector"]) - rv) < 1e-3
