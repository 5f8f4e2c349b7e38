"""Image warps: projective and affine maps with nearest-neighbour or bilinear interpolation.

Conventions (``docs/camera.md``): x to the right (array axis 1), y down (axis 0), pixel centres at
integer coordinates, so pixel ``(i, j)`` covers the square ``[j - 1/2, j + 1/2] x [i - 1/2, i + 1/2]``.
A warp is given by the *forward* map from input to output pixels (like ``cv2.warpPerspective``
without ``WARP_INVERSE_MAP``); every output pixel centre ``p'`` is pulled from the input at
``H^-1 p'``.

Interpolation (the lecture notes "Die Gruppe der affinen Abbildungen", n.d., section "Interpolation"; see
``docs/references.md``): nearest neighbour takes the pixel whose square contains the sample
(``floor(x + 1/2)``, halves rounded up); bilinear is the lecture notes' formula
``x_a + eps (x_b - x_a) + eta (x_c - x_a) + eps eta (x_a - x_b - x_c + x_d)`` in float64, with no
rounding of the sample position (OpenCV's ``INTER_LINEAR`` rounds it to 1/32 pixel, see
``benchmarks/bench_camera.py``).

Boundary handling: a sample is *valid* when it lies in the input's pixel area
``[-1/2, W - 1/2] x [-1/2, H - 1/2]`` and, for a projective map, its homogeneous coordinate is
positive (a point behind the camera or beyond the horizon is not seen); invalid samples get ``fill``.
Inside the pixel area bilinear interpolation replicates the edge pixels for the outer half-pixel ring.

Speed: :func:`warp_projective` runs one pixel loop (:mod:`._warp_kernel`): a numba kernel
when numba is installed (extra ``[fast]``; tiled, one thread per core, within 2x of
``cv2.warpPerspective`` on a 2048^2 float32 image, ``benchmarks/bench_warp.py``), else
the same arithmetic in numpy, band by band. Colour images keep their channels. :func:`sample` (scattered
points) uses scipy: ``map_coordinates(order=1, mode="nearest", prefilter=False)`` is
exactly that bilinear formula with edge replication. It is not used for the validity rule: its
``mode="constant"`` drops the outer half-pixel ring (samples beyond ``[0, W-1]`` get ``cval``) and
``"grid-constant"`` blends edge pixels with ``cval``; neither matches the pixel-area convention, so
the mask is computed here.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from scipy import ndimage

from ..errors import InputError
from . import _warp_kernel

__all__ = ["sample", "warp_projective", "warp_affine"]

Interp = Literal["nearest", "bilinear"]


def _check(image: np.ndarray) -> np.ndarray:
    img = np.asarray(image)
    if img.ndim not in (2, 3) or img.shape[0] == 0 or img.shape[1] == 0:
        raise InputError(f"image must have shape (H, W) or (H, W, C), got {img.shape}")
    if not np.issubdtype(img.dtype, np.number) and img.dtype != bool:
        raise InputError(f"image must be numeric, got dtype {img.dtype}")
    return img


def sample(
    image: np.ndarray, x: np.ndarray, y: np.ndarray, *, interp: Interp = "bilinear", fill: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Sample ``image`` at points ``(x, y)`` (any equal shapes).

    Nearest neighbour or the bilinear formula of the lecture notes ("Interpolation"), edge pixels
    replicated inside the pixel area (module docstring).

    Parameters
    ----------
    image : ndarray of shape (H, W) or (H, W, C)
        Gray or colour image.
    x, y : ndarray
        Sample positions in input pixels (x along axis 1, y along axis 0).
    interp : {"nearest", "bilinear"}
        Interpolation.
    fill : float
        Value of invalid samples (outside the pixel area or non-finite positions).

    Returns
    -------
    values : ndarray of shape x.shape (+ (C,)), float64
        The sampled values (``fill`` where invalid).
    valid : ndarray of bool, shape x.shape
        Whether each sample lies in the pixel area.

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Interpolation".

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging import sample
    >>> image = np.array([[0.0, 1.0], [2.0, 3.0]])
    >>> values, valid = sample(image, np.array([0.5, 5.0]), np.array([0.5, 0.0]))
    >>> values.tolist(), valid.tolist()  # bilinear at the centre; (5, 0) is outside
    ([1.5, 0.0], [True, False])
    """
    img = _check(image)
    H, W = img.shape[:2]
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    with np.errstate(invalid="ignore"):
        valid = (x >= -0.5) & (x <= W - 0.5) & (y >= -0.5) & (y <= H - 0.5)
    xs = np.where(valid, x, 0.0)
    ys = np.where(valid, y, 0.0)
    chans = img[..., None] if img.ndim == 2 else img
    out = np.empty(x.shape + (chans.shape[2],))
    if interp == "nearest":
        j = np.minimum(np.floor(xs + 0.5).astype(np.intp), W - 1)
        i = np.minimum(np.floor(ys + 0.5).astype(np.intp), H - 1)
        out[...] = chans[i, j].astype(float)
    elif interp == "bilinear":
        coords = np.stack([ys.ravel(), xs.ravel()])
        for c in range(chans.shape[2]):
            band = np.ascontiguousarray(chans[..., c], dtype=float)
            out[..., c] = ndimage.map_coordinates(band, coords, order=1, mode="nearest", prefilter=False).reshape(
                x.shape
            )
    else:
        raise InputError(f"interp must be 'nearest' or 'bilinear', got {interp!r}")
    out[~valid] = fill
    return (out[..., 0] if img.ndim == 2 else out), valid


def warp_projective(
    image: np.ndarray,
    H: np.ndarray,
    output_shape: tuple[int, int] | None = None,
    *,
    interp: Interp = "bilinear",
    fill: float = 0.0,
    return_mask: bool = False,
):
    """Warp by the homography ``H`` (3, 3) that maps input pixels to output pixels.

    Interpolation as in the lecture notes ("Interpolation"), see :func:`sample`.

    Output pixel ``p' = (x', y', 1)`` takes the input value at ``q = H^-1 p'`` (dehomogenised); the
    sample is invalid (``fill``) when ``q_3 <= 0`` or it falls outside the input's pixel area.

    Parameters
    ----------
    image : ndarray of shape (H, W) or (H, W, C)
        Gray or colour image.
    H : ndarray of shape (3, 3)
        Forward map, input -> output, homogeneous pixel coordinates.
    output_shape : (H_out, W_out), optional
        Default: the input's (H, W).
    interp : {"nearest", "bilinear"}
        Interpolation, see :func:`sample`.
    fill : float
        Value of output pixels whose sample is invalid.
    return_mask : bool
        Also return the boolean validity mask (H_out, W_out).

    Returns
    -------
    ndarray of shape output_shape (+ (C,)), float64 [, mask]
        A colour input (H, W, C) gives (H_out, W_out, C): every channel is warped.

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Interpolation".

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging import warp_projective
    >>> image = np.arange(12.0).reshape(3, 4)
    >>> shift = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])  # one pixel to the right
    >>> out, mask = warp_projective(image, shift, interp="nearest", return_mask=True)
    >>> out[0].tolist(), mask[0].tolist()
    ([0.0, 0.0, 1.0, 2.0], [False, True, True, True])
    """
    img = _check(image)
    Hm = np.asarray(H, dtype=float)
    if Hm.shape != (3, 3) or not np.all(np.isfinite(Hm)):
        raise InputError("homography must be a finite (3, 3) matrix")
    try:
        Hinv = np.linalg.inv(Hm)
    except np.linalg.LinAlgError:
        raise InputError("homography is singular") from None
    if interp not in ("nearest", "bilinear"):
        raise InputError(f"interp must be 'nearest' or 'bilinear', got {interp!r}")
    ho, wo = img.shape[:2] if output_shape is None else (int(output_shape[0]), int(output_shape[1]))
    if ho < 0 or wo < 0:
        raise InputError(f"output_shape must be non-negative, got {output_shape}")
    out, valid = _warp_kernel.run(img, Hinv, (ho, wo), float(fill), interp == "nearest")
    return (out, valid) if return_mask else out


def warp_affine(
    image: np.ndarray,
    A: np.ndarray,
    t: np.ndarray | None = None,
    output_shape: tuple[int, int] | None = None,
    *,
    interp: Interp = "bilinear",
    fill: float = 0.0,
    return_mask: bool = False,
):
    """Warp by the affine map ``x' = A x + t`` (the lecture notes' affine group, 6 degrees of freedom).

    Parameters
    ----------
    image : ndarray of shape (H, W) or (H, W, C)
        Gray or colour image.
    A : ndarray of shape (2, 2)
        Linear part acting on pixel coordinates ``(x, y)``.
    t : ndarray of shape (2,), optional
        Translation in pixels (default zero).
    output_shape : (H_out, W_out), optional
        Default: the input's (H, W).
    interp : {"nearest", "bilinear"}
        Interpolation, see :func:`sample`.
    fill : float
        Value of output pixels whose sample is invalid.
    return_mask : bool
        Also return the boolean validity mask (H_out, W_out).

    Returns
    -------
    ndarray of shape output_shape (+ (C,)), float64 [, mask]
        As :func:`warp_projective`.

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., the affine group and "Interpolation".

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging import warp_affine
    >>> image = np.arange(12.0).reshape(3, 4)
    >>> out = warp_affine(image, np.eye(2), [0.0, 1.0], interp="nearest")  # one pixel down
    >>> out[:, 0].tolist()
    [0.0, 0.0, 4.0]
    """
    A = np.asarray(A, dtype=float)
    t = np.zeros(2) if t is None else np.asarray(t, dtype=float).reshape(-1)
    if A.shape != (2, 2) or t.shape != (2,):
        raise InputError(f"A must be (2, 2) and t (2,), got {A.shape} and {t.shape}")
    Hm = np.eye(3)
    Hm[:2, :2] = A
    Hm[:2, 2] = t
    return warp_projective(image, Hm, output_shape, interp=interp, fill=fill, return_mask=return_mask)
