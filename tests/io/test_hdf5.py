"""HDF5 transform files are walked with h5py, then read in a child process that is ended when it does
not answer (libhdf5 loops without end on some damaged files, in C, where no signal reaches it)."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from invpose.errors import InputError
from invpose.io import _hdf5

pytest.importorskip("h5py")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_read_that_never_returns_is_ended(tmp_path, monkeypatch):
    """A FIFO blocks h5py's open for ever in the child (the stand-in for libhdf5's endless loop)."""
    os.mkfifo(tmp_path / "never.h5")
    monkeypatch.setattr(_hdf5, "HDF5_SECONDS", 2.0)
    started = time.perf_counter()
    with pytest.raises(InputError, match="did not finish in 2 s"):
        _hdf5.in_child(open, tmp_path / "never.h5")
    assert time.perf_counter() - started < 20


def test_damaged_and_good_hdf5_transforms(tmp_path):
    pytest.importorskip("SimpleITK")
    from invpose.io import read_transform
    from invpose.io._transforms import write_transform

    M = np.eye(4)
    M[:3, 3] = [1.0, -2.0, 3.0]
    for name in ("t.h5", "t.x5"):
        good = write_transform(tmp_path / name, M)
        np.testing.assert_allclose(read_transform(good), M, atol=1e-12)
        data = good.read_bytes()
        (tmp_path / f"cut-{name}").write_bytes(data[:len(data) // 2])
        with pytest.raises(InputError) as e:
            read_transform(tmp_path / f"cut-{name}")
        assert "\n" not in str(e.value)
