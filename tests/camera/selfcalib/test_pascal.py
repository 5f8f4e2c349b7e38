"""Pascal-theorem self-calibration (Rosenhahn (1999), section 4.5, eqs. 4.56-4.167)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera.selfcalib.simulate import synthetic_pair
from invpose.camera.epipolar import epipoles, fundamental_from_motion
from invpose.camera.selfcalib.pascal import (
    PASCAL_POINTS,
    conic_invariant,
    epipole_invariants,
    motion_invariants,
    pascal_residuals,
    pencil_invariants,
    tangent_lines,
    thesis_invariants_4_140,
    thesis_invariants_4_163,
    transfer_residuals,
)
from invpose.camera.epipolar import skew
from invpose.camera.selfcalib import calibrate
from invpose.ga.projective import bracket, meet_of_joins

K = np.array([[500.0, 0, 256], [0, 500, 256], [0, 0, 1]])


def _random_K(rng):
    return np.array([[rng.uniform(300, 900), 0, rng.uniform(150, 350)],
                     [0, rng.uniform(300, 900), rng.uniform(150, 350)], [0, 0, 1]])


def _motion(rng):
    R = Rotation.from_rotvec(rng.normal(0, 0.2, 3)).as_matrix()
    t = rng.normal(0, 1, 3)
    return R, t / np.linalg.norm(t)


def test_points_4_58_lie_on_the_absolute_conic_and_inv_is_2():
    for X in PASCAL_POINTS.values():
        assert abs(X @ X) == 0
    assert conic_invariant() == pytest.approx(2.0)  # the thesis' Inv = 2 after (4.67)


def test_pascal_theorem_holds_for_the_tangent_point(rng):
    """c = W l_c for a tangent l_c lies on omega and the three Pascal points are collinear (4.106)."""
    Kr = _random_K(rng)
    W = Kr @ Kr.T
    p = rng.normal(size=3)
    a, b, a2, b2, c2 = (Kr @ PASCAL_POINTS[k] for k in ("A", "B", "A'", "B'", "C'"))
    for l in tangent_lines(p, W):
        c = W @ l
        assert abs(l @ p) < 1e-9 * np.linalg.norm(l)
        assert abs(c @ np.linalg.inv(W) @ c) < 1e-9 * np.linalg.norm(c) ** 2 / np.linalg.norm(W)
        al = [meet_of_joins(a2, b, c2, c), meet_of_joins(b2, c, a2, a), meet_of_joins(a, c2, b2, b)]
        assert abs(bracket(*al)) < 1e-9 * np.prod([np.linalg.norm(x) for x in al])


@pytest.mark.parametrize("seed", range(5))
def test_alphas_are_invariant_to_K_and_fixed_by_the_motion(seed):
    """(4.112)-(4.143): the alphas from the measured epipole and the true K equal the motion's."""
    rng = np.random.default_rng(seed)
    Kr = _random_K(rng)
    R, t = _motion(rng)
    e1, e2 = epipoles(fundamental_from_motion(Kr, Kr, R, t))
    assert np.abs(pascal_residuals(e1, Kr, motion_invariants(-R.T @ t))).max() < 1e-10
    assert np.abs(pascal_residuals(e2, Kr, motion_invariants(t))).max() < 1e-10
    assert np.abs(pascal_residuals(e1, _random_K(rng), motion_invariants(-R.T @ t))).max() > 1e-4


def test_alpha_equations_hold_iff_the_epipole_is_K_times_the_motion_direction(rng):
    """Any K' with K'^-1 e ~ s satisfies them exactly (two real equations per epipole)."""
    R, t = _motion(rng)
    s = -R.T @ t
    e = K @ s
    # change k11 and k22 and compensate with the principal point: K' s ~ K s
    k11, k22 = 650.0, 420.0
    k13 = e[0] / e[2] - k11 * s[0] / s[2]
    k23 = e[1] / e[2] - k22 * s[1] / s[2]
    Kp = np.array([[k11, 0, k13], [0, k22, k23], [0, 0, 1]])
    assert np.abs(pascal_residuals(e, Kp, motion_invariants(s))).max() < 1e-10


def test_printed_invariants_4_140_4_141(rng):
    """The printed (4.140)-(4.141) are alpha_2's inhomogeneous coordinates on the Im(tau) < 0 branch."""
    for _ in range(3):
        s = rng.normal(size=3)
        s = s if s[2] > 0 else -s
        a = motion_invariants(s)[1, 1]
        a11, a21 = thesis_invariants_4_140(s)
        assert a11 == pytest.approx(a[0] / a[2], rel=1e-10)
        assert a21 == pytest.approx(a[1] / a[2], rel=1e-10)


def test_epipole_invariants_do_not_depend_on_the_scale_of_p(rng):
    R, t = _motion(rng)
    e = K @ (-R.T @ t)
    a = epipole_invariants(e, K)
    b = epipole_invariants(-3.0 * e, K)
    for x, y in zip(a.reshape(-1, 3), b.reshape(-1, 3)):
        assert np.linalg.norm(np.cross(x, y)) < 1e-10 * np.linalg.norm(x) * np.linalg.norm(y)


@pytest.mark.parametrize("seed", range(3))
def test_pascal_calibrates_from_one_exact_pair(seed):
    rng = np.random.default_rng(seed)
    Kr = np.array(
        [
            [rng.uniform(400, 700), 0, rng.uniform(220, 290)],
            [0, rng.uniform(400, 700), rng.uniform(220, 290)],
            [0, 0, 1],
        ]
    )
    R, t = _motion(rng)
    pair = synthetic_pair(Kr, R, t, 20, rng=rng)
    c = calibrate([pair], "pascal", (512, 512), refine=False)
    assert not c.degenerate
    assert np.abs(c.K_method - Kr).max() < 1e-6
    # exact data: assume little noise (the default floor, 0.5 px, makes 20 points too few to trust)
    c = calibrate([pair], "pascal", (512, 512), noise_floor=0.05)
    assert not c.degenerate and np.abs(c.K - Kr).max() < 1e-6


def test_pascal_different_intrinsics_calibrates_the_first_camera(rng):
    """Section 4.5.1: one K for the first image of each pair, another K' for every second image."""
    pairs = []
    for _ in range(3):
        R, t = _motion(rng)
        K2 = _random_K(rng)
        pairs.append(synthetic_pair(K, R, t, 25, rng=rng, K2=K2))
    c = calibrate(pairs, "pascal", (512, 512), same_intrinsics=False)
    assert np.abs(c.K_method - K).max() < 1e-5
    assert np.abs(c.K - K).max() < 1e-5


def test_pascal_with_noise_is_close_and_refinement_helps(rng):
    errs_m, errs_ml = [], []
    for _ in range(5):
        R, t = _motion(rng)
        pair = synthetic_pair(K, R, t, 200, noise=1.0, rng=rng)
        c = calibrate([pair], "pascal", (512, 512))
        errs_m.append(abs(c.K_method[0, 0] - 500) / 500)
        errs_ml.append(abs(c.K[0, 0] - 500) / 500)
    assert np.median(errs_ml) < 0.02
    assert np.median(errs_ml) <= np.median(errs_m) + 1e-9


def _same_points(a, b, tol=1e-7):
    """Homogeneous complex points equal (as projective points), row by row."""
    a, b = a.reshape(-1, 3), b.reshape(-1, 3)
    return all(np.linalg.norm(np.cross(x, y)) <= tol * np.linalg.norm(x) * np.linalg.norm(y) for x, y in zip(a, b))


def _same_branches(a, b):
    return _same_points(a, b) or _same_points(a, b[::-1])


def _same_epipoles_other_F(F, rng):
    """A rank-2 matrix with the epipoles of F but otherwise random (another epipolar homography)."""
    U, S, Vt = np.linalg.svd(F)
    th = rng.uniform(0.5, 2.5)
    Q = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    D = np.diag(rng.uniform(0.5, 2.0, 2))
    M = Q @ D
    return U[:, :2] @ M @ Vt[:2]


# the thesis' worked example (4.123): R, t for X1 = R X2 + t, first image's epipole K t
R_EX = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
T_EX = np.array([2.0, -1, 3])


def test_thesis_worked_examples_4_136_and_4_154_agree_and_use_only_the_epipole():
    """(4.136)-(4.139) (epipole route, 4.5) and (4.154)-(4.157) (through F, 4.5.1) are the same numbers;
    (4.163)-(4.167) in terms of E reproduce them, and their first pair is alpha_2 of the epipole's tangent."""
    r = np.sqrt(14)
    ex_45 = [(2j - 3 * r + 10 + 2j * r) / (2 + 3j * r + 16j + 2 * r), 26j / (2 + 3j * r + 16j + 2 * r),
             (1 + 1j) * (-2j + 3 * r) / (-5j + r - 13), -(-11 + 3j * r - 3j - 2 * r) / (-5j + r - 13)]
    ex_451 = [-1j * (-5j - 4 + 1j * r) / (5j + 2 + 2j * r), (-2 + 3j * r) / (5j + 2 + 2j * r),
              (10 - 10j) / (-4j - 2 + 3j * r - r), -(8 + 6j - r + 3j * r) / (-4j - 2 + 3j * r - r)]
    # 4.5.1 prints alpha'_11, alpha'_21, alpha'_12, alpha'_22 (indices swapped): the values of 4.5
    np.testing.assert_allclose(ex_451, ex_45, rtol=1e-12)
    got = thesis_invariants_4_163(skew(T_EX) @ R_EX)
    np.testing.assert_allclose(got, ex_45, rtol=1e-12)
    a2 = motion_invariants(T_EX)[:, 1]
    assert any(abs(got[0] - a[0] / a[2]) < 1e-12 and abs(got[1] - a[1] / a[2]) < 1e-12 for a in a2)


@pytest.mark.parametrize("seed", range(3))
def test_thesis_E_invariants_4_163_depend_on_the_epipole_only(seed):
    """Any rotation with the same t: the same values up to the tangent branch (alpha_2 of one of them)."""
    rng = np.random.default_rng(seed)
    t = rng.normal(size=3)
    a2 = motion_invariants(t)[:, 1]
    ref = [a[:2] / a[2] for a in a2]
    for _ in range(4):
        R = Rotation.random(random_state=rng).as_matrix()
        a11, a12, _, _ = thesis_invariants_4_163(skew(t) @ R)
        assert min(np.abs([a11 - x for x, _ in ref]) + np.abs([a12 - y for _, y in ref])) < 1e-9


@pytest.mark.parametrize("seed", range(3))
def test_tangent_through_F_4_5_1_gives_the_epipole_alphas_for_any_F_with_that_epipole(seed):
    """Section 4.5.1's F (1, tau', 0)^T runs through the pencil at the epipole: the alphas depend on
    the epipole only, not on F's other five degrees of freedom."""
    rng = np.random.default_rng(seed)
    Kr, Kc = _random_K(rng), _random_K(rng)
    R, _ = _motion(rng)
    t = rng.normal(0, 0.4, 3) + [0, 0, 1]  # epipoles not near infinity: (1, tau', 0) covers the pencil well
    F = fundamental_from_motion(Kr, _random_K(rng), R, t)
    e1 = epipoles(F)[0]
    ref = epipole_invariants(e1, Kc)  # any candidate K, not only the true one
    assert _same_branches(pencil_invariants(F, Kc), ref)
    assert _same_branches(pencil_invariants(_same_epipoles_other_F(F, rng), Kc), ref)


@pytest.mark.parametrize("seed", range(3))
def test_pascal_method_ignores_everything_in_F_but_the_epipoles(seed):
    """A wrong F with the right epipoles: the Pascal equations hold exactly at the true K (so the method
    cannot see the error), while the transfer variant and the epipolar constraint do not."""
    rng = np.random.default_rng(seed)
    Kr = _random_K(rng)
    R, t = _motion(rng)
    F = fundamental_from_motion(Kr, Kr, R, t)
    Fw = _same_epipoles_other_F(F, rng)
    e1, e2 = epipoles(Fw)
    i1, i2 = motion_invariants(-R.T @ t), motion_invariants(t)
    assert np.abs(pascal_residuals(e1, Kr, i1)).max() < 1e-10
    assert np.abs(pascal_residuals(e2, Kr, i2)).max() < 1e-10
    assert np.abs(transfer_residuals(F, Kr, i2)).max() < 1e-10
    assert np.abs(transfer_residuals(F.T, Kr, i1)).max() < 1e-10
    assert np.abs(transfer_residuals(Fw, Kr, i2)).max() > 1e-3
    cos = abs(np.sum(F * Fw)) / (np.linalg.norm(F) * np.linalg.norm(Fw))
    assert cos < 0.999  # Fw really is another matrix


def test_transfer_variant_calibrates_from_one_exact_pair(rng):
    Kr = np.array([[560.0, 0, 240], [0, 470, 270], [0, 0, 1]])
    R, t = _motion(rng)
    pair = synthetic_pair(Kr, R, t, 20, rng=rng)
    c = calibrate([pair], "pascal", (512, 512), refine=False, pascal_transfer=True)
    assert not c.degenerate
    assert np.abs(c.K_method - Kr).max() < 1e-6
