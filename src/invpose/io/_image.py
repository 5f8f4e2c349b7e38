"""2-D image files (private helper of :func:`invpose.io.load_image`): the raw pixel arrays, as stored.

Each reader refuses an image above the pixel limit from its header, before decoding; the gray / colour
conversion is :func:`invpose.io.load_image`'s.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from .._files import check_pixels
from ._base import real_array
from ..errors import InputError

# Rec. 709 luma, as skimage.color.rgb2gray
_LUMA = np.array([0.2125, 0.7154, 0.0721])


def read_tiff_image(p: Path) -> np.ndarray:
    """One ``.tif`` / ``.tiff`` page (tifffile), squeezed: (H, W) or (H, W, C)."""
    import tifffile

    with tifffile.TiffFile(p) as tif:
        shape = tif.series[0].shape if tif.series else (0, 0)
    check_pixels(int(np.prod(shape[:-1])) if len(shape) > 1 else 1, shape[-1] if shape else 0)
    return np.squeeze(tifffile.imread(p))


def read_image(p: Path) -> np.ndarray:
    """``.png``, ``.jpg``/``.jpeg``, ``.bmp`` (imageio; the size from Pillow's header first)."""
    import imageio.v3 as iio
    from PIL import Image

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # PIL's DecompressionBombWarning: our own limit decides
        old, Image.MAX_IMAGE_PIXELS = Image.MAX_IMAGE_PIXELS, None
        try:
            with Image.open(p) as im:
                w, h = im.size
        finally:
            Image.MAX_IMAGE_PIXELS = old
    check_pixels(w, h)
    return np.asarray(iio.imread(p))


def as_gray(img: np.ndarray, *, colour: bool = False) -> np.ndarray:
    """A stored image (H, W), (H, W, 2|3|4) as float64 gray (H, W): Rec. 709 luma ``0.2125 R + 0.7154 G +
    0.0721 B`` (:func:`skimage.color.rgb2gray`'s weights), alpha dropped; ``colour``: (H, W, C) kept."""
    img = real_array(img, "the image")
    keep = colour and img.ndim == 3 and img.shape[-1] in (2, 3, 4)  # (H, W, C) as stored
    if not keep and img.ndim == 3 and img.shape[-1] in (3, 4):
        img = img[..., :3].astype(float) @ _LUMA
    elif not keep and img.ndim == 3 and img.shape[-1] == 2:  # gray + alpha
        img = img[..., 0]
    if img.ndim != 2 and not keep:
        raise InputError(f"expected a 2-D gray or colour image, got an array of shape {img.shape}")
    if img.size == 0:
        raise InputError("the image is empty")
    out = np.asarray(img, dtype=np.float64)
    if not np.isfinite(out).all():
        raise InputError("the image contains NaN or infinite values")
    return out
