"""Test helpers: a deliberately naive reference for point-set moments, moved copies of meshes, DICOM series.

Imported as ``helpers`` from every folder of tests/ (``pythonpath = ["tests"]`` in pyproject.toml)."""

from __future__ import annotations

import locale
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import SimpleITK as sitk


def naive_point_moments(points: np.ndarray, weights: np.ndarray | None, order: int) -> np.ndarray:
    """``M[p, q, r] = sum_i w_i x_i^p y_i^q z_i^r`` by explicit loops over (p, q, r)."""
    w = np.ones(len(points)) if weights is None else weights
    M = np.zeros((order + 1,) * 3)
    x, y, z = points.T
    for p in range(order + 1):
        for q in range(order + 1 - p):
            for r in range(order + 1 - p - q):
                M[p, q, r] = np.sum(w * x**p * y**q * z**r)
    return M


def moved_mesh(mesh, R: np.ndarray, t: np.ndarray):
    """A copy of a trimesh mesh carried by x -> R x + t (trimesh flips the winding when det R < 0)."""
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    out = mesh.copy()
    out.apply_transform(T)
    return out


def write_dicom_series(img: sitk.Image, folder: Path, uid: str = "1.2.826.0.1.3680043.2.1125.1.2",
                       prefix: str = "") -> None:
    """One file per slice, the tags of SimpleITK's DicomSeriesFromArray example (orientation, position)."""
    import SimpleITK as sitk

    folder.mkdir(parents=True, exist_ok=True)
    d = img.GetDirection()
    shared = [("0008|0031", "120000"), ("0008|0021", "20260101"), ("0008|0008", "DERIVED\\SECONDARY"),
              ("0020|000d", "1.2.826.0.1.3680043.2.1125.1.1"), ("0020|000e", uid), ("0008|0060", "CT"),
              ("0020|0037", "\\".join(map(str, (d[0], d[3], d[6], d[1], d[4], d[7]))))]
    writer = sitk.ImageFileWriter()
    writer.KeepOriginalImageUIDOn()
    saved = locale.setlocale(locale.LC_ALL)  # GDCM's DICOM writer sets the process locale to "C" (reading does not)
    try:
        for k in range(img.GetDepth()):
            s = img[:, :, k]
            for tag, value in shared:
                s.SetMetaData(tag, value)
            s.SetMetaData("0020|0032", "\\".join(map(str, img.TransformIndexToPhysicalPoint((0, 0, k)))))
            s.SetMetaData("0020|0013", str(k))
            writer.SetFileName(str(folder / f"{prefix}{k:03d}.dcm"))
            writer.Execute(s)
    finally:
        locale.setlocale(locale.LC_ALL, saved)


def phantom(x: np.ndarray) -> np.ndarray:
    """A cartoon head (world mm, centre near (39, 39, 39)): three smooth-edged ellipsoids of different
    intensities, asymmetric (no mirror plane, distinct inertia axes). ``x``: (..., 3) -> (...)."""
    parts = [((39.0, 39.0, 39.0), (26.0, 20.0, 16.0), 1.0), ((48.0, 34.0, 42.0), (9.0, 7.0, 11.0), 0.8),
             ((30.0, 46.0, 33.0), (6.0, 10.0, 5.0), 0.5)]
    out = np.zeros(x.shape[:-1])
    for c, r, w in parts:
        d = np.sqrt((((x - np.asarray(c)) / np.asarray(r)) ** 2).sum(-1))
        out += w / (1.0 + np.exp((d - 1.0) / 0.06))
    return out
