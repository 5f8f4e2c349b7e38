"""SimpleITK plumbing for the intensity finish: the lazy import, Volume -> image, rigid <-> 4x4.

Transform files (ITK, FSL, AFNI, LTA, X5) are not written here: :mod:`invpose.io._transforms` writes them
through nitransforms, without SimpleITK.

Private: :mod:`invpose.objects3d.intensity` holds the public names. SimpleITK is the ``[medical]``
extra and is imported only when one of these functions runs.

Frames. A :class:`~invpose.density.Volume`'s affine maps the voxel index ``(i, j, k)`` (array axes
0, 1, 2) to world coordinates. An ITK image maps its index ``(i, j, k)`` to physical points by
``origin + direction @ diag(spacing) @ index`` (the ITK Software Guide, "Image", sec. 4.1.4), so
``spacing`` are the column norms of ``affine[:3, :3]``, ``direction`` its normalized columns (any
orthogonal matrix, determinant -1 included) and ``origin = affine[:3, 3]``. The image's physical
space is then *our* world frame (RAS for NIfTI): no LPS flip inside a registration, since both
images share the frame. SimpleITK's array view is ``array[k, j, i]`` (index reversed), hence the
transpose. The motion converted is the moment pose ``x_b = R x_a + t`` (``R`` acting on the moments
by Canterakis (1995), eq. (23)); nothing here depends on how it was found.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any

import numpy as np

from ..density import Volume
from ..errors import InputError

MEDICAL_HINT = "pip install 'invpose[medical]'"  # quoted: zsh expands an unquoted [medical]


def require_sitk() -> ModuleType:
    """Import SimpleITK, or raise :class:`InputError` naming the ``[medical]`` extra."""
    try:
        import SimpleITK as sitk
    except ImportError:
        raise InputError(f"the intensity finish needs SimpleITK: {MEDICAL_HINT}") from None
    return sitk


def density_array(vol: Volume) -> np.ndarray:
    """The volume's density as float32, shape (I, J, K): ``max(data - background, 0) * mask``.

    Without a background level or a mask the raw values (signed ones included: mutual information
    does not care about the sign).
    """
    data = np.asarray(vol.data)
    out = data.astype(np.float32, copy=True)
    if vol.background is not None:
        out -= np.float32(vol.background)
        np.maximum(out, 0, out=out)
    if vol.mask is not None:
        out[~vol.mask] = 0
    return out


def spacing_direction(affine: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split ``affine[:3, :3] = direction @ diag(spacing)``; shapes (3,) and (3, 3).

    Raises :class:`InputError` for a sheared grid (columns not orthogonal), which an ITK image
    cannot represent.
    """
    lin = np.asarray(affine, dtype=float)[:3, :3]
    spacing = np.linalg.norm(lin, axis=0)
    direction = lin / spacing
    if not np.allclose(direction.T @ direction, np.eye(3), atol=1e-6):
        raise InputError("the volume's affine is sheared (its axes are not orthogonal); an ITK image cannot hold it")
    return spacing, direction


def image_from_volume(vol: Volume, data: np.ndarray | None = None) -> Any:
    """A float32 SimpleITK image of ``data`` (the density by default) on ``vol``'s grid.

    Its physical point of index ``(i, j, k)`` is ``vol.affine @ (i, j, k, 1)``.
    """
    sitk = require_sitk()
    arr = density_array(vol) if data is None else np.asarray(data, dtype=np.float32)
    spacing, direction = spacing_direction(vol.affine)
    img = sitk.GetImageFromArray(np.ascontiguousarray(arr.transpose(2, 1, 0)))
    img.SetSpacing([float(s) for s in spacing])
    img.SetDirection([float(v) for v in direction.ravel()])
    img.SetOrigin([float(o) for o in vol.affine[:3, 3]])
    return img


def check_motion(rotation: Any, translation: Any) -> tuple[np.ndarray, np.ndarray]:
    """Validate ``(R, t)``: R orthogonal (3, 3) (a reflection allowed), t (3,); both float64."""
    r = np.asarray(rotation, dtype=float)
    t = np.asarray(translation, dtype=float).reshape(-1)
    if r.shape != (3, 3) or not np.allclose(r.T @ r, np.eye(3), atol=1e-6):
        raise InputError("rotation must be an orthogonal 3x3 matrix")
    if t.shape != (3,) or not np.all(np.isfinite(t)):
        raise InputError("translation must be three finite numbers")
    return r, t


def matrix4(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """The 4x4 homogeneous matrix of ``x -> R x + t``."""
    m = np.eye(4)
    m[:3, :3] = rotation
    m[:3, 3] = translation
    return m


def affine_transform(rotation: np.ndarray, translation: np.ndarray) -> Any:
    """``x -> R x + t`` as a SimpleITK ``AffineTransform`` (centre 0; a reflection allowed)."""
    sitk = require_sitk()
    tx = sitk.AffineTransform(3)
    tx.SetMatrix([float(v) for v in np.asarray(rotation, dtype=float).ravel()])
    tx.SetTranslation([float(v) for v in np.asarray(translation, dtype=float)])
    return tx


def motion_of(tx: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(A, t)`` of a SimpleITK matrix-offset transform: ``T(x) = A x + t`` (its centre folded in).

    ITK: ``T(x) = A (x - c) + c + translation`` (the ITK Software Guide, MatrixOffsetTransformBase).
    """
    a = np.array(tx.GetMatrix(), dtype=float).reshape(3, 3)
    c = np.array(tx.GetCenter(), dtype=float)
    return a, a @ -c + c + np.array(tx.GetTranslation(), dtype=float)
