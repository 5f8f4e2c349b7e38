"""``align(..., init=T)``: a start pose from a transform file, a 4x4 or ``(R, t)``, and the image grids
an :class:`~invpose.objects3d.align.Alignment` carries for writing transform files.

How ``init`` seeds (docs/interop.md): for two volumes with ``refine="intensity"`` it is a start of the
intensity finish beside the moment pose (or the moment candidates where the moments left the pose
open), and the images (normalized mutual information) choose among the finished poses
(:func:`~invpose.objects3d._volume_check.intensity_from_starts`). In every case the moment pose is
checked against it: ``refine["init"]`` holds the angle and the displacement between the two, and a
warning says when they differ by more than :data:`INIT_WARN_DEG` degrees.
"""

from __future__ import annotations

import os
from dataclasses import replace
from typing import Any

import numpy as np

from ..density import Volume
from ..errors import InputError
from ..io._transforms import Grid, check_matrix, read_transform, transform_difference

#: The moment pose and the ``init`` pose farther apart than this (degrees) give a warning.
INIT_WARN_DEG = 10.0


def grids_of(da: Any, db: Any) -> tuple[Grid, Grid] | None:
    """The two volumes' grids (affine, shape, patient frame), or None unless both inputs are volumes."""
    if isinstance(da, Volume) and isinstance(db, Volume):
        return Grid.of(da), Grid.of(db)
    return None


def init_pose(init: Any, grids: tuple[Grid, Grid] | None, allow_reflection: bool
              ) -> tuple[tuple[np.ndarray, np.ndarray], list[str]] | None:
    """``init`` (a path, a 4x4, ``(R, t)`` or an Alignment) as a rigid start ``(R, t)`` and its notes.

    A file is read with a's grid as its reference and b's as its moving image (FSL needs both); an
    affine that is not rigid gives its rotation part (the orthogonal polar factor) and its translation,
    with a note.
    """
    if init is None:
        return None
    if isinstance(init, (str, os.PathLike)):
        ref, mov = grids if grids is not None else (None, None)
        m = read_transform(init, reference=ref, moving=mov)
    elif hasattr(init, "matrix4"):
        m = check_matrix(init.matrix4)
    elif isinstance(init, (tuple, list)) and len(init) == 2:
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = np.asarray(init[0], dtype=float), np.asarray(init[1], dtype=float).reshape(3)
        m = check_matrix(m)
    else:
        m = check_matrix(init)
    u, s, vt = np.linalg.svd(m[:3, :3])
    r = u @ vt
    notes = []
    if not np.allclose(s, 1.0, atol=1e-3):
        notes.append(f"the init transform is not rigid (singular values {np.round(s, 4).tolist()}): its rotation "
                     "part is the start")
    if np.linalg.det(r) < 0 and not allow_reflection:
        raise InputError("the init transform is a rotoreflection (det < 0): pass allow_reflection=True "
                         "(--allow-reflection) to start from it")
    return (r, m[:3, 3].copy()), notes


def with_init(res: Any, start: tuple[tuple[np.ndarray, np.ndarray], list[str]] | None,
              grids: tuple[Grid, Grid] | None) -> Any:
    """The result with its grids, and with ``refine["init"]`` (how far the result is from the start)."""
    if start is None:
        return replace(res, grids=grids)
    (r0, t0), notes = start
    info = {"rotation_deg": None, "displacement": None}
    warnings = res.warnings + tuple(notes)
    if np.all(np.isfinite(res.rotation)):
        m0, m = np.eye(4), np.eye(4)
        m0[:3, :3], m0[:3, 3] = r0, t0
        m[:3, :3], m[:3, 3] = res.rotation, res.translation
        diff = transform_difference(m, m0, grids[0] if grids is not None else None)
        info = {"rotation_deg": diff["rotation_deg"], "displacement": diff["displacement"]["max"]}
        if diff["rotation_deg"] > INIT_WARN_DEG:
            warnings += (f"the result is {diff['rotation_deg']:.3g} deg from the init pose: check both "
                         "(with two volumes, --refine intensity starts from both and the images choose)",)
    return replace(res, grids=grids, warnings=warnings, refine={**res.refine, "init": info})
