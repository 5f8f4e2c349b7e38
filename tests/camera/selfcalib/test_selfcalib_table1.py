"""The thesis' Table 1 (Rosenhahn (1999), section 5.1): which motions determine which k_ij.

Rows are three displacements of one kind (1-5) or a single one (6-12, "translation along all axes").
Two readings are checked:

* the thesis' own setting (section 5.1 uses section 4.5.1: the first camera's epipole only, and its
  ``t`` is the displacement of the camera centre, eq. 4.122): rows 1-3 come out exactly as printed
  (R_y, t_y = 0 leaves k22 undetermined; R_y, t_x = 0 and R_x, t_x = 0 leave k11), row 5 (t_z = 0:
  epipoles at infinity, section 4.4.2) leaves three of the four free (the thesis: all four); one epipole can never fix
  four unknowns,
  so single motions (rows 6-12) need the second epipole (same K), which then determines everything
  as printed;
* the reported answer (same K, both epipoles, then the maximum-likelihood refinement): planar
  motions (rows 1 and 3) are critical and name the free parameter, every other row is determined.
  Row 4 is printed with k11 missing; here it is determined by the ML step (and by the Pascal
  equations with both epipoles): a deviation from the thesis, which also prints row 2 as critical.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera.selfcalib.simulate import synthetic_pair
from invpose.camera.selfcalib import calibrate

K = np.array([[500.0, 0, 256], [0, 500, 256], [0, 0, 1]])

# (axes, zero component of the displacement, number of displacements, undetermined with one
#  epipole (4.5.1), undetermined in the final ML answer)
TABLE1 = [
    (1, "y", "y", 3, {"k22"}, {"k22"}),
    (2, "y", "x", 3, {"k11"}, set()),
    (3, "x", "x", 3, {"k11"}, {"k11"}),
    (5, "xyz", "z", 1, "three of four", set()),
    (7, "y", None, 1, None, set()),
    (9, "xy", None, 1, None, set()),
    (12, "zyx", None, 1, None, set()),
]


def _motion(rng, axes, zero):
    ang = rng.uniform(8, 20, len(axes)) * rng.choice([-1, 1], len(axes))
    R = Rotation.from_euler(axes, ang, degrees=True).as_matrix()
    c = rng.uniform(0.3, 0.8, 3) * rng.choice([-1, 1], 3)  # camera-2 centre in camera-1 coordinates
    if zero:
        c["xyz".index(zero)] = 0.0
    return R, -R @ c  # X2 = R X1 + t with t = -R c


@pytest.mark.parametrize("row", TABLE1, ids=[f"row{r[0]}" for r in TABLE1])
def test_table1(row):
    num, axes, zero, n, und_one_epipole, und_final = row
    rng = np.random.default_rng(100 + num)
    pairs = [synthetic_pair(K, *_motion(rng, axes, zero), 30, rng=rng) for _ in range(n)]
    if und_one_epipole is not None:
        c1 = calibrate(pairs, "pascal", (512, 512), same_intrinsics=False, refine=False)
        if num == 5:  # epipole at infinity: one equation left, three of the four entries free
            assert len(c1.method_undetermined) >= 3
        else:
            assert set(c1.method_undetermined) == und_one_epipole
    c = calibrate(pairs, "pascal", (512, 512))
    assert set(c.undetermined) == und_final
    assert c.degenerate == bool(und_final)
    if und_final:
        assert all(name in c.reason for name in und_final)
    # whatever is determined is exact (noise-free data)
    idx = {"k11": (0, 0), "k22": (1, 1), "k13": (0, 2), "k23": (1, 2)}
    for name, ij in idx.items():
        if name not in und_final:
            assert abs(c.K[ij] - K[ij]) < 1e-6, name


def test_single_motion_one_epipole_is_undetermined(rng):
    """With different K, K' one displacement gives two equations for four unknowns."""
    pair = synthetic_pair(K, *_motion(rng, "y", None), 30, rng=rng)
    c = calibrate([pair], "pascal", (512, 512), same_intrinsics=False, refine=False)
    assert c.degenerate and len(c.method_undetermined) >= 2
