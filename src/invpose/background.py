"""The background model for scanner volumes: a level from each volume's own histogram.

A scanner's field of view is a box that does not move with the object; its background (air, noise,
the table) has mass, and that mass dominates the moments of an object that fills a fraction of the
box. The model here removes it the way a user would expect, continuously: the density becomes
``max(v - level, 0)`` (:class:`invpose.density.Volume` ``background=``), so a voxel just above the level
weighs little and nothing jumps when the level moves a little (a binary threshold would throw the
intensities away and make the moments a step function of the level).

The level is estimated from a strided subsample of the volume (at most :data:`SAMPLE_VOXELS`
voxels, no full pass and no copy of the volume):

* ``"otsu"``: Otsu's threshold (Otsu (1979)) of the subsample's histogram (between-class variance maximum). It
  separates air from tissue in MRI and CT alike and scales with the intensities, so a volume and its
  intensity-scaled copy get the same weights up to that scale.
* ``"noise"``: the background noise ceiling: the histogram's lowest mode plus 3 of its half-widths
  (a Rician/Gaussian noise model); it keeps dark tissue but needs a visible background peak.

``"auto"`` is the larger of the two: Otsu where the object stands out of the background (MRI and CT
heads), the noise ceiling where Otsu's split falls inside the noise (a faint object in a wide, noisy
field of view); measured on ``benchmarks/bench_real.py`` and ``tests/objects3d/test_align_scans.py``, see
``docs/objects3d.md``. Otsu is a dozen lines of numpy here rather than a dependency on scikit-image
or SimpleITK, which are optional.

References
----------
.. [1] N. Otsu, "A threshold selection method from gray-level histograms", IEEE Transactions on Systems, Man,
   and Cybernetics 9(1), 62-66, 1979.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from . import _kernels
from .density import Volume
from .errors import InputError

#: Voxels in the strided subsample that the level is estimated from.
SAMPLE_VOXELS = 1 << 18
#: Histogram bins for the level estimate.
BINS = 1024
METHODS = ("otsu", "noise")


@dataclass(frozen=True)
class BackgroundModel:
    """A volume's background level and what it keeps.

    Attributes
    ----------
    level : float
        The density is ``max(v - level, 0)``.
    kept_fraction : float
        Fraction of the (subsampled, masked) voxels above the level.
    method : str
        ``"otsu"``, ``"noise"`` or ``"value"`` (a level given by the user).

    Examples
    --------
    >>> from invpose.background import BackgroundModel
    >>> BackgroundModel(12.5, 0.25, "value").as_dict()
    {'level': 12.5, 'kept_fraction': 0.25, 'method': 'value'}
    """

    level: float
    kept_fraction: float
    method: str

    def as_dict(self) -> dict[str, Any]:
        """``{"level", "kept_fraction", "method"}``: the JSON form of the CLI's ``inputs[].background``."""
        return {"level": self.level, "kept_fraction": self.kept_fraction, "method": self.method}


def subsample(data: Any, mask: np.ndarray | None = None, n_max: int = SAMPLE_VOXELS) -> np.ndarray:
    """A strided subsample (float64, 1-D) of at most about ``n_max`` voxels, inside ``mask`` if given.

    Parameters
    ----------
    data : ndarray (or sliceable array) of shape (I, J, K)
        The volume.
    mask : ndarray of bool, shape (I, J, K), optional
        Only voxels inside are kept.
    n_max : int
        About the most voxels returned.

    Returns
    -------
    ndarray of shape (N,), float64
        The finite values of every ``step``-th voxel along each axis.

    Examples
    --------
    >>> from invpose.background import subsample
    >>> s = subsample(np.ones((100, 100, 100)), n_max=1000)
    >>> s.ndim, s.size <= 1000 * 2, float(s.mean())
    (1, True, 1.0)
    """
    shape = np.array(data.shape)
    step = max(1, int(np.ceil((shape.prod() / n_max) ** (1 / 3))))
    sl = (slice(None, None, step),) * 3
    vals = np.array(data[sl], dtype=np.float64)  # a copy: never a view of the caller's volume
    if mask is not None:
        vals = vals[np.asarray(mask)[sl]]
    vals = vals.ravel()
    finite = np.isfinite(vals)
    return vals if finite.all() else vals[finite]


def _histogram(values: np.ndarray, lo: float, hi: float, bins: int, *, below: bool = True,
               above: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Counts and edges of ``bins`` equal bins on ``[lo, hi]`` (values outside are dropped), by bincount.
    ``below`` / ``above`` False: the caller knows no value lies below ``lo`` / above ``hi`` (no test)."""
    edges = np.linspace(lo, hi, bins + 1)
    kernel = _kernels.kernel("histogram", "bin_counts", 0.0)  # ~1.5 ms: never starts numba itself
    if kernel is not None and values.dtype == np.float64:
        return kernel(values, float(lo), float(hi), int(bins), bool(below), bool(above)), edges
    keep = (values >= lo) if below else None
    if above:
        keep = values <= hi if keep is None else keep & (values <= hi)
    inside = values if keep is None else values[keep]
    k = np.minimum(((inside - lo) * (bins / (hi - lo))).astype(np.int64), bins - 1)
    return np.bincount(k, minlength=bins), edges


def otsu_level(values: np.ndarray, bins: int = BINS) -> float:
    """Otsu's threshold: the histogram split that maximizes the between-class variance.

    Parameters
    ----------
    values : ndarray of shape (N,)
        The intensities (finite).
    bins : int
        Histogram bins on ``[min, max]``.

    Returns
    -------
    float
        A bin edge between the two classes (the minimum when all values are equal).

    References
    ----------
    .. [1] N. Otsu, "A threshold selection method from gray-level histograms", IEEE Transactions on Systems,
       Man, and Cybernetics 9(1), 62-66, 1979.

    Examples
    --------
    >>> from invpose.background import otsu_level
    >>> values = np.concatenate([np.zeros(1000), np.full(500, 100.0)])
    >>> 0.0 < otsu_level(values) < 100.0
    True
    """
    lo, hi = float(values.min()), float(values.max())
    if not hi > lo:
        return lo
    hist, edges = _histogram(values, lo, hi, bins, below=False, above=False)  # lo, hi: the min and max
    centres = 0.5 * (edges[:-1] + edges[1:])
    w0 = np.cumsum(hist).astype(float)
    w1 = w0[-1] - w0
    s0 = np.cumsum(hist * centres)
    mu0 = s0 / np.maximum(w0, 1)
    mu1 = (s0[-1] - s0) / np.maximum(w1, 1)
    between = w0 * w1 * (mu0 - mu1) ** 2
    k = int(np.argmax(between[:-1]))
    return float(edges[k + 1])


def upper_percentile(values: np.ndarray, q: float, stride: int = 16) -> float:
    """``np.percentile(values, q)`` (linear interpolation) for a high ``q``, without partitioning all values.

    The order statistics it interpolates lie above a threshold read from every ``stride``-th value (at
    a percentile below ``q``, lowered until it brackets them); only the values above it are
    partitioned. Falls back to ``np.percentile`` where no threshold brackets them.

    Parameters
    ----------
    values : ndarray of shape (N,)
        The values (finite).
    q : float
        Percentile, 0..100 (fastest near 100).
    stride : int
        Spacing of the values the threshold is read from.

    Returns
    -------
    float
        Equal to ``np.percentile(values, q)``.

    Examples
    --------
    >>> from invpose.background import upper_percentile
    >>> v = np.random.default_rng(1).normal(size=100_000)
    >>> upper_percentile(v, 99.9) == float(np.percentile(v, 99.9))
    True
    """
    n = values.size
    pos = q / 100.0 * (n - 1)
    k = int(np.floor(pos))
    if n < 16 * stride or k + 1 >= n:
        return float(np.percentile(values, q))
    coarse = np.sort(values[::stride])
    for margin in (3.0, 10.0, 30.0):  # a strided sample of structured data can be unrepresentative
        j = int(max(0.0, 100.0 - margin * (100.0 - q)) / 100.0 * (coarse.size - 1))
        cand = values[values >= coarse[j]]
        below = n - cand.size
        if below <= k and k + 1 - below < cand.size:
            a, b = np.partition(cand, [k - below, k + 1 - below])[[k - below, k + 1 - below]]
            t = pos - k
            return float(a + (b - a) * t if t < 0.5 else b - (b - a) * (1 - t))  # numpy's _lerp
    return float(np.percentile(values, q))


def noise_level(values: np.ndarray, bins: int = BINS, k: float = 3.0, otsu: float | None = None) -> float:
    """The background noise ceiling: the background's histogram mode plus ``k`` upper half-widths.

    The mode is the highest histogram bin below Otsu's threshold (the background class; pass it as
    ``otsu`` when known); its upper half-width is the distance from the mode to where the histogram
    first falls to half the mode's count. For Rayleigh (Rician background) noise of scale ``s`` the
    ceiling is ``~4.5 s``, for Gaussian noise about 0 ``~3.5 s``: a fraction ``~1e-4`` of the noise
    stays above it.

    Parameters
    ----------
    values : ndarray of shape (N,)
        The intensities (finite).
    bins : int
        Histogram bins.
    k : float
        Half-widths above the mode.
    otsu : float, optional
        Otsu's threshold of ``values`` (computed when None).

    Returns
    -------
    float
        The level above which a fraction of about 1e-4 of the background noise lies.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> vol = np.abs(rng.normal(0.0, 10.0, (32, 32, 32)))  # Rayleigh-like background noise
    >>> vol[8:24, 8:24, 8:24] += 200.0  # the object
    >>> from invpose.background import noise_level
    >>> 20.0 < noise_level(vol.ravel()) < 60.0  # above the noise, far below the object
    True
    """
    t = otsu_level(values, bins) if otsu is None else otsu
    lo, hi = float(values.min()), upper_percentile(values, 99.9)
    if not hi > lo:
        return t
    hist, edges = _histogram(values, lo, hi, bins, below=False)
    centres = 0.5 * (edges[:-1] + edges[1:])
    below = np.nonzero(centres <= t)[0]
    if below.size == 0:
        return t
    i = int(below[np.argmax(hist[below])])
    after = np.nonzero(hist[i:] <= hist[i] / 2.0)[0]
    j = i + (int(after[0]) if after.size else len(hist) - 1 - i)
    width = max(centres[j] - centres[i], edges[1] - edges[0])
    return float(centres[i] + k * width)


def estimate_background(data: Any, *, mask: np.ndarray | None = None, method: str = "auto") -> BackgroundModel:
    """Estimate a volume's background level from its own histogram.

    Parameters
    ----------
    data : ndarray (or sliceable array) of shape (I, J, K)
        The volume.
    mask : ndarray of bool, shape (I, J, K), optional
        Only voxels inside are used.
    method : {"auto", "otsu", "noise"}
        See the module docstring; ``"auto"`` is ``max(otsu, noise)``.

    Returns
    -------
    BackgroundModel
        The level, the fraction of voxels above it and the method.

    References
    ----------
    .. [1] N. Otsu, "A threshold selection method from gray-level histograms", IEEE Transactions on Systems,
       Man, and Cybernetics 9(1), 62-66, 1979.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> vol = np.abs(rng.normal(0.0, 10.0, (32, 32, 32)))  # Rayleigh-like background noise
    >>> vol[8:24, 8:24, 8:24] += 200.0  # the object
    >>> from invpose.background import estimate_background
    >>> model = estimate_background(vol)
    >>> model.method, 20.0 < model.level < 200.0
    ('auto', True)
    """
    name = method
    if name not in ("auto", *METHODS):
        raise InputError(f"unknown background method {method!r}: use auto, otsu or noise")
    vals = subsample(data, mask)
    if vals.size == 0:
        raise InputError("the volume has no finite voxel to estimate a background from")
    if name == "otsu":
        level = otsu_level(vals)
    elif name == "noise":
        level = noise_level(vals)
    else:  # auto: Otsu, raised to the noise ceiling where the object is faint against its noise
        t = otsu_level(vals)
        level = max(t, noise_level(vals, otsu=t))
    return BackgroundModel(level, int(np.count_nonzero(vals > level)) / vals.size, name)


def parse_background(spec: Any) -> list[Any]:
    """``"auto"``, ``"none"``, ``None``, a number, or ``"VALUE_A,VALUE_B"`` -> one spec per input.

    Parameters
    ----------
    spec : str, float or None
        As the CLI's ``--background``.

    Returns
    -------
    list
        One or two items (inputs A and B), each ``"auto"``, ``None``, a method name or a float.

    Examples
    --------
    >>> from invpose.background import parse_background
    >>> parse_background("auto"), parse_background("none"), parse_background("5,otsu")
    (['auto'], [None], [5.0, 'otsu'])
    """
    if spec is None or isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return [None if spec is None else float(spec)]
    if not isinstance(spec, str):
        raise InputError(f"background must be 'auto', 'none', a number or 'A,B', got {spec!r}")
    out: list[Any] = []
    for part in spec.split(","):
        p = part.strip().lower()
        if p in ("auto", *METHODS):
            out.append(p)
        elif p in ("none", "off", ""):
            out.append(None)
        else:
            try:
                v = float(p)
            except ValueError:
                raise InputError(f"background must be auto, none, otsu, noise or a number, got {part!r}") from None
            if not np.isfinite(v):
                raise InputError(f"the background level must be finite, got {part!r}")
            out.append(v)
    if len(out) > 2:
        raise InputError(f"background takes one value or two (A,B), got {spec!r}")
    return out


def with_background(
    vol: Volume, background: Any = "default", mask: Any = None
) -> tuple[Volume, BackgroundModel | None]:
    """The volume seen through a background model and/or a mask.

    Parameters
    ----------
    vol : Volume
        The volume.
    background : "default", "auto", "otsu", "noise", None or float
        ``"default"``: ``"auto"`` for a scanner volume (``vol.scan``), ``None`` for a computed array;
        ``None``: the raw values; a float: that level.
    mask : ndarray of shape (I, J, K), optional
        Binary mask on the volume's grid (non-zero = inside).

    Returns
    -------
    volume : Volume
        ``vol`` with the level and the mask set (``vol`` itself when neither applies).
    model : BackgroundModel or None
        The level used; None for raw values.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> vol = np.abs(rng.normal(0.0, 10.0, (32, 32, 32)))  # Rayleigh-like background noise
    >>> vol[8:24, 8:24, 8:24] += 200.0  # the object
    >>> from invpose.background import with_background
    >>> seen, model = with_background(invpose.as_density(vol), "auto")
    >>> float(seen.background) == model.level, model.kept_fraction < 0.2
    (True, True)
    """
    if isinstance(background, str) and background == "default":
        if vol.background is not None:  # already seen through a level: keep it
            background = vol.background
        else:
            background = "auto" if vol.scan else None
    if mask is not None:
        m = np.asarray(mask)
        if m.shape != vol.shape:
            raise InputError(
                f"the mask has shape {m.shape} but its volume {vol.shape}: a mask must be on its volume's grid"
            )
        mask = m != 0
        if not mask.any():
            raise InputError("the mask is empty (no voxel inside)")
    elif vol.mask is not None:
        mask = vol.mask
    model = None
    if isinstance(background, str):
        model = estimate_background(vol.data, mask=mask, method=background)
    elif background is not None:
        lv = float(background)
        if not np.isfinite(lv):
            raise InputError(f"the background level must be a finite number, got {background}")
        vals = subsample(vol.data, mask)
        model = BackgroundModel(lv, float(np.mean(vals > lv)) if vals.size else 0.0, "value")
        if mask is None and isinstance(vol.data, np.ndarray) and not float(np.max(vol.data)) > lv:
            raise InputError(f"the foreground is empty: no voxel is above the background level {lv:.6g}")
    if model is None and mask is None:
        return vol, None
    # raw values already checked when vol was built: no second pass over them (a mask is checked)
    trusted = mask is None and not vol.values_pending
    new = replace(vol, background=None if model is None else model.level, mask=mask, notes=(),
                  check_values=not trusted)
    return new, model
