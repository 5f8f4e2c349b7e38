"""The intensity finish and the transforms other tools read (SimpleITK, the ``[medical]`` extra).

* :func:`refine_intensity`: rigid Mattes mutual-information registration of two volumes started
  from a given pose (the moment pose), A fixed, B moving -> :class:`IntensityRefinement`.
* :func:`save_transform`: the pose as a transform file (ITK ``.tfm``/``.txt``/``.h5``, FSL ``.mat``,
  AFNI, FreeSurfer LTA, X5; through nitransforms, no SimpleITK needed).
* :func:`resample_into`: B resampled on A's grid; :func:`write_nifti` writes it (atomically).

Convention throughout: ``x_b = R @ x_a + t`` in world coordinates. ITK's registration transform
maps points of the fixed image's space to the moving image's space (the ITK Software Guide,
"Registration framework"; SimpleITK's ``ImageRegistrationMethod``), which with A fixed and B moving
is exactly that map. The start is the moment pose (:func:`invpose.align`: closed forms and the
refinement over spherical moments moved by Canterakis (1995), eq. (23)); the finish uses the intensities only.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage
from scipy.spatial.transform import Rotation

from ..density import Volume
from ..errors import InputError
from ..moments.geometric import geometric_moments
from ..io._base import native_stderr
from ..io._transforms import atomic, checked_output, write_transform
from ._itk import (
    affine_transform,
    check_motion,
    density_array,
    image_from_volume,
    matrix4,
    motion_of,
    require_sitk,
)

PathLike = str | os.PathLike[str]

#: ``F = diag(-1, -1, 1)``: RAS (NIfTI) <-> LPS (ITK, DICOM) world coordinates.
RAS_TO_LPS = np.diag([-1.0, -1.0, 1.0])


@dataclass(frozen=True)
class IntensityRefinement:
    """The result of :func:`refine_intensity`.

    Attributes
    ----------
    rotation : ndarray of shape (3, 3)
        Final ``R`` (``x_b = R x_a + t``); its determinant is the start's (a reflection stays one).
    translation : ndarray of shape (3,)
        Final ``t``, world units.
    metric_before, metric_after : float
        Mattes mutual information as ITK reports it (``-MI``: lower is better), on every voxel of
        A's sampling mask at full resolution, at the start and at the returned pose.
    moved_deg, moved_mm : float
        How far the finish moved the pose: the angle of ``R R_start^T`` in degrees and the
        displacement of A's centroid ``|(R - R_start) c + t - t_start|`` (world units).
    iterations : int
        Optimizer iterations over all resolution levels.
    improved : bool
        False when the registration did not lower the metric: the start pose is returned.
    centre : ndarray of shape (3,)
        The rotation centre used (A's world frame).
    stop : str
        The optimizer's stop condition at the last level.

    Examples
    --------
    >>> from invpose.objects3d import IntensityRefinement
    >>> {"rotation", "metric_after", "improved"} <= set(IntensityRefinement.__dataclass_fields__)
    True
    """

    rotation: np.ndarray
    translation: np.ndarray
    metric_before: float
    metric_after: float
    moved_deg: float
    moved_mm: float
    iterations: int
    improved: bool
    centre: np.ndarray
    stop: str


def _intensity_centroid(vol: Volume) -> np.ndarray:
    """Centre of mass (3,) of the volume's density in world coordinates (background and mask applied)."""
    m = geometric_moments(vol, order=1)
    if not m[0, 0, 0] > 0:
        raise InputError("the volume has no positive mass: no centroid to rotate about")
    return np.array([m[1, 0, 0], m[0, 1, 0], m[0, 0, 1]]) / m[0, 0, 0]


def _metric_setup(sitk: Any, reg: Any, bins: int) -> None:
    reg.SetMetricAsMattesMutualInformation(numberOfHistogramBins=bins)
    reg.SetInterpolator(sitk.sitkLinear)


def _support_mask(sitk: Any, fixed: Any, dens: np.ndarray) -> tuple[Any, float]:
    """A's support (density > 0) dilated by one voxel, as a uint8 image, and its voxel count.

    ``None`` (no mask) when the support covers 90% of the grid or more.
    """
    support = dens > 0
    if support.mean() >= 0.9:
        return None, float(support.size)
    support = ndimage.binary_dilation(support, iterations=1)
    mask = sitk.GetImageFromArray(np.ascontiguousarray(support.transpose(2, 1, 0)).astype(np.uint8))
    mask.CopyInformation(fixed)
    return mask, float(support.sum())


def _itk_reason(exc: RuntimeError) -> str:
    """The informative line of an ITK exception (its ``Description:`` line, else the last one)."""
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    desc = [ln.split("Description:", 1)[1].strip() for ln in lines if "Description:" in ln]
    return re.sub(r"^ITK ERROR: \S+\(0x[0-9a-fA-F]+\): ", "", (desc or lines or ["unknown error"])[-1])


def _evaluate(sitk: Any, fixed: Any, moving: Any, mask: Any, start: Any, residual: Any, bins: int) -> float:
    """Mattes MI (ITK's sign) of ``moving o start o residual`` on every voxel of A in ``mask``.

    Full resolution; ``MetricEvaluate`` ignores sampling strategies (measured), so every pose is
    judged on the same points.
    """
    ev = sitk.ImageRegistrationMethod()
    _metric_setup(sitk, ev, bins)
    if mask is not None:
        ev.SetMetricFixedMask(mask)
    ev.SetMovingInitialTransform(start)
    ev.SetInitialTransform(residual)
    return float(ev.MetricEvaluate(fixed, moving))


def _check_finish_args(a: Any, b: Any, shrink_factors: tuple[int, ...], smoothing_sigmas: tuple[float, ...],
                       sampling: float, seed: int) -> None:
    """The argument checks of :func:`refine_intensity` (one-line :class:`InputError` each)."""
    if not isinstance(a, Volume) or not isinstance(b, Volume):
        raise InputError("the intensity finish needs two volumes (meshes and point sets have no intensities)")
    if len(shrink_factors) != len(smoothing_sigmas) or not shrink_factors:
        raise InputError("shrink_factors and smoothing_sigmas must be non-empty and of equal length")
    if not 0 < sampling <= 1:
        raise InputError(f"sampling must be in (0, 1], got {sampling}")
    if int(seed) < 1:
        raise InputError(f"seed must be a positive integer (ITK takes 0 for the wall clock), got {seed}")


def _registration(sitk: Any, bins: int, fractions: list[float], seed: int, mask: Any,
                  shrink_factors: tuple[int, ...], smoothing_sigmas: tuple[float, ...], iterations: int) -> Any:
    """The SimpleITK ``ImageRegistrationMethod`` of :func:`refine_intensity`: Mattes MI on random
    samples (``fractions`` per level, inside ``mask``), regular-step gradient descent with
    physical-shift scales, the resolution pyramid."""
    reg = sitk.ImageRegistrationMethod()
    _metric_setup(sitk, reg, bins)
    reg.SetMetricSamplingStrategy(reg.RANDOM)
    reg.SetMetricSamplingPercentagePerLevel(fractions, seed)
    if mask is not None:
        reg.SetMetricFixedMask(mask)
    reg.SetOptimizerAsRegularStepGradientDescent(
        learningRate=1.0, minStep=1e-3, numberOfIterations=int(iterations), relaxationFactor=0.5,
        gradientMagnitudeTolerance=1e-8,
    )
    reg.SetOptimizerScalesFromPhysicalShift()
    reg.SetShrinkFactorsPerLevel([int(s) for s in shrink_factors])
    reg.SetSmoothingSigmasPerLevel([float(s) for s in smoothing_sigmas])
    reg.SmoothingSigmasAreSpecifiedInPhysicalUnitsOff()
    return reg


def refine_intensity(
    a: Volume,
    b: Volume,
    rotation: Any,
    translation: Any,
    *,
    centre: Any = None,
    shrink_factors: tuple[int, ...] = (4, 2, 1),
    smoothing_sigmas: tuple[float, ...] = (2.0, 1.0, 0.0),
    sampling: float = 0.05,
    bins: int = 50,
    min_samples: int = 20000,
    max_samples: int = 100000,
    iterations: int = 200,
    seed: int = 1,
) -> IntensityRefinement:
    """Finish a pose by rigid Mattes mutual-information registration (SimpleITK), A fixed, B moving.

    The start ``(R0, t0)`` is a *fixed* moving-initial transform and a residual rigid transform
    (``Euler3DTransform``, rotation centre ``c``) is optimized from the identity, so the final map is
    ``x_b = R0 (Rr (x_a - c) + c + tr) + t0``. Measured on realistic brain pairs: optimizing the start's own
    parameters from near 180 degrees ended 4-10 degrees off, and the centre must be the object's
    centroid (a far centre couples rotation and translation).

    Parameters
    ----------
    a, b : Volume
        Fixed and moving volumes; their densities (``max(data - background, 0) * mask``) are
        registered, as float32, in the world frame of their affines.
    rotation : array_like of shape (3, 3)
        Start ``R0`` (orthogonal; a reflection is kept as one: only the residual is rigid).
    translation : array_like of shape (3,)
        Start ``t0``, world units.
    centre : array_like of shape (3,), optional
        Rotation centre of the residual in A's world frame; A's intensity centroid by default.
    shrink_factors, smoothing_sigmas : tuples of equal length
        The resolution pyramid (sigmas in voxels of each level).
    sampling : float
        Fraction of A's voxels sampled (random, ``seed``) at each level, in (0, 1]; raised where that
        would give fewer than ``min_samples`` points inside the sampling mask (small images, coarse
        levels). Samples are drawn inside A's support (density > 0, dilated by one voxel) when that
        is under 90% of the grid.
    min_samples, max_samples : int
        Least and most metric samples per level (Mattes' histograms get noisy with fewer; more
        cost time on large grids, e.g. 1 mm brains, without measurable gain).
    bins : int
        Histogram bins of the Mattes metric.
    iterations : int
        Maximum optimizer iterations per level.
    seed : int
        Seed of the random sampling, >= 1 (the result is reproducible; ITK reads 0 as "seed from the
        wall clock", ``sitkWallClock``, so 0 is refused).

    Returns
    -------
    IntensityRefinement
        Never worse than the start by the metric: when the metric did not improve, the start pose
        with ``improved=False``.

    Raises
    ------
    InputError
        SimpleITK missing (names ``pip install 'invpose[medical]'``), a sheared affine, bad arguments.

    Examples
    --------
    Two seconds (SimpleITK's start-up and three pyramid levels), so not run as a doctest:

    >>> from invpose.datasets import sample_blobs, sample_volume, rotoreflected_volume, volume_center
    >>> from invpose.objects3d import refine_intensity
    >>> from invpose.rotations import matrix_from_rotvec
    >>> a = sample_volume(shape=(32, 32, 32))
    >>> R = matrix_from_rotvec([0.0, 0.0, 0.3]); t = volume_center(a.shape) - R @ volume_center(a.shape)
    >>> b = rotoreflected_volume(sample_blobs(shape=(32, 32, 32)), R, t, (32, 32, 32))
    >>> res = refine_intensity(a, b, matrix_from_rotvec([0.0, 0.0, 0.25]), t)  # doctest: +SKIP
    >>> res.moved_deg > 1.0  # doctest: +SKIP
    True
    """
    sitk = require_sitk()
    _check_finish_args(a, b, shrink_factors, smoothing_sigmas, sampling, seed)
    r0, t0 = check_motion(rotation, translation)
    c = _intensity_centroid(a) if centre is None else np.asarray(centre, dtype=float).reshape(3)
    dens = density_array(a)
    fixed, moving = image_from_volume(a, dens), image_from_volume(b)
    mask, inside = _support_mask(sitk, fixed, dens)
    start = affine_transform(r0, t0)
    residual = sitk.Euler3DTransform()
    residual.SetCenter([float(v) for v in c])
    levels = [inside / float(s) ** 3 for s in shrink_factors]  # sampling-mask voxels per level
    fractions = [min(1.0, max(min_samples / n, min(sampling, max_samples / n))) for n in levels]
    reg = _registration(sitk, bins, fractions, int(seed), mask, shrink_factors, smoothing_sigmas, iterations)
    reg.SetMovingInitialTransform(start)
    reg.SetInitialTransform(residual, inPlace=True)
    count = [0]
    reg.AddCommand(sitk.sitkIterationEvent, lambda: count.__setitem__(0, count[0] + 1))

    try:
        with native_stderr():  # ITK's own messages: held, dropped when ITK raises (the reason is said)
            before = _evaluate(sitk, fixed, moving, mask, start, sitk.Euler3DTransform(residual.GetCenter(), 0, 0, 0),
                               bins)
    except RuntimeError as exc:  # e.g. no sample of A maps into B's grid
        raise InputError(f"the intensity finish cannot start from this pose: {_itk_reason(exc)}") from None
    try:
        with native_stderr():
            reg.Execute(fixed, moving)
            stop = str(reg.GetOptimizerStopConditionDescription())
            after = _evaluate(sitk, fixed, moving, mask, start, residual, bins)
    except RuntimeError as exc:  # the optimizer walked out of the overlap: keep the start
        stop, after = f"ITK: {_itk_reason(exc)}", np.inf
    improved = bool(after < before)
    if improved:
        rr, tr = motion_of(residual)
        r, t = r0 @ rr, r0 @ tr + t0
    else:
        r, t, after = r0, t0, before
    return IntensityRefinement(
        rotation=r,
        translation=t,
        metric_before=before,
        metric_after=after,
        moved_deg=float(np.degrees(Rotation.from_matrix(r @ r0.T).magnitude())),
        moved_mm=float(np.linalg.norm((r - r0) @ c + t - t0)),
        iterations=count[0],
        improved=improved,
        centre=c,
        stop=stop,
    )


# ------------------------------------------------------------------------------ files other tools read

ITK_SUFFIXES = (".tfm", ".txt")
NIFTI_SUFFIXES = (".nii", ".nii.gz")
#: The suffixes :func:`save_transform` takes (every format of :mod:`invpose.io._transforms`).
TRANSFORM_SUFFIXES = (".tfm", ".txt", ".h5", ".mat", ".aff12.1d", ".1d", ".lta", ".x5")


def save_transform(
    path: PathLike,
    rotation: Any,
    translation: Any,
    *,
    lps: bool,
    fixed: Volume | None = None,
    moving: Volume | None = None,
    inputs: Iterable[PathLike] = (),
    format: str | None = None,
) -> Path:
    """Write ``x_b = R x_a + t`` (A fixed/reference, B moving) as a file other tools read.

    The format follows the suffix, or ``format`` (:func:`invpose.io._transforms.write_transform`,
    through nitransforms; :meth:`invpose.objects3d.Alignment.save_transform` does the same from an
    alignment):

    * ``.tfm`` / ``.txt``: an ITK ``AffineTransform_double_3_3`` text file (SimpleITK's
      ``ReadTransform``, ANTs' ``antsApplyTransforms -r A -i B -t OUT``). It maps A-space points
      to B-space points, as registration transforms do. With ``lps=True`` (NIfTI/DICOM inputs, our
      world is RAS) it is written in ITK's LPS physical space: with ``F = diag(-1, -1, 1)``,
      ``R_lps = F R F`` and ``t_lps = F t``, since ``F (R x + t) = (F R F)(F x) + F t``.
      Arrays and meshes (no patient frame): ``lps=False``, no flip. ``.h5``: the same in ITK's HDF5
      layout; ``.mat`` with ``format="itk"`` or ``"ants"``: ITK's MATLAB binary.
    * ``.mat``: FSL FLIRT's matrix with B as the input (``-in``) and A as the reference (``-ref``),
      as ``flirt -in B -ref A -applyxfm -init OUT.mat`` uses it (B resampled into A): it maps B's
      FSL coordinates to A's. Needs ``fixed`` (A) and ``moving`` (B) for their grids; ``lps`` does
      not apply (FLIRT works from the NIfTI affines).
    * ``.aff12.1D`` (AFNI), ``.lta`` (FreeSurfer), ``.x5`` (X5): ``docs/interop.md``.

    Parameters
    ----------
    path : str or PathLike
        Output file; refused if it is one of ``inputs``. Written atomically (a temporary file in
        the same folder, then renamed).
    rotation : array_like of shape (3, 3)
        ``R`` (orthogonal; a reflection is written as an affine matrix with determinant -1).
    translation : array_like of shape (3,)
        ``t``, world units (mm for NIfTI/DICOM).
    lps : bool
        Convert our RAS world to ITK's LPS (ITK files only).
    fixed, moving : Volume, optional
        A and B (required for ``.mat``).
    inputs : iterable of paths
        The input files, never written over.
    format : {"itk", "ants", "fsl", "afni", "lta", "x5"}, optional
        Overrides the suffix.

    Returns
    -------
    Path
        The written file.

    Examples
    --------
    >>> import os, tempfile
    >>> from invpose.objects3d import save_transform
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = save_transform(os.path.join(tmp, "pose.tfm"), np.eye(3), [1.0, 2.0, 3.0], lps=False)
    ...     print(path.name, path.read_text().splitlines()[2])
    pose.tfm Transform: AffineTransform_double_3_3
    """
    r, t = check_motion(rotation, translation)
    if format is None:
        checked_output(path, inputs, TRANSFORM_SUFFIXES)
    return write_transform(path, matrix4(r, t), format=format, reference=fixed, moving=moving, lps=lps,
                           inputs=inputs)


def resample_into(b: Volume, a: Volume, rotation: Any, translation: Any, *, order: int = 1,
                  cval: float = 0.0) -> np.ndarray:
    """B's values on A's grid: ``out[i, j, k] = B(R x_a + t)`` with ``x_a`` the world point of voxel (i, j, k).

    Parameters
    ----------
    b, a : Volume
        The volume resampled (its raw ``data``, not the density) and the grid it is put on.
    rotation, translation : array_like of shapes (3, 3) and (3,)
        ``x_b = R x_a + t`` (what :func:`invpose.align` and :func:`refine_intensity` return).
    order : int
        Spline order of :func:`scipy.ndimage.affine_transform` (0 nearest, 1 trilinear, 3 cubic).
    cval : float
        Value outside B's grid.

    Returns
    -------
    ndarray of shape a.shape
        float32 when B is float32, else float64.

    Examples
    --------
    >>> from invpose.datasets import sample_volume
    >>> from invpose.objects3d import resample_into
    >>> vol = sample_volume(shape=(16, 16, 16))
    >>> out = resample_into(vol, vol, np.eye(3), np.zeros(3))
    >>> out.shape, bool(np.allclose(out, vol.data))
    ((16, 16, 16), True)
    """
    r, t = check_motion(rotation, translation)
    return resample_matrix(b, a, matrix4(r, t), order=order, cval=cval)


def resample_matrix(b: Volume, a: Volume, matrix: Any, *, order: int = 1, cval: float = 0.0) -> np.ndarray:
    """:func:`resample_into` for any world affine ``x_b = M x_a`` (4, 4), e.g. a transform file's.

    Examples
    --------
    >>> from invpose.datasets import sample_volume
    >>> from invpose.objects3d.intensity import resample_matrix
    >>> vol = sample_volume(shape=(8, 8, 8))
    >>> bool(np.allclose(resample_matrix(vol, vol, np.eye(4)), vol.data))
    True
    """
    m = np.linalg.inv(b.affine) @ np.asarray(matrix, dtype=float) @ a.affine  # A index -> B index
    data = np.asarray(b.data)
    dtype = np.float32 if data.dtype == np.float32 else np.float64
    return ndimage.affine_transform(
        data.astype(dtype, copy=False), m[:3, :3], offset=m[:3, 3], output_shape=a.shape, order=order,
        mode="constant", cval=cval,
    )


def write_nifti(path: PathLike, data: Any, affine: Any, *, inputs: Iterable[PathLike] = ()) -> Path:
    """Write a volume (I, J, K) with its 4x4 ``affine`` as NIfTI-1 (``.nii`` or ``.nii.gz``), atomically.

    The sform is ``affine`` (code 2, aligned), and so is the qform where it can hold it (orthogonal
    axes; a sheared affine leaves the qform unset). Refuses to write over any of ``inputs``.

    Parameters
    ----------
    path : str or path-like
        The output file, ``.nii`` or ``.nii.gz``.
    data : array_like of shape (I, J, K)
        The voxels.
    affine : array_like of shape (4, 4)
        Voxel index -> world (mm, RAS).
    inputs : iterable of path-like, keyword-only
        Files that must not be overwritten (the command's inputs).

    Returns
    -------
    Path
        The file written.

    Examples
    --------
    >>> import tempfile, nibabel as nib
    >>> from invpose.objects3d.intensity import write_nifti
    >>> with tempfile.TemporaryDirectory() as d:
    ...     out = write_nifti(f"{d}/v.nii.gz", np.ones((2, 3, 4), np.float32), np.diag([2.0, 2.0, 2.0, 1.0]))
    ...     img = nib.load(out)
    ...     img.shape, float(img.affine[0, 0])
    ((2, 3, 4), 2.0)
    """
    import nibabel as nib

    out = checked_output(path, inputs, NIFTI_SUFFIXES)
    arr = np.asarray(data)
    if arr.ndim != 3:
        raise InputError(f"a NIfTI volume must be 3-D, got shape {arr.shape}")
    aff = np.asarray(affine, dtype=float)
    if aff.shape != (4, 4) or not np.all(np.isfinite(aff)):
        raise InputError("the affine must be a finite 4x4 matrix")
    img = nib.Nifti1Image(arr, aff)
    lin = aff[:3, :3] / np.linalg.norm(aff[:3, :3], axis=0)
    if np.allclose(lin.T @ lin, np.eye(3), atol=1e-6):
        img.set_qform(aff, code=2)
    atomic(out, lambda tmp: nib.save(img, tmp))
    return out
