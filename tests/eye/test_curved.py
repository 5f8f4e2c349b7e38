"""The curved Listing plane as plane segments (Rosenhahn (1999), Sec. 3.2.3, eqs. (3.31)-(3.50))."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.errors import InputError
from invpose.eye import curved_plane_segments, segment_chain, segment_distance
from invpose.eye.curved import bend_plane


def _bend_by_matrix(n, d, point, direction, angle):
    """Reference: the plane as a covector (n, -d) under the 4 x 4 matrix of x -> R (x - c) + c."""
    r = Rotation.from_rotvec(np.asarray(direction) / np.linalg.norm(direction) * angle).as_matrix()
    h = np.eye(4)
    h[:3, :3], h[:3, 3] = r, point - r @ point
    pi = np.append(n, -d) @ np.linalg.inv(h)
    s = np.linalg.norm(pi[:3])
    return pi[:3] / s, -pi[3] / s


def test_bend_plane_motor_agrees_with_matrices(rng):
    for _ in range(5):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        c, u, a, d = rng.normal(size=3), rng.normal(size=3), rng.uniform(-2, 2), rng.normal()
        n2, d2 = bend_plane(n, d, c, u, a)
        m2, e2 = _bend_by_matrix(n, d, c, u, a)
        assert np.allclose(n2, m2, atol=1e-12) and d2 == pytest.approx(e2, abs=1e-12)


def test_thesis_example_3_49_3_50():
    """Phi_1 = (1, 0, 0) + 4 I, rho = 1, phi_1 = 17 deg (axis y), phi_2 = 13 deg (axis z)."""
    chains = curved_plane_segments(
        [1, 0, 0], 4.0, [[0, 0, 1], [0, 0, -1], [0, -1, 0], [0, 1, 0]], [1.0], [[17], [17], [13], [13]],
        degrees=True,
    )
    printed = {  # (3.49)-(3.50)
        "Phi2": ([0.95630, 0, 0.29237], 4.11759),
        "Phi3": ([0.95630, 0, -0.29237], 4.11759),
        "Phi4": ([0.97437, -0.22495, 0], 4.12243),
        "Phi5": ([0.97437, 0.22495, 0], 4.12243),
    }
    for chain, (normal, d) in zip(chains, printed.values()):
        seg = chain[1]
        assert np.allclose(seg.normal, normal, atol=5e-6)
        assert seg.distance == pytest.approx(d, abs=5e-6)
        assert np.allclose(chain[0].plane, [1, 0, 0, 4])


def test_segment_distance_is_the_plane_through_the_boundary():
    """F(d, rho, phi) of (3.40) equals d cos(phi) + rho sin(phi) (the tilted plane through the line)."""
    for d, rho, phi in [(4, 1, 0.3), (2.5, 0.2, -0.4), (1, 3, 1.0)]:
        assert segment_distance(d, rho, phi) == pytest.approx(d * np.cos(phi) + rho * np.sin(phi), abs=1e-12)


def test_chain_is_continuous_and_follows_3_42_3_44(rng):
    widths, angles = np.array([1.0, 0.7, 0.5, 0.4]), np.radians([17.0, 13.0, 10.0])
    n1 = rng.normal(size=3)
    n1 /= np.linalg.norm(n1)
    t = np.cross(n1, rng.normal(size=3))
    chain = segment_chain(n1, 4.0, t, widths, angles)
    assert len(chain) == 4
    for prev, nxt in zip(chain[:-1], chain[1:]):
        b = prev.outer  # the shared boundary line lies in both planes
        for s in (0.0, 2.0, -3.0):
            x = b + s * prev.axis
            assert prev.normal @ x == pytest.approx(prev.distance, abs=1e-12)
            assert nxt.normal @ x == pytest.approx(nxt.distance, abs=1e-12)
        assert np.allclose(nxt.inner, prev.outer)
    # projected radii: each segment covers rho_i measured in Phi_1
    t_hat = chain[0].outer - chain[0].inner
    t_hat /= np.linalg.norm(t_hat)
    radial = [(s.outer - chain[0].inner) @ t_hat for s in chain[:-1]]
    assert np.allclose(radial, np.cumsum(widths[:3]), atol=1e-12)
    # (3.41) and (3.42)-(3.44) for the third plane, as printed
    d1, r1, r2, p1, p2 = 4.0, widths[0], widths[1], angles[0], angles[1]
    d2 = segment_distance(d1, r1, p1)
    assert chain[1].distance == pytest.approx(d2, abs=1e-12)
    rho2p = r2 / np.sin(np.pi / 2 - p1) - (d1 * np.sin(p1) / np.sin(np.pi / 2 - p1) - r1) * np.sin(np.pi / 2 - p1)
    assert chain[2].distance == pytest.approx(segment_distance(d2, rho2p, p2), abs=1e-12)
    # normals turn by the bending angles
    for i, a in enumerate(angles):
        assert np.degrees(np.arccos(chain[i].normal @ chain[i + 1].normal)) == pytest.approx(np.degrees(a))


def test_chain_bad_inputs():
    with pytest.raises(InputError):
        segment_chain([1, 0, 0], 4, [1, 0, 0], [1.0], [0.1])  # outward parallel to the normal
    with pytest.raises(InputError):
        segment_chain([1, 0, 0], 4, [0, 1, 0], [1.0, 1.0, 1.0], [0.1])  # too many widths
    with pytest.raises(InputError):
        segment_chain([1, 0, 0], 4, [0, 1, 0], [-1.0], [0.1])
