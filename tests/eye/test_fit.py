"""Fitting Listing's plane: exact recovery, the accuracy target, outliers, degeneracy, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from invpose.errors import InputError
from invpose.eye import listing_orientation, listing_plane, listing_torsion, simulate_listing
from invpose.rotations import (
    gibbs_from_quaternion as gibbs,
    quaternion_from_axis_angle as qaxis_angle,
    quaternion_product as qmul,
)


def _angle_deg(u: np.ndarray, v: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1, 1))))


def _primary(rng: np.random.Generator, max_deg: float = 15.0) -> np.ndarray:
    ang, az = np.radians(rng.uniform(0, max_deg)), rng.uniform(0, 2 * np.pi)
    return np.array([np.cos(ang), np.sin(ang) * np.cos(az), np.sin(ang) * np.sin(az)])


def test_simulator_obeys_its_own_law(rng):
    sim = simulate_listing(200, _primary(rng), 25.0, 0.5, seed=3, primary_torsion_deg=4.0)
    assert np.allclose(listing_torsion(sim.quaternions, sim.primary_orientation, degrees=True), sim.torsion, atol=1e-9)
    ecc = np.degrees(np.arccos(np.clip(sim.gaze @ sim.primary_position, -1, 1)))
    assert ecc.max() <= 25.0 + 1e-9 and ecc.max() > 20.0
    assert np.std(sim.torsion) == pytest.approx(0.5, rel=0.15)


def test_noise_free_recovery_is_exact(rng):
    for seed in range(3):
        p = _primary(rng)
        sim = simulate_listing(60, p, 30.0, 0.0, seed=seed, primary_torsion_deg=rng.uniform(-10, 10))
        fit = listing_plane(sim.quaternions)
        assert not fit.degenerate
        assert np.allclose(fit.primary_position, sim.primary_position, atol=1e-9)
        assert abs(abs(fit.primary_orientation @ sim.primary_orientation) - 1) < 1e-9
        assert fit.thickness < 1e-7 and fit.n_inliers == 60
        # every Gibbs vector lies on the fitted plane normal . g = offset
        assert np.allclose(gibbs(sim.quaternions) @ fit.normal, fit.offset, atol=1e-9)


def test_plane_through_origin_iff_reference_obeys_the_law(rng):
    p = _primary(rng, 15.0)
    p = p if _angle_deg(p, np.array([1.0, 0, 0])) > 5 else np.array([np.cos(0.2), np.sin(0.2), 0.0])
    on = listing_plane(simulate_listing(50, p, 20.0, 0.0, seed=1).quaternions)
    off = listing_plane(simulate_listing(50, p, 20.0, 0.0, seed=1, primary_torsion_deg=5.0).quaternions)
    assert abs(on.offset) < 1e-9 and abs(off.offset) > 1e-2
    # half-angle rule: the plane normal lies halfway between the reference gaze and the primary position
    half = (p + [1, 0, 0]) / np.linalg.norm(p + [1, 0, 0])
    assert np.allclose(on.normal, half, atol=1e-9)


def test_accuracy_target(rng):
    """1000 fixations over 25 deg about a primary position <= 15 deg off, 0.5 deg torsional noise:
    median primary-position error <= 0.3 deg, thickness within 10 % (benchmarks/bench_listing.py
    repeats this 200 times)."""
    errs, thick, unc = [], [], []
    for seed in range(8):
        sim = simulate_listing(1000, _primary(rng), 25.0, 0.5, seed=100 + seed)
        fit = listing_plane(sim.quaternions)
        errs.append(_angle_deg(fit.primary_position, sim.primary_position))
        thick.append(fit.thickness)
        unc.append(fit.primary_position_uncertainty)
    assert np.median(errs) <= 0.3
    assert np.all(np.abs(np.array(thick) / 0.5 - 1) <= 0.1)
    # the reported uncertainty is the right size (true RMS error within a factor 2)
    assert 0.5 < np.sqrt(np.mean(np.square(errs))) / np.mean(unc) < 2.0


def test_outliers_are_rejected(rng):
    p = _primary(rng)
    sim = simulate_listing(1000, p, 25.0, 0.5, outlier_fraction=0.25, seed=7, primary_torsion_deg=-3.0)
    fit = listing_plane(sim.quaternions)
    assert _angle_deg(fit.primary_position, sim.primary_position) < 0.5
    assert fit.thickness == pytest.approx(0.5, rel=0.1)
    caught = np.mean(~fit.inliers[sim.outlier])
    false_alarm = np.mean(~fit.inliers[~sim.outlier])
    assert caught > 0.9 and false_alarm < 0.02
    # the plain total-least-squares answer (no robustness) is much worse on the same data
    w, v = np.linalg.eigh(sim.quaternions.T @ sim.quaternions)
    m = v[:, 0]
    from invpose.eye import primary_position_from_normal

    assert _angle_deg(primary_position_from_normal(m), sim.primary_position) > 1.0


def test_sign_of_quaternions_does_not_matter(rng):
    sim = simulate_listing(300, _primary(rng), 25.0, 0.5, seed=11)
    q = sim.quaternions.copy()
    q[::3] *= -1
    a, b = listing_plane(sim.quaternions), listing_plane(q)
    assert np.allclose(a.primary_position, b.primary_position, atol=1e-9)
    assert a.thickness == pytest.approx(b.thickness, rel=1e-9)


def test_curvature_raises_the_torsion_with_eccentricity(rng):
    flat = simulate_listing(1000, [1, 0, 0], 25.0, 0.2, seed=5)
    bowl = simulate_listing(1000, [1, 0, 0], 25.0, 0.2, curvature=0.5, seed=5)
    f_flat, f_bowl = listing_plane(flat.quaternions), listing_plane(bowl.quaternions)
    assert f_bowl.thickness > 1.5 * f_flat.thickness
    ecc = np.arccos(np.clip(bowl.gaze[:, 0], -1, 1))
    assert np.corrcoef(ecc**2, f_bowl.torsion)[0, 1] > 0.8  # the residual torsion is the bowl


def test_degenerate_inputs(rng):
    few = listing_plane(simulate_listing(4, [1, 0, 0], 20.0, 0.5, seed=1).quaternions)
    assert few.degenerate and "at least" in few.reason and np.all(np.isnan(few.primary_position))
    # all fixations at one gaze, only torsion varies
    g = np.array([0.9, 0.3, 0.2]) / np.linalg.norm([0.9, 0.3, 0.2])
    base = simulate_listing(1, g, 1e-9, 0.0, seed=0).quaternions[0]
    one = qmul(qaxis_angle(np.broadcast_to(g, (30, 3)), np.radians(rng.normal(0, 0.5, 30))), base)
    fit = listing_plane(one)
    assert fit.degenerate and "one gaze" in fit.reason
    # gazes along one great circle through the primary position (horizontal saccades only)
    az = np.radians(rng.uniform(-30, 30, 50))
    horiz = qmul(qaxis_angle(np.broadcast_to([0.0, 0, 1], (50, 3)), az), np.array([1.0, 0, 0, 0]))
    fit = listing_plane(horiz)
    assert fit.degenerate and "one line" in fit.reason
    noisy = qmul(horiz, qaxis_angle(np.broadcast_to([1.0, 0, 0], (50, 3)), np.radians(rng.normal(0, 0.5, 50))))
    fit = listing_plane(noisy)
    assert fit.degenerate and "one line" in fit.reason
    # a great circle that misses the primary position does fix the plane
    th = np.radians(rng.uniform(-40, 40, 50))[:, None]
    e = np.radians(20.0)
    gaze = np.cos(th) * [np.cos(e), 0, -np.sin(e)] + np.sin(th) * [0.0, 1, 0]  # 20 deg below, tilted
    fit = listing_plane(listing_orientation(gaze))
    assert not fit.degenerate and np.allclose(fit.primary_position, [1, 0, 0], atol=1e-9)


def test_bad_input():
    with pytest.raises(InputError):
        listing_plane(np.ones((10, 3)))
    with pytest.raises(InputError):
        listing_plane(np.array([[1.0, 0, 0, np.nan]] * 10))
    with pytest.raises(InputError):
        listing_plane(np.zeros((10, 4)))
