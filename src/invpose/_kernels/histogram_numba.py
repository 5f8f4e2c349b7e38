"""The numba kernel of :func:`invpose.background._histogram` (imported only when numba is installed,
extra ``[fast]``): the counts of equal bins in one pass over the values, with the numpy path's
arithmetic (bin ``min(int((v - lo) * (bins / (hi - lo))), bins - 1)`` for ``lo <= v <= hi``), so the
counts are the same; numpy needs four temporaries (the range test, the kept values, their bin
indices, ``bincount``) for a 256K-value subsample twice per volume.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["bin_counts"]


def _bin_counts(values, lo, hi, bins, below, above):  # pragma: no cover - compiled by numba
    counts = np.zeros(bins, np.int64)
    scale = bins / (hi - lo)
    for v in values:
        if (below and not v >= lo) or (above and not v <= hi):
            continue
        k = int((v - lo) * scale)
        counts[min(k, bins - 1)] += 1
    return counts


try:
    #: ``bin_counts(values, lo, hi, bins, below, above) -> counts``: see :func:`_bin_counts`
    bin_counts = numba.njit(cache=True, nogil=True, error_model="numpy")(_bin_counts)
except RuntimeError:  # pragma: no cover - no writable cache location: compile in each process
    bin_counts = numba.njit(nogil=True, error_model="numpy")(_bin_counts)
