"""Identifiability with different intrinsics (Rosenhahn (1999), section 4.5.1, K != K'): Table 1's motions again.

``calibrate(..., same_intrinsics=False)`` calibrates the first camera ``K`` (shared by the first image
of every pair); each pair's second image has its own ``K'``. One displacement gives ``F``'s seven
degrees of freedom for eight unknowns, so no single pair calibrates ``K``; three displacements do,
except the critical planar motions, which leave the same entry free as with one ``K``
(``benchmarks/bench_calib_peers.py`` prints the full table, ``docs/selfcalib.md``).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera.selfcalib.simulate import synthetic_pair
from invpose.camera.selfcalib import calibrate

K = np.array([[500.0, 0, 256], [0, 500, 256], [0, 0, 1]])
K2 = np.array([[620.0, 0, 240], [0, 610, 270], [0, 0, 1]])
ALL = {"k11", "k22", "k13", "k23"}

# (row, rotation axes, zero component of the centre displacement, displacements, undetermined in K)
ROWS = [
    (1, "y", "y", 3, {"k22"}),
    (2, "y", "x", 3, set()),
    (3, "x", "x", 3, {"k11"}),
    (7, "y", None, 1, ALL),
    (12, "zyx", None, 1, ALL),
    (13, "zyx", None, 3, set()),
]


def _motion(rng, axes, zero):
    ang = rng.uniform(8, 20, len(axes)) * rng.choice([-1, 1], len(axes))
    R = Rotation.from_euler(axes, ang, degrees=True).as_matrix()
    c = rng.uniform(0.3, 0.8, 3) * rng.choice([-1, 1], 3)
    if zero:
        c["xyz".index(zero)] = 0.0
    return R, -R @ c


@pytest.mark.parametrize("row", ROWS, ids=[f"row{r[0]}" for r in ROWS])
def test_first_camera_identifiability(row):
    num, axes, zero, n, undetermined = row
    rng = np.random.default_rng(300 + num)
    pairs = [synthetic_pair(K, *_motion(rng, axes, zero), 30, rng=rng, K2=K2) for _ in range(n)]
    c = calibrate(pairs, "pascal", (512, 512), same_intrinsics=False, ransac=False)
    # the critical motions' free entry is always named; with a K' of its own per pair the other
    # entries of a planar motion are weak too (standard deviations 17-63 px at the 0.5 px floor
    # against the 10 % threshold), so more may be named there
    assert undetermined <= set(c.undetermined) if undetermined else not c.undetermined
    assert c.degenerate == bool(undetermined)
    idx = {"k11": (0, 0), "k22": (1, 1), "k13": (0, 2), "k23": (1, 2)}
    for name, ij in idx.items():  # what is determined is exact (noise-free), K and not K'
        if name not in c.undetermined:
            assert abs(c.K[ij] - K[ij]) < 1e-5, name
    # (each K' is seen by one pair only and stays partly free: calibrate does not report it)
