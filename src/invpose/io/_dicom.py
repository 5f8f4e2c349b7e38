"""DICOM series checks (private helper of :mod:`invpose.io`): what GDCM (and pydicom) would read wrong
is refused from the slices' headers before any voxel is read: a PixelData shorter than its header
declares (GDCM reads the rest as whatever memory follows), and geometry that has no volume (all slices
at one position, an orientation that is not two orthonormal vectors, a pixel spacing that is not
positive, a missing or non-finite position)."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError

#: The largest position or pixel spacing a DICOM header may give, in mm (10 km: larger is a damaged header,
#: and ITK's geometry overflows on it).
MAX_MM = 1e7


def _slice_header(name: str) -> dict[str, Any]:
    """One slice's geometry and pixel-data size, from its header (pydicom, else SimpleITK's header read):
    ``iop`` (6,), ``spacing`` (2,), ``pos`` (3,) as floats (NaN where absent or unreadable), ``declared``
    (Rows x Columns x samples x bits/8 x frames; 0 for an encapsulated transfer syntax) and ``held``
    (the bytes the file holds for its PixelData: the element's length within the file; SimpleITK:
    the file size, an upper bound)."""
    def floats(value: Any, n: int) -> np.ndarray:
        try:
            out = np.array([float(v) for v in (value.split("\\") if isinstance(value, str) else value)])
        except (TypeError, ValueError):
            out = np.array([])
        return out if out.shape == (n,) else np.full(n, np.nan)

    try:
        import pydicom
    except ImportError:
        pydicom = None
    if pydicom is None:
        import SimpleITK as sitk

        r = sitk.ImageFileReader()
        r.SetFileName(name)
        r.ReadImageInformation()
        tag = {k: (r.GetMetaData(k) if r.HasMetaDataKey(k) else "") for k in
               ("0020|0037", "0028|0030", "0020|0032", "0028|0010", "0028|0011", "0028|0100", "0028|0002",
                "0028|0008", "0002|0010")}
        size = [int(float(tag[k] or d)) for k, d in (("0028|0010", 0), ("0028|0011", 0), ("0028|0100", 16),
                                                        ("0028|0002", 1), ("0028|0008", 1))]
        native = tag["0002|0010"].strip(" \0") in ("", "1.2.840.10008.1.2", "1.2.840.10008.1.2.1",
                                                     "1.2.840.10008.1.2.2", "1.2.840.10008.1.2.1.99")
        return {"iop": floats(tag["0020|0037"], 6), "spacing": floats(tag["0028|0030"], 2),
                "pos": floats(tag["0020|0032"], 3), "declared": math.prod(size) // 8 if native else 0,
                "held": os.path.getsize(name)}
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pydicom warns on values such as "NaN" in a DS tag: judged below
        ds = pydicom.dcmread(name, defer_size=1024)
        elem = ds.get_item(0x7FE00010, keep_deferred=True)
        tsyntax = getattr(getattr(ds, "file_meta", None), "TransferSyntaxUID", None)
        size = [int(ds.get(k, d) or d) for k, d in (("Rows", 0), ("Columns", 0), ("BitsAllocated", 16),
                                                      ("SamplesPerPixel", 1), ("NumberOfFrames", 1))]
        out = {"iop": floats(ds.get("ImageOrientationPatient"), 6), "spacing": floats(ds.get("PixelSpacing"), 2),
               "pos": floats(ds.get("ImagePositionPatient"), 3),
               "declared": 0 if tsyntax is not None and tsyntax.is_encapsulated else math.prod(size) // 8}
    if elem is None:
        out["held"] = 0
    elif elem.value is not None:  # read (short values), possibly cut by the end of the file
        out["held"] = len(elem.value)
    else:  # deferred: its declared length, within the file
        out["held"] = min(int(elem.length), os.path.getsize(name) - int(getattr(elem, "value_tell", 0) or 0))
    return out


def check_series(files: list[str]) -> None:
    """Refuse a series whose slices GDCM would read wrong: PixelData shorter than its header declares
    (read as whatever memory follows), an orientation that is not two orthonormal vectors (all zero),
    a pixel spacing that is not positive, a position that is missing or not finite, or slices that
    share one position (the slice step is zero)."""
    heads = [_slice_header(f) for f in files]
    for f, h in zip(files, heads):
        name = Path(f).name
        if h["held"] < h["declared"]:
            raise InputError(f"DICOM slice {name}: its PixelData holds {h['held']} bytes, fewer than the "
                             f"{h['declared']} its header declares (rows x columns x bits): a truncated file")
        u, v = h["iop"][:3], h["iop"][3:]
        if not (np.isfinite(h["iop"]).all() and abs(u @ u - 1) < 1e-2 and abs(v @ v - 1) < 1e-2
                and abs(u @ v) < 1e-2):
            raise InputError(f"DICOM slice {name}: ImageOrientationPatient {h['iop'].tolist()} is not two "
                             "orthogonal unit vectors")
        if not (np.isfinite(h["spacing"]).all() and (h["spacing"] > 0).all() and (h["spacing"] < MAX_MM).all()):
            raise InputError(f"DICOM slice {name}: PixelSpacing {h['spacing'].tolist()} is not positive or "
                             f"not below {MAX_MM:g} mm")
        if not (np.isfinite(h["pos"]).all() and (np.abs(h["pos"]) < MAX_MM).all()):
            raise InputError(f"DICOM slice {name}: ImagePositionPatient {h['pos'].tolist()} is missing, not "
                             f"finite or beyond {MAX_MM:g} mm")
    if len(heads) > 1:
        normal = np.cross(heads[0]["iop"][:3], heads[0]["iop"][3:])
        depth = np.sort([h["pos"] @ normal for h in heads])
        steps = np.diff(depth)
        if steps.min() <= 1e-6 * max(1.0, np.ptp(depth)):
            what = "every slice lies at one position" if np.ptp(depth) <= 1e-6 else "two slices share a position"
            raise InputError(f"the DICOM series' slices have no step along the slice normal: {what} "
                             f"({len(heads)} slices)")
