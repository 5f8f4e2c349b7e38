"""The result of :func:`invpose.align`: :class:`Alignment`, the rigid motion with how it was found,
and its export to the transform files other tools read (:meth:`Alignment.save_transform`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from .pose import Pose

__all__ = ["Alignment"]


@dataclass(frozen=True)
class Alignment:
    """The rigid motion (possibly with reflection) that carries object a onto object b.

    Attributes
    ----------
    rotation : ndarray of shape (3, 3)
        Orthogonal ``R``; ``det(R) = -1`` only with ``allow_reflection=True``.
    translation : ndarray of shape (3,)
        ``t`` in world units: ``x_b = R @ x_a + t``.
    reflection : bool
    conditioning : float
        The smaller of the two poses' conditioning numbers.
    degenerate : bool
    reason : str
    method : str
        Closed form used, ``"+refined"`` when refined by moments, ``"+intensity"`` after the MI finish.
    invariant_distance : float
        Distance of the scale-invariant invariants (order 4; O(3) with ``allow_reflection``, else
        SO(3)): near 0 for congruent copies.
    residual : float
        Relative residual of the fitted spherical moments after the alignment.
    refinement_deg : float
        How far the moment refinement moved the closed-form rotation, in degrees.
    warnings : tuple of str
    pose_a, pose_b : Pose
    ambiguity : float
        How close the best distinct alternative comes, 0 (unique) to 1 (as good): the moment residual of
        the chosen alignment over that alternative's (above 0.8 with congruent objects: degenerate); after
        the ICP finish of surfaces and point sets, the surface ambiguity that decides the outcome instead
        (the alternative's points within reach over the pose's, ``refine["ambiguity"]``; the moment
        start's is then ``refine["moments_ambiguity"]``).
    inputs : tuple of dict
        Per input: ``mode``, ``background`` (``level``, ``kept_fraction``, ``method``) or None, ``mask``.
    refine : dict
        ``method``, ``metric_before``, ``metric_after``, ``moved_deg``, ``moved_mm``.
    uncertainty : dict
        ``rotation_deg``, ``translation`` (world units): standard uncertainties.
    verification : dict or None
        Two in-memory volumes: how the images confirm the pose
        (:class:`~invpose.objects3d.verify.Verification` as a dict); None for meshes and point sets.
    grids : tuple of two :class:`~invpose.io._transforms.Grid` or None
        Two volumes: a's (the reference) and b's (the moving image) affine and shape, without voxels;
        what FSL's, AFNI's and LTA's conventions need (:meth:`save_transform`). None otherwise.

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> pts, _ = sample_points(n=300)
    >>> res = invpose.align(pts, pts + [0.0, 0.0, 2.0])
    >>> res.matrix.shape, bool(np.allclose(res.matrix[:3, 3], [0.0, 0.0, 2.0])), res.degenerate
    ((4, 4), True, False)
    """

    rotation: np.ndarray
    translation: np.ndarray
    reflection: bool
    conditioning: float
    degenerate: bool
    reason: str
    method: str
    invariant_distance: float
    residual: float
    refinement_deg: float
    warnings: tuple[str, ...]
    pose_a: Pose
    pose_b: Pose
    ambiguity: float = 0.0
    inputs: tuple[dict[str, Any], ...] = ()
    refine: dict[str, Any] = field(default_factory=dict)
    uncertainty: dict[str, float] = field(default_factory=dict)
    verification: dict[str, Any] | None = None
    grids: tuple[Any, Any] | None = field(default=None, repr=False, compare=False)

    @property
    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous ``[[R, t], [0, 1]]`` with ``x_b = M x_a``."""
        M = np.eye(4)
        M[:3, :3], M[:3, 3] = self.rotation, self.translation
        return M

    @property
    def matrix4(self) -> np.ndarray:
        """:attr:`matrix`, the 4x4 world map a -> b (mm for NIfTI/DICOM: RAS world from the affines).

        It maps the reference's (a's) points to the moving image's (b's), as ITK's registration
        transforms and ``nitransforms.linear.Affine`` do.
        """
        return self.matrix

    def to_nitransforms(self) -> Any:
        """This alignment as a ``nitransforms.linear.Affine`` (reference: a's grid where a was a volume).

        Returns
        -------
        nitransforms.linear.Affine
            Its ``matrix`` is :attr:`matrix4`; ``.to_filename(path, fmt=..., moving=...)`` and
            ``.apply(...)`` are nitransforms' own.

        Examples
        --------
        >>> import numpy as np, invpose
        >>> from invpose.datasets import sample_points
        >>> pts, _ = sample_points(n=300)
        >>> xfm = invpose.align(pts, pts + [0.0, 0.0, 2.0]).to_nitransforms()
        >>> bool(np.allclose(xfm.map([[0.0, 0.0, 0.0]]), [[0.0, 0.0, 2.0]]))
        True
        """
        from ..io._transforms import _nitransforms, _quiet

        self._determined()
        with _quiet():
            return _nitransforms().linear.Affine(self.matrix4, reference=self.grids[0] if self.grids else None)

    def save_transform(self, path: Any, format: str | None = None, *, inputs: Any = ()) -> Any:
        """Write this alignment as a transform file other tools read (a fixed/reference, b moving).

        Parameters
        ----------
        path : str or path-like
            ``.tfm``/``.txt``/``.h5`` ITK, ``.mat`` FSL (ITK/ANTs binary with ``format="itk"``),
            ``.aff12.1D`` AFNI, ``.lta`` FreeSurfer, ``.x5`` X5 (``docs/interop.md``).
        format : {"itk", "ants", "fsl", "afni", "lta", "x5"}, optional
            Overrides the suffix.
        inputs : iterable of path-like, keyword-only
            Files never written over.

        Returns
        -------
        Path
            The file written. ITK files are in LPS where the inputs were NIfTI/DICOM volumes; FSL needs
            the grids of two volumes (carried by the result, :attr:`grids`).

        Examples
        --------
        >>> import os, tempfile, invpose
        >>> from invpose.datasets import sample_points
        >>> pts, _ = sample_points(n=300)
        >>> res = invpose.align(pts, pts + [0.0, 0.0, 2.0])
        >>> with tempfile.TemporaryDirectory() as tmp:
        ...     print(res.save_transform(os.path.join(tmp, "a_to_b.tfm")).read_text().splitlines()[2])
        Transform: AffineTransform_double_3_3
        """
        from ..io._transforms import write_transform

        self._determined()
        ref, mov = self.grids if self.grids else (None, None)
        return write_transform(path, self.matrix4, format=format, reference=ref, moving=mov,
                               lps=bool(ref is not None and ref.lps), inputs=inputs)

    def _determined(self) -> None:
        if self.degenerate or not np.all(np.isfinite(self.matrix)):
            raise InputError(f"the alignment is undetermined ({self.reason or 'no finite pose'}): "
                             "no transform to write")
