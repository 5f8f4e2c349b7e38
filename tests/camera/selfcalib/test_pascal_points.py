"""One Pascal-points implementation: ``ga.projective.pascal_points`` of the hexagon ``a' b b' c c' a``
is what the Pascal self-calibration uses, and equals the bracket form printed in Rosenhahn (1999), eq. (4.117)."""

from __future__ import annotations

import numpy as np
import pytest

from invpose.camera.selfcalib.pascal import PASCAL_POINTS, epipole_invariants, tangent_lines
from invpose.ga.projective import bracket, meet_of_joins, pascal_points

A, B, A2, B2, C2 = (PASCAL_POINTS[k] for k in ("A", "B", "A'", "B'", "C'"))


def _bracket_form(c, a, b, a2, b2, c2):
    """(4.117), (4.125), (4.128): ``[a'bc'] c - [a'bc] c'`` and ``[b'ca'] a - [b'ca] a'``."""
    return np.stack([meet_of_joins(a2, b, c2, c), meet_of_joins(b2, c, a2, a)], axis=-2)


def _hexagon_points(c, a, b, a2, b2, c2):
    six = np.stack(np.broadcast_arrays(a2, b, b2, c, c2, a), axis=-2)
    return pascal_points(six)[..., ::2, :]


def _sine(x, y):
    """|x x y| / (|x| |y|): zero iff x and y are the same projective (complex) point."""
    return np.linalg.norm(np.cross(x, y), axis=-1) / (np.linalg.norm(x, axis=-1) * np.linalg.norm(y, axis=-1))


@pytest.mark.parametrize("seed", range(3))
def test_hexagon_meets_are_the_printed_bracket_form_on_random_conics(seed):
    rng = np.random.default_rng(seed)
    H = rng.normal(size=(50, 3, 3))  # images of the unit circle: 50 random real conics
    t = rng.uniform(0, 2 * np.pi, (50, 6))
    pts = np.einsum("nij,nkj->nki", H, np.stack([np.cos(t), np.sin(t), np.ones_like(t)], axis=-1))
    a, b, a2, b2, c2, c = (pts[:, k] for k in range(6))
    assert _sine(_bracket_form(c, a, b, a2, b2, c2), _hexagon_points(c, a, b, a2, b2, c2)).max() < 1e-9
    al = pascal_points(np.stack([a2, b, b2, c, c2, a], axis=1))  # and Pascal's theorem holds
    assert np.abs(bracket(al[:, 0], al[:, 1], al[:, 2])).max() < 1e-9


def test_calibration_alphas_are_the_hexagon_points_of_the_tangent(rng):
    """``epipole_invariants``: tangents from the epipole to ``K K^T``, pulled back (``m = K^T l``)."""
    for _ in range(20):
        K = np.array([[rng.uniform(300, 900), 0, rng.uniform(150, 350)], [0, rng.uniform(300, 900), 200], [0, 0, 1]])
        p = rng.normal(size=3)
        p = -p if p[2] < 0 else p
        m = tangent_lines(p, K @ K.T) @ K
        assert np.abs(np.einsum("...i,...i", m, m)).max() < 1e-9 * np.abs(m).max() ** 2  # on x.x = 0
        got = epipole_invariants(p, K)
        assert _sine(got, _bracket_form(m, A, B, A2, B2, C2)).max() < 1e-9
        np.testing.assert_allclose(np.linalg.norm(got, axis=-1), 1.0, rtol=1e-12)
