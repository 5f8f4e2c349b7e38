"""The two clouds of ``refine="icp"`` at three densities, and what noise does to them.

:class:`Levels` holds what :func:`~invpose.objects3d._clouds.finish_by_icp` works on: all the points
(the last ICP), :data:`MEDIUM` of them (the best candidates refined, the ambiguity, the overlap) and
:data:`COARSE` (the screening and the first ICP steps), the scale of the pair, and the noise: a noisy
scan against a clean surface is smoothed before anything else (:data:`ALONE_PASSES`); two noisy clouds
are smoothed alike for the last ICP (:data:`SMOOTHING_PASSES`). ``docs/clouds.md`` has the
measurements behind each number.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._accel import column_bounds, column_mean
from .icp import FINE_NEIGHBOURS, Cloud

#: Points of the coarse subsample on which the candidates are scored (800: on 72 held-out 50% crops
#: 63 right and 9 exit 3 against 65 and 6, ``docs/clouds.md``).
COARSE = 1000

#: Points of the medium subsample on which the best distinct candidates are refined and compared.
MEDIUM = 5000

#: Both clouds are noisy when their :meth:`~invpose.objects3d.icp.Cloud.thickness` exceeds this (clean
#: samplings 0.07-0.36, noise of 0.5-1% of the diagonal 0.61-0.74, ``docs/clouds.md``).
NOISY = 0.5

#: Smoothing of two noisy clouds before the last ICP: each point replaced by the mean of its
#: :data:`SMOOTHING` nearest, :data:`SMOOTHING_PASSES` times over the same neighbours. The same smoothing of
#: two samplings of one surface leaves them the same surface, thinner. On the benchmark's 12 noisy pairs
#: the median error fell from 0.125 to 0.077 deg with 0.5% noise and from 0.33 to 0.18 deg with 1%
#: (60 neighbours once: 0.066 and 0.18 deg at 0.2 s more per pair; 20 twice: 0.091 and 0.20).
SMOOTHING = 30
SMOOTHING_PASSES = 2

#: A noisy cloud against a clean one (a scan against a model's surface) is smoothed alone, once, before
#: the search (:class:`Levels`): its shrinkage has no match on the other side, so a second pass adds more
#: bias than it removes noise. Smoothed for the last ICP only (measured first), on 18 pairs (bunny, rabbit,
#: pial; clean samples against samples with 0.5 or 1% noise, 20k points a side, ``docs/clouds.md``) the
#: median error fell from 0.19 to 0.041 deg at 0.5% noise and from 0.37 to 0.098 deg at 1% (two passes:
#: 0.075 and 0.11; the clean side's covariances from 20 neighbours: 0.052 and 0.074; 45 or 60 neighbours
#: instead of :data:`SMOOTHING`'s 30: 0.052-0.089 and 0.11); on the benchmark's 12 "scan noise" pairs
#: 0.22 -> 0.073 and 0.33 -> 0.23 deg. Smoothed before the search as well: 0.060 and 0.18 there, 60 held-out
#: such pairs 0.072 and 0.17 deg (0.080 and 0.16 smoothed for the last ICP only), and on 54 scans cut,
#: noisy and with outliers at once (``benchmarks/bench_scan_combos.py``'s cases) no wrong pose against two
#: (45 and 9.6 deg with exit 0: wrong basins of the search on the raw scan).
ALONE_PASSES = 1

#: ... only where it has at least this many points: 30 neighbours are a wide kernel on a sparse cloud,
#: whose thickness is the surface's own curvature (clean pial samples read 0.57 at 2000 points, 0.47 at
#: 5000, 0.40 at 10000, 0.25 at 20000). Smoothed alone, the benchmark's pial decimated to 2000 points went
#: from 0.014 to 1.9-4.2 deg; noisy scans of 5000 points from 0.21 to 0.25 deg at 0.5% noise (the pial up
#: to 1.3 deg) though from 0.83 to 0.33 at 1%.
ALONE_MIN = 10000


@dataclass(frozen=True)
class Levels:
    """The two clouds at the finish's three densities (a's first), and their scales.

    Attributes
    ----------
    full : tuple of two Cloud
        All the points the finish uses (:data:`~invpose.objects3d.icp.SAMPLES`), covariances from
        :data:`~invpose.objects3d.icp.FINE_NEIGHBOURS`: the last ICP. A noisy cloud against a clean one
        smoothed (:data:`ALONE_PASSES`), for the search and the last ICP alike.
    medium : tuple of two Cloud
        :data:`MEDIUM` of them: the best candidates refined, the ambiguity and the overlap.
    coarse : tuple of two Cloud
        :data:`COARSE` of the medium ones: the screening and the first ICP steps.
    diag : float
        The bounding-box diagonal of both clouds, b's centroid on a's.
    spacing : float
        The larger of the medium clouds' sampling distances.
    noisy : bool
        Both clouds noisy (:data:`NOISY`): smoothed alike for the last ICP.
    raw : tuple of two Cloud
        The full clouds as given (the uncertainty is calibrated on them).
    """

    full: tuple[Cloud, Cloud]
    medium: tuple[Cloud, Cloud]
    coarse: tuple[Cloud, Cloud]
    diag: float
    spacing: float
    noisy: bool
    raw: tuple[Cloud, Cloud]

    @classmethod
    def of(cls, fa: Cloud, fb: Cloud) -> Levels:
        """The levels of two prepared clouds (the subsamples a fixed random choice), a noisy one of at
        least :data:`ALONE_MIN` points against a clean one smoothed first."""
        raw, noisy = (fa, fb), (fa.thickness() > NOISY, fb.thickness() > NOISY)
        if sum(noisy) == 1:
            fa, fb = (c.smoothed(SMOOTHING, ALONE_PASSES, FINE_NEIGHBOURS) if n and len(c) >= ALONE_MIN else c
                      for c, n in zip(raw, noisy))
        shift = column_mean(fa.points) - column_mean(fb.points)
        (lo_a, hi_a), (lo_b, hi_b) = column_bounds(fa.points), column_bounds(fb.points)
        diag = float(np.linalg.norm(np.maximum(hi_a, hi_b + shift) - np.minimum(lo_a, lo_b + shift)))
        ma, mb = subsample(fa, MEDIUM), subsample(fb, MEDIUM)
        return cls((fa, fb), (ma, mb), (subsample(ma, COARSE), subsample(mb, COARSE)), diag,
                   max(ma.spacing(), mb.spacing()), all(noisy), raw)

    @property
    def smoothed(self) -> tuple[str, ...]:
        """The clouds smoothed in :attr:`full` (``("b",)``: a noisy scan b against a clean a)."""
        return tuple(k for k, c, f in zip("ab", self.raw, self.full) if f is not c)


def subsample(c: Cloud, n: int) -> Cloud:
    """A fixed random ``n`` of a cloud's points (the cloud itself where it has no more)."""
    return c if len(c) <= n else Cloud(c.sample(n), c.engine, ordered=True)
