"""Pixel statistics and morphology for the background model of :mod:`invpose.camera._region`.

The image measurements behind :func:`invpose.camera.estimate_region_model` (see the notes in
``_region``): the border ring, the one-sided noise estimate ``sqrt(2 pi) E[max(x - b, 0)]``, the
quantization step and top value of integer data, the Gaussian smoothing (sd 2 px) and the support's
morphology (pieces of >= 9 pixels, closed, holes filled, dilated by one pixel), the invariant measure
``r^-3`` (Kanatani (1987), eq. (5.12)) and weighted quantiles under it.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

#: Connected pieces above the threshold smaller than this many pixels are noise.
_MIN_PIECE = 9
#: Standard deviation (pixels) of the Gaussian that smooths the image for the support decision.
_SMOOTH = 2.0


def _support(above: np.ndarray) -> np.ndarray:
    """Pieces of >= 9 pixels, closed, holes filled, dilated by one pixel (within their bounding box)."""
    lab, n = ndimage.label(above)
    if n:
        sizes = np.bincount(lab.ravel())
        sizes[0] = 0
        if sizes.max() >= _MIN_PIECE:
            above = (sizes >= _MIN_PIECE)[lab]
    out = np.zeros(above.shape, dtype=bool)
    rows, cols = np.flatnonzero(above.any(axis=1)), np.flatnonzero(above.any(axis=0))
    if rows.size == 0:
        return out
    pad = 4
    r0, r1 = max(rows[0] - pad, 0), min(rows[-1] + pad + 1, above.shape[0])
    c0, c1 = max(cols[0] - pad, 0), min(cols[-1] + pad + 1, above.shape[1])
    crop = np.pad(above[r0:r1, c0:c1], pad)  # room for the closing and the dilation at the image edge
    cross = ndimage.generate_binary_structure(2, 1)
    solid = ndimage.binary_fill_holes(ndimage.binary_closing(crop, cross, iterations=2) | crop)
    grown = ndimage.binary_dilation(solid, cross, iterations=1)[pad:-pad, pad:-pad]
    out[r0:r1, c0:c1] = grown
    return out


def _smooth(img: np.ndarray) -> np.ndarray:
    return ndimage.gaussian_filter(img, _SMOOTH, mode="nearest")


def _upper_sd(dev: np.ndarray) -> float:
    """``sqrt(2 pi) E[max(dev, 0)]``: the sd of a normal deviation, from its upper half only; the top
    1% is left out (a few region pixels in the ring are not noise)."""
    top = max(float(np.quantile(dev, 0.99)), 0.0)
    return float(np.sqrt(2 * np.pi) * np.mean(np.clip(dev, 0.0, top)))


def _border_ring(img: np.ndarray, width: int) -> np.ndarray:
    H, W = img.shape
    w = max(1, min(width, H // 4, W // 4))
    return np.concatenate([img[:w].ravel(), img[-w:].ravel(), img[w:-w, :w].ravel(), img[w:-w, -w:].ravel()])


def _integer_top(img: np.ndarray) -> tuple[float, float | None]:
    """(quantization step, top value): (1, 255 or 65535) for integer-valued data, (0, None) otherwise."""
    sample = img.ravel()[:: max(1, img.size // 20000)]
    if not np.all(sample == np.round(sample)):
        return 0.0, None
    vmax = float(img.max())
    return 1.0, (255.0 if vmax <= 255 else 65535.0 if vmax <= 65535 else None)


def _rho(shape: tuple[int, int], focal: float, pp: tuple[float, float] | None) -> np.ndarray:
    """Invariant measure r^-3 (Kanatani (1987), eq. (5.12)) at the pixel centres, shape (H, W)."""
    H, W = shape
    cx, cy = ((W - 1) / 2.0, (H - 1) / 2.0) if pp is None else pp
    x = np.arange(W) - cx
    y = np.arange(H)[:, None] - cy
    return (x * x + y * y + focal * focal) ** -1.5


def _quantiles(u: np.ndarray, w: np.ndarray, p: np.ndarray) -> np.ndarray:
    order = np.argsort(u)
    cdf = np.cumsum(w[order])
    return np.interp(p * cdf[-1], cdf, u[order])
