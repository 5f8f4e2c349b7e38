"""The batched steps of align's hypothesis test agree with the one-at-a-time definitions."""

from __future__ import annotations

import numpy as np

from invpose.moments.spherical import decompose_rotoreflection
from invpose.objects3d import object_moments
from invpose.objects3d._hypotheses import _distinct, _distinct_pairs, best_hypothesis, candidates
from invpose.objects3d.refine import MomentMismatch
from invpose.rotations import matrix_from_rotvec, random_rotoreflection


def _rotations(rng: np.random.Generator) -> np.ndarray:
    """Random rotoreflections and close neighbours of them (0.5 and 1.5 degrees away)."""
    base = [random_rotoreflection(rng) for _ in range(6)]
    near = []
    for R in base[:3]:
        for deg in (0.5, 1.5):
            axis = rng.normal(size=3)
            near.append(R @ matrix_from_rotvec(np.radians(deg) * axis / np.linalg.norm(axis)))
    return np.array(base + near)


def test_distinct_pairs_is_distinct_of_every_pair():
    Rs = _rotations(np.random.default_rng(5))
    got = _distinct_pairs(Rs)
    want = np.array([[_distinct(a, b) for b in Rs] for a in Rs])
    assert np.array_equal(got, want)
    assert not got.all() and got.any()  # both outcomes occur (the 0.5-degree neighbours are not distinct)


def test_starts_are_the_decompositions_and_feed_the_choice():
    rng = np.random.default_rng(2)
    X = rng.normal(size=(300, 3)) * [3.0, 2.0, 1.0]
    X[:, 2] += 0.3 * X[:, 1] ** 2
    Q = random_rotoreflection(rng, False)
    ma, mb = object_moments(X, order=4), object_moments(X @ Q.T, order=4)
    fit = MomentMismatch(ma.spherical, mb.spherical, {n: ma.scale(n) for n in range(5)},
                         {n: mb.scale(n) for n in range(5)})
    hyps = candidates(ma, mb, "principal", np.eye(3), None)
    Rs = [R for _, R in hyps]
    for (a, b, e), R in zip(fit.starts(Rs), Rs):
        a1, b1, e1 = decompose_rotoreflection(R)
        assert e == e1 and abs(a - a1) < 1e-12 and abs(b - b1) < 1e-12
    choice = best_hypothesis(fit, hyps)
    assert np.allclose(choice.start_residuals, [fit.residual(R) for R in Rs], rtol=1e-10, atol=1e-14)
    assert choice.refinement.residual_after < 1e-10 and choice.ambiguity < 1e-6
    assert np.allclose(choice.refinement.rotation, Q, atol=1e-8)
