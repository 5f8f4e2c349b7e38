"""Real images: Middlebury templeSparseRing (16 views, K, R, t given; P = K [R t]).

SIFT (OpenCV), Lowe's ratio test, RANSAC on F; the relative motions from the given poses. Stacking
all overlapping pairs calibrates K (issue 5: focal within 3 %, principal point within 5 px); a single
pair of this ring (rotation mostly about one axis, 24-degree field of view) is reported degenerate.
About 10 s on two cores.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from invpose.camera.selfcalib import ImagePair, calibrate

cv2 = pytest.importorskip("cv2")


@pytest.fixture(scope="module")
def ring(data_dir):
    d = data_dir / "middlebury" / "templeSparseRing"
    if not d.is_dir():
        pytest.skip(f"templeSparseRing not found in {data_dir} (INVPOSE_DATA names the shared data folder)")
    cams = {}
    for line in (d / "templeSR_par.txt").read_text().splitlines()[1:]:
        parts = line.split()
        v = np.array(parts[1:], dtype=float)
        cams[parts[0]] = (v[:9].reshape(3, 3), v[9:18].reshape(3, 3), v[18:21])
    sift = cv2.SIFT_create()
    feats = {}
    for name in sorted(cams):
        img = cv2.imread(str(d / name), cv2.IMREAD_GRAYSCALE)
        kp, des = sift.detectAndCompute(img, None)
        feats[name] = (np.array([k.pt for k in kp]), des)
    matcher = cv2.BFMatcher()
    pairs = []
    for a, b in itertools.combinations(sorted(cams), 2):
        (p1, d1), (p2, d2) = feats[a], feats[b]
        good = [m[0] for m in matcher.knnMatch(d1, d2, k=2) if len(m) == 2 and m[0].distance < 0.8 * m[1].distance]
        if len(good) < 20:
            continue
        x1 = p1[[g.queryIdx for g in good]]
        x2 = p2[[g.trainIdx for g in good]]
        _, mask = cv2.findFundamentalMat(x1, x2, cv2.USAC_MAGSAC, 1.0, 0.999, 10000)
        if mask is None or mask.sum() < 20:  # keep pairs with >= 20 RANSAC inliers
            continue
        x1, x2 = x1[mask.ravel() > 0], x2[mask.ravel() > 0]
        _, Ra, ta = cams[a]
        _, Rb, tb = cams[b]
        R = Rb @ Ra.T  # X_b = R X_a + t
        pairs.append(ImagePair(x1, x2, R, tb - R @ ta))
    K_true = cams[sorted(cams)[0]][0]
    return pairs, K_true, img.shape[1], img.shape[0]


def test_stacked_pairs_calibrate_the_ring(ring):
    pairs, K_true, w, h = ring
    assert len(pairs) >= 15
    c = calibrate(pairs, "pascal", (w, h))
    assert not c.degenerate
    assert abs(c.K[0, 0] / K_true[0, 0] - 1) < 0.03
    assert abs(c.K[1, 1] / K_true[1, 1] - 1) < 0.03
    assert np.abs(c.K[:2, 2] - K_true[:2, 2]).max() < 5.0
    assert c.residual < 1.5


def test_single_pair_is_degenerate_or_close(ring):
    pairs, K_true, w, h = ring
    best = max(pairs, key=lambda p: len(p.x1))
    c = calibrate([best], "pascal", (w, h))
    assert c.degenerate or abs(c.K[0, 0] / K_true[0, 0] - 1) < 0.10
    if c.degenerate:
        assert c.undetermined and c.reason
