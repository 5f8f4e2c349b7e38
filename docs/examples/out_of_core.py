"""Worked example: moments of a volume that is read chunk by chunk (dask), equal to the in-memory
result (docs/scale.md). Writes a .npy file slab by slab, never holding it whole.
"""

import numpy as np

import invpose
from invpose import io

n = 96
with open("big.npy", "wb") as f:                             # a .npy written slab by slab
    np.lib.format.write_array_header_1_0(f, {"descr": "<f4", "fortran_order": False, "shape": (n, n, n)})
    x = np.arange(n) - 40.0
    for i in range(n):
        slab = np.exp(-(x[i] ** 2 / 300 + x[:, None] ** 2 / 150 + (x[None, :] + 10) ** 2 / 80))
        f.write(slab.astype(np.float32).tobytes())

io.LAZY_CHUNK_BYTES = 1 << 20                # 1 MiB chunks for the demo (default 8 MiB)
vol = io.load("big.npy", lazy=True)          # data: a dask array; files > io.LAZY_BYTES are lazy by default
print(type(vol.data).__name__, "of", vol.data.numblocks, "chunks")
assert vol.data.numblocks[0] > 1
M_lazy = invpose.geometric_moments(vol, order=4)             # chunk by chunk, each with its own offset
M_mem = invpose.geometric_moments(np.load("big.npy").astype(np.float64), order=4)
assert np.abs(M_lazy - M_mem).max() <= 1e-12 * np.abs(M_mem).max()

# Any dask array works, with any chunking, and with whatever scheduler is active.
import dask.array as da  # noqa: E402 (the example introduces dask here)

d = da.from_array(np.load("big.npy"), chunks=(17, 40, 33))
assert np.abs(invpose.geometric_moments(d, order=4) - M_mem).max() <= 1e-12 * np.abs(M_mem).max()
print("pose of the lazy volume:", invpose.pose(vol).method)
