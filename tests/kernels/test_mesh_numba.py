"""The numba kernel of the mesh moment sums against the numpy path (``INVPOSE_NO_NUMBA=1``)."""

from __future__ import annotations

import numpy as np
import pytest

from invpose import _kernels
from invpose.moments import _volume

pytestmark = pytest.mark.skipif(_volume._compiled_kernel() is None, reason="numba not installed")


def _close(a, b, rtol):
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * np.abs(b).max())


@pytest.mark.parametrize("mode", ["solid", "surface"])
def test_mesh_kernel_equals_the_numpy_path(mode, monkeypatch):
    from invpose.datasets import sample_mesh

    from invpose.moments import _mesh

    mesh = sample_mesh()
    v = np.asarray(mesh.vertices) + [0.3, -0.2, 0.1]
    f = np.asarray(mesh.faces)[:-5]  # not a multiple of the lanes: a padded last step
    fast = _mesh.mesh_moment_sums(v, f, mode, 12)
    monkeypatch.setenv("INVPOSE_NO_NUMBA", "1")
    _kernels._entry.cache_clear()
    try:
        slow = _mesh.mesh_moment_sums(v, f, mode, 12)
    finally:
        monkeypatch.delenv("INVPOSE_NO_NUMBA")
        _kernels._entry.cache_clear()
    _close(fast, slow, 1e-12)
