"""Medical-imaging readers (private helper of :mod:`invpose.io`): NIfTI/MGH, DICOM series, GIfTI and
FreeSurfer surfaces, and nibabel / SimpleITK image objects, all in NIfTI world coordinates (RAS, mm).

World convention (``docs/conventions.md``): invpose's world is the NIfTI/nibabel one, RAS millimetres
(+x = patient's Right, +y = Anterior, +z = Superior). DICOM and ITK
physical space is LPS (+x = Left, +y = Posterior, +z = Superior), so a point is
``x_RAS = diag(-1, -1, 1) x_LPS``, and an ITK image (origin ``o``, direction ``D``, spacing ``s``,
``x_LPS = D diag(s) index + o``) has the NIfTI affine ``[[F D diag(s), F o], [0, 1]]``, ``F =
diag(-1, -1, 1)``: what SimpleITK's own NIfTI writer stores and nibabel reads (tested). Voxel index
``(i, j, k)`` = ITK's ``(x, y, z)`` index = NIfTI array axes ``(0, 1, 2)``; SimpleITK's arrays are
``(k, j, i)``, so they are transposed (a view, no copy).
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from .._files import MAX_VOXELS as MAX_VOXELS_GIFTI, check_declared_bytes, check_voxels
from ._base import native_stderr, points, real_array, volume
from ._dicom import check_series
from ..density import Density, Volume, as_density
from ..errors import InputError

#: ``x_RAS = LPS_TO_RAS @ x_LPS`` (and the inverse: the flip is its own inverse).
LPS_TO_RAS = np.diag([-1.0, -1.0, 1.0])
#: FreeSurfer surface names recognized without an extension: ``lh.<name>`` / ``rh.<name>``, optionally
#: followed by ``.suffix`` or ``_suffix`` (``lh.sphere.reg``, ``lh.white.preaparc``, ``lh.orig.nofix``).
FREESURFER_SURFACES = ("pial", "white", "inflated", "sphere", "smoothwm", "orig", "qsphere", "midthickness",
                       "graymid", "mid", "layer4", "pial-outer-smoothed", "pial_semi_inflated")
_FS_NAME = re.compile(r"(lh|rh)\.({})([._-].*)?".format("|".join(map(re.escape, FREESURFER_SURFACES))), re.I)
_MEDICAL_EXTRA = "pip install 'invpose[medical]'"


def is_freesurfer_name(name: str) -> bool:
    """Whether a file name is a FreeSurfer surface by name (``lh.pial``, ``rh.white``, ``lh.sphere.reg``).

    Morphometry files (``lh.thickness``, ``lh.curv``, ``lh.sulc``) are not surfaces and do not match.
    """
    return _FS_NAME.fullmatch(name) is not None


# ------------------------------------------------------------------------------ NIfTI / nibabel images


def volume_from_nibabel(img: Any, signed: bool) -> Volume:
    """A scanner :class:`Volume` from a nibabel spatial image (NIfTI-1/2, MGH, ...): data + ``img.affine``.

    The data keep their stored dtype (memory-mapped for an uncompressed ``.nii``); scaled integer data
    come as float32 (<= 16-bit stored type, or float32) or float64 (wider).
    """
    shape = tuple(img.shape)
    if len(shape) > 3 and all(s == 1 for s in shape[3:]):
        shape = shape[:3]
    elif len(shape) != 3:
        raise InputError(f"expected a 3-D volume, got an image of shape {tuple(img.shape)}")
    proxy = img.dataobj
    dtype = scaled_dtype(img)
    if dtype is None:
        data = np.asanyarray(proxy)  # stored dtype, no float64 copy
    else:
        data = img.get_fdata(dtype=dtype, caching="unchanged")
    return volume(data.reshape(shape), np.asarray(img.affine, dtype=float), signed, scan=True, units="mm")


def scaled_dtype(img: Any) -> np.dtype | None:
    """The float dtype nibabel's scaling gives (``scl_slope``/``scl_inter``), None when unscaled."""
    raw, proxy = img.get_data_dtype(), img.dataobj
    if float(getattr(proxy, "slope", 1.0)) == 1.0 and float(getattr(proxy, "inter", 0.0)) == 0.0:
        return None
    if raw.kind not in "biuf":
        return None
    return np.dtype(np.float32 if raw.itemsize <= 2 or raw == np.float32 else np.float64)


def read_nibabel_volume(p: Path, *, spacing: Any, signed: bool, **_: Any) -> Volume:
    """``.nii``, ``.nii.gz``, ``.mgz``, ``.mgh``: :func:`volume_from_nibabel` of ``nibabel.load``."""
    import nibabel

    if spacing is not None:
        raise InputError("the file has its own affine; do not pass spacing")
    if p.name.lower().endswith((".mgh", ".mgz")):
        # nibabel 5's MGHImage.from_file_map leaves the header's file open: read everything from our own
        with nibabel.openers.ImageOpener(p, "rb") as f:
            img = nibabel.MGHImage.from_file_map({"image": nibabel.FileHolder(fileobj=f)}, mmap=False)
            check_nibabel_size(img, p)
            return volume_from_nibabel(img, signed)  # read into memory (mmap=False) before the file closes
    if p.name.lower().endswith(".gz"):
        return _read_nifti_gz(p, signed)
    check_nifti_head(p)
    img = nibabel.load(p)
    check_nibabel_size(img, p)
    return volume_from_nibabel(img, signed)  # an uncompressed .nii is memory-mapped (copy-on-write)


def check_nifti_head(p: Path) -> None:
    """An uncompressed ``.nii``'s sizeof_hdr, before nibabel reads it (nibabel sets a damaged one to 348,
    says so on stderr and goes on)."""
    if p.name.lower().endswith(".nii"):
        with open(p, "rb") as fh:
            _check_sizeof_hdr(_sizeof_hdr(fh.read(4)))


def _sizeof_hdr(head: bytes) -> int:
    """A NIfTI header's first field, sizeof_hdr, in either byte order: 348 NIfTI-1, 540 NIfTI-2 (else as
    little-endian)."""
    sizes = {int.from_bytes(head, order) for order in ("little", "big")} & {348, 540}
    return sizes.pop() if sizes else int.from_bytes(head.ljust(4, b"\0"), "little")


def _check_sizeof_hdr(size: int) -> None:
    if size not in (348, 540):
        raise InputError(f"the NIfTI header's sizeof_hdr is {size}, not 348 (NIfTI-1) or 540 (NIfTI-2): "
                         "a damaged header")


def _read_nifti_gz(p: Path, signed: bool) -> Volume:
    """A ``.nii.gz`` read in one pass whose gzip stream is read to its end, so that its CRC-32 and size
    trailer are checked (nibabel stops after the voxels, and a damaged trailer goes unseen)."""
    import gzip

    import nibabel

    with gzip.open(p, "rb") as fh:
        size = _sizeof_hdr(fh.read(4))
        _check_sizeof_hdr(size)
        fh.seek(0)
        cls = nibabel.Nifti1Image if size == 348 else nibabel.Nifti2Image
        img = cls.from_stream(fh)
        check_nibabel_size(img, p)
        vol = volume_from_nibabel(img, signed)
        while fh.read(1 << 20):  # to the end: gzip checks the CRC-32 and the length there
            pass
    return vol


def check_nibabel_size(img: Any, p: Path) -> None:
    """What the header declares, before any data is read: within the file for an uncompressed image
    (``vox_offset + voxels * itemsize <= size``), within the voxel limit for a compressed one."""
    shape = tuple(int(s) for s in img.shape)
    if p.name.lower().endswith((".gz", ".mgz")):
        check_voxels(shape)
        return
    offset = int(getattr(img.dataobj, "offset", 0) or 0)
    check_declared_bytes(math.prod(shape) * img.get_data_dtype().itemsize, offset, p)


# ------------------------------------------------------------------------------------ SimpleITK images


def itk_affine(origin: Any, direction: Any, spacing: Any) -> np.ndarray:
    """The RAS 4x4 affine of an ITK/DICOM geometry (LPS ``origin`` (3,), ``direction`` (9,) row-major,
    ``spacing`` (3,))."""
    D = np.asarray(direction, dtype=float).reshape(3, 3)
    A = np.eye(4)
    A[:3, :3] = LPS_TO_RAS @ D @ np.diag(np.asarray(spacing, dtype=float))
    A[:3, 3] = LPS_TO_RAS @ np.asarray(origin, dtype=float)
    return A


def volume_from_sitk(img: Any, signed: bool, notes: tuple[str, ...] = ()) -> Volume:
    """A scanner :class:`Volume` from a 3-D scalar ``SimpleITK.Image`` (LPS -> RAS, index (i, j, k))."""
    import SimpleITK as sitk

    if img.GetDimension() != 3:
        raise InputError(f"expected a 3-D image, got a {img.GetDimension()}-D SimpleITK image of size {img.GetSize()}")
    if img.GetNumberOfComponentsPerPixel() != 1:
        raise InputError(f"expected scalar voxels, got {img.GetNumberOfComponentsPerPixel()} components per voxel")
    data = sitk.GetArrayFromImage(img).transpose(2, 1, 0)  # (k, j, i) -> (i, j, k), a view
    return volume(data, itk_affine(img.GetOrigin(), img.GetDirection(), img.GetSpacing()), signed, scan=True,
                  units="mm", notes=notes)


# ------------------------------------------------------------------------------------------ DICOM


def _has_dicom_preamble(p: Path) -> bool:
    try:
        with open(p, "rb") as f:
            head = f.read(132)
    except OSError:
        return False
    return head[128:132] == b"DICM"


def is_dicom_dir(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a directory holding at least one DICOM file (``.dcm``, or the ``DICM`` preamble)."""
    p = Path(path)
    if not p.is_dir():
        return False
    return any(q.is_file() and (q.suffix.lower() == ".dcm" or _has_dicom_preamble(q)) for q in p.iterdir())


def _pick_series(p: Path, series: dict[str, list[str]]) -> tuple[str, tuple[str, ...]]:
    """The series with the most files (a note names the others); a tie is an error listing them."""
    if not series:
        files = [q for q in p.iterdir() if q.is_file()]
        n = len(files)
        what = f"{n} file{'s' * (n != 1)}, none a readable DICOM image" if files else "it is empty"
        raise InputError(f"no DICOM series in this directory ({what})")
    ranked = sorted(series.items(), key=lambda kv: -len(kv[1]))
    if len(ranked) == 1:
        return ranked[0][0], ()
    listing = ", ".join(f"{uid} ({len(f)} files)" for uid, f in ranked)
    if len(ranked[0][1]) == len(ranked[1][1]):
        raise InputError(f"the directory holds {len(ranked)} DICOM series and no single largest: {listing}; "
                         "give a directory with one series")
    note = f"the directory holds {len(ranked)} DICOM series: {listing}; read the largest, {ranked[0][0]}"
    return ranked[0][0], (note,)


def read_dicom_dir(p: Path, *, spacing: Any = None, signed: bool = False, **_: Any) -> Volume:
    """A DICOM series (the files of one directory) as one scanner :class:`Volume` in RAS mm.

    SimpleITK's series reader (GDCM sorts the slices and applies rescale slope/intercept); without
    SimpleITK, pydicom (:func:`_read_dicom_pydicom`); without either an InputError naming the extra.
    """
    if spacing is not None:
        raise InputError("a DICOM series has its own geometry; do not pass spacing")
    try:
        import SimpleITK as sitk
    except ImportError:
        return _read_dicom_pydicom(p, signed)
    shown = sitk.ProcessObject.GetGlobalWarningDisplay()
    sitk.ProcessObject.SetGlobalWarningDisplay(False)  # ITK/GDCM warnings on stderr: said here, in one line or a note
    try:
        with native_stderr():  # GDCM's and VNL's own messages (the SVD of a NaN position): held, dropped on an error
            ids = sitk.ImageSeriesReader.GetGDCMSeriesIDs(str(p))
            series = {uid: list(sitk.ImageSeriesReader.GetGDCMSeriesFileNames(str(p), uid)) for uid in ids}
            uid, notes = _pick_series(p, series)
            check_series(series[uid])  # each slice's pixel data and geometry, before GDCM reads them
            first = sitk.ImageFileReader()
            first.SetFileName(series[uid][0])
            first.ReadImageInformation()  # one slice's header: the series' size is checked before it is read
            w, h = first.GetSize()[:2]
            check_voxels((w, h, len(series[uid]), first.GetNumberOfComponents()), "the DICOM series")
            reader = sitk.ImageSeriesReader()
            reader.SetFileNames(series[uid])
            reader.MetaDataDictionaryArrayUpdateOn()
            img = reader.Execute()
    finally:
        sitk.ProcessObject.SetGlobalWarningDisplay(shown)
    if img.GetDimension() == 3 and img.GetSize()[2] == 1:
        raise InputError("the DICOM series has a single slice, not a 3-D volume")
    tag = "0020|0032"  # ImagePositionPatient of each slice, in the reader's (sorted) order
    n = len(series[uid])
    if all(reader.HasMetaDataKey(k, tag) for k in range(n)):
        pos = np.array([[float(v) for v in reader.GetMetaData(k, tag).split("\\")] for k in range(n)])
        notes += _spacing_notes(pos)
    return volume_from_sitk(img, signed, notes)


def _spacing_notes(pos: np.ndarray) -> tuple[str, ...]:
    """A note when the slice positions (S, 3), in order, are not evenly spaced (the mean step is used, as ITK does)."""
    steps = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    if len(steps) and np.ptp(steps) > 1e-3 * np.mean(steps):
        return (f"DICOM slice spacing is not uniform ({steps.min():.4g} to {steps.max():.4g} mm; missing slices?): "
                "the mean step is used",)
    return ()


def _read_dicom_pydicom(p: Path, signed: bool) -> Volume:
    """The pydicom fallback: slices sorted along the slice normal, geometry from the patient tags (LPS).

    Index ``i`` runs along a row (ImageOrientationPatient[:3], PixelSpacing[1]), ``j`` down the columns
    (ImageOrientationPatient[3:], PixelSpacing[0]), ``k`` across slices (ImagePositionPatient steps).
    """
    try:
        import pydicom
    except ImportError:
        raise InputError(f"reading a DICOM series needs SimpleITK or pydicom: {_MEDICAL_EXTRA}") from None
    headers: dict[str, list[Any]] = {}
    for q in sorted(q for q in p.iterdir() if q.is_file()):
        try:
            ds = pydicom.dcmread(q, stop_before_pixels=True)
        except Exception:  # noqa: BLE001 - not a DICOM file: skipped, as GDCM does
            continue
        if "ImagePositionPatient" in ds and "PixelSpacing" in ds:
            headers.setdefault(str(ds.get("SeriesInstanceUID", "")), []).append((q, ds))
    uid, notes = _pick_series(p, {u: [str(q) for q, _ in h] for u, h in headers.items()})
    rows = headers[uid]
    check_series([str(q) for q, _ in rows])
    iop = np.asarray(rows[0][1].ImageOrientationPatient, dtype=float)
    normal = np.cross(iop[:3], iop[3:])
    rows.sort(key=lambda r: float(np.dot(normal, np.asarray(r[1].ImagePositionPatient, dtype=float))))
    if len(rows) < 2:
        raise InputError("the DICOM series has a single slice, not a 3-D volume")
    pos = np.array([np.asarray(ds.ImagePositionPatient, dtype=float) for _, ds in rows])
    slices = []
    for q, _ in rows:
        ds = pydicom.dcmread(q)
        slope, inter = float(ds.get("RescaleSlope", 1)), float(ds.get("RescaleIntercept", 0))
        arr = ds.pixel_array
        slices.append(arr if (slope, inter) == (1.0, 0.0) else arr * np.float32(slope) + np.float32(inter))
    data = np.stack(slices).transpose(2, 1, 0)  # (k, row j, column i) -> (i, j, k)
    dr, dc = (float(v) for v in rows[0][1].PixelSpacing)  # row spacing (along j), column spacing (along i)
    A = np.eye(4)
    A[:3, 0], A[:3, 1] = iop[:3] * dc, iop[3:] * dr
    A[:3, 2] = (pos[-1] - pos[0]) / (len(pos) - 1)
    A[:3, 3] = pos[0]
    notes += _spacing_notes(pos)
    A[:3] = LPS_TO_RAS @ A[:3]
    return volume(data, A, signed, scan=True, units="mm", notes=notes)


def read_itk_file(p: Path, *, spacing: Any = None, signed: bool = False, **_: Any) -> Volume:
    """One file SimpleITK reads (``.dcm`` multi-frame, ``.mha``/``.mhd``, ``.nrrd``/``.nhdr``): LPS -> RAS.

    A single DICOM slice is an error naming its directory (the series is the volume).
    """
    if spacing is not None:
        raise InputError("the file has its own geometry; do not pass spacing")
    try:
        import SimpleITK as sitk
    except ImportError:
        raise InputError(f"reading {p.suffix or 'this file'} needs SimpleITK: {_MEDICAL_EXTRA}") from None
    if p.suffix.lower() in (".mhd", ".mha"):
        _check_metaimage_header(p)
    info = sitk.ImageFileReader()
    info.SetFileName(str(p))
    try:
        with native_stderr() as said:  # MetaIO writes "data not read completely" to stderr itself
            info.ReadImageInformation()  # the header only: its size is checked before the voxels are read
            check_voxels(tuple(info.GetSize()) + (info.GetNumberOfComponents(),))
            img = info.Execute()
    except RuntimeError as exc:
        reason = " ".join(said[0].split()) if said and said[0].strip() else str(exc).strip().splitlines()[-1]
        raise InputError(f"SimpleITK cannot read it: {reason[:300]}") from None
    if img.GetDimension() == 2 or (img.GetDimension() == 3 and img.GetSize()[2] == 1):
        if p.suffix.lower() == ".dcm":
            raise InputError(f"one DICOM slice is not a 3-D volume: give the series' directory {p.parent}")
        raise InputError(f"a 2-D image of size {img.GetSize()[:2]} is not a 3-D volume")
    return volume_from_sitk(img, signed)


#: MetaImage keys holding NDims values, or NDims x NDims (MetaIO reads that many whatever the line holds).
_META_VECTORS = ("dimsize", "elementspacing", "elementsize", "offset", "position", "origin", "centerofrotation")
_META_MATRICES = ("transformmatrix", "rotation", "orientation")


def _check_metaimage_header(p: Path) -> None:
    """A MetaImage header's NDims against the lengths of its vectors and matrices, before ITK reads it:
    MetaIO reads NDims values from each such line whatever it holds (NDims = 255 over a 3-value DimSize
    reads past its buffer and crashes the process)."""
    with open(p, "rb") as fh:
        lines = fh.read(1 << 16).decode("latin-1").splitlines()
    fields = {}
    for line in lines:
        key, sep, value = line.partition("=")
        if sep:
            fields.setdefault(key.strip().lower(), value.split())
        if key.strip().lower() == "elementdatafile":
            break  # the header ends here (LOCAL data follow)
    ndims = fields.get("ndims", [])
    if len(ndims) != 1 or not ndims[0].isdigit() or not 1 <= int(ndims[0]) <= 4:
        raise InputError(f"the MetaImage header's NDims is {' '.join(ndims) or 'missing'}: expected 1 to 4")
    n = int(ndims[0])
    for key, want in [(k, n) for k in _META_VECTORS] + [(k, n * n) for k in _META_MATRICES]:
        if key in fields and len(fields[key]) != want:
            raise InputError(f"the MetaImage header's {key} holds {len(fields[key])} values; NDims = {n} needs {want}")
    if "dimsize" not in fields or not all(v.isdigit() and int(v) > 0 for v in fields["dimsize"]):
        raise InputError(f"the MetaImage header's DimSize is {' '.join(fields.get('dimsize', [])) or 'missing'}: "
                         "expected positive integers")


# ------------------------------------------------------------------------------------------ surfaces


def surface(vertices: Any, faces: Any, *, mode: str, force: bool) -> Density:
    """A surface in mm as :func:`invpose.density.as_density` makes a mesh (solid when watertight under
    ``mode="auto"``); ``faces`` None: the vertices as a point set. Vertices are kept as stored (no merging)."""
    import trimesh

    v = real_array(np.asarray(vertices), "the surface vertices")
    if faces is None:
        if mode not in ("auto", "points"):
            raise InputError(f"mode {mode!r} applies to meshes; this file holds only points")
        return points(v.astype(float), None, False, units="mm")
    f = real_array(np.asarray(faces), "the surface triangles")
    if f.ndim != 2 or f.shape[1] != 3:
        raise InputError(f"expected triangles of shape (F, 3), got {f.shape}")
    if len(f) == 0 or len(v) == 0:
        raise InputError(f"the surface is empty ({len(v)} vertices, {len(f)} triangles)")
    if not np.isfinite(v).all():
        raise InputError("the surface vertices contain NaN or infinite values")
    if f.min() < 0 or f.max() >= len(v):
        raise InputError("the surface triangles index vertices that do not exist")
    tm = trimesh.Trimesh(v.astype(float), f.astype(np.int64), process=False)
    out = as_density(tm, mode=mode, force=force)
    return _with_mm(out)


def _with_mm(obj: Density) -> Density:
    from dataclasses import replace

    return replace(obj, units="mm")


def mesh_from_gifti(img: Any, *, mode: str = "auto", force: bool = False) -> Density:
    """A :class:`Mesh` (or PointSet) from a ``nibabel.gifti.GiftiImage``: its NIFTI_INTENT_POINTSET and
    NIFTI_INTENT_TRIANGLE arrays, coordinates as stored (the arrays' coordinate-system transform is not applied)."""
    import nibabel

    code = nibabel.nifti1.intent_codes.code
    pts = [d for d in img.darrays if d.intent == code["pointset"]]
    tri = [d for d in img.darrays if d.intent == code["triangle"]]
    if len(pts) != 1 or len(tri) > 1:
        kinds = sorted({nibabel.nifti1.intent_codes.label[d.intent] for d in img.darrays}) or ["no arrays"]
        raise InputError(f"expected a surface (one NIFTI_INTENT_POINTSET array and at most one NIFTI_INTENT_TRIANGLE), "
                         f"got {len(pts)} pointset and {len(tri)} triangle arrays ({', '.join(kinds)})")
    return surface(pts[0].data, tri[0].data if tri else None, mode=mode, force=force)


#: A GIfTI data array may declare at most this many bytes per byte of its encoded payload (gzip of
#: float coordinates packs 1-3x; an array of zeros declared 10^7 long packs 1000x and decodes to nothing)
GIFTI_RATIO = 100


def _gifti_xml(p: Path) -> bytes:
    """A GIfTI file's XML, bounded before nibabel decodes its arrays: the XML itself (``.gii.gz``: read in
    pieces, at most :data:`~invpose._files.MAX_TEXT_BYTES` decompressed), and each data array's
    declared size (at most :data:`~invpose._files.MAX_VOXELS` elements, and :data:`GIFTI_RATIO` times its
    encoded payload). The file is read once: nibabel parses these bytes."""
    import gzip

    from .._files import MAX_TEXT_BYTES

    opener = gzip.open if p.name.lower().endswith(".gz") else open
    chunks, total = [], 0
    try:
        with opener(p, "rb") as fh:
            while chunk := fh.read(1 << 20):
                total += len(chunk)
                if total > MAX_TEXT_BYTES:
                    raise InputError(f"{p}: decodes to more than {MAX_TEXT_BYTES >> 20} MiB of XML: not a surface "
                                     "this reader takes (a compression bomb?)")
                chunks.append(chunk)
    except (OSError, EOFError) as exc:
        raise InputError(f"{p}: cannot read as GIfTI ({exc})") from None
    xml = b"".join(chunks)
    sizes = {"INT8": 1, "UINT8": 1, "INT16": 2, "UINT16": 2, "INT32": 4, "UINT32": 4, "FLOAT32": 4, "FLOAT64": 8}
    for m in re.finditer(rb"<DataArray\b([^>]*)>(.*?)</DataArray>", xml, re.S):
        attrs = dict(re.findall(rb'(\w+)\s*=\s*"([^"]*)"', m.group(1)))
        try:
            dims = [int(attrs.get(f"Dim{k}".encode(), b"1")) for k in range(int(attrs.get(b"Dimensionality", b"1")))]
        except ValueError:
            raise InputError(f"{p}: a GIfTI data array with a dimension that is not an integer") from None
        n = math.prod(dims)
        if min(dims, default=1) < 0 or n > MAX_VOXELS_GIFTI:
            raise InputError(f"{p}: a GIfTI data array declares {n} values (dims {dims}); at most {MAX_VOXELS_GIFTI}")
        payload = re.search(rb"<Data>(.*?)</Data>", m.group(2), re.S)
        encoded = len(payload.group(1).strip()) if payload else 0
        declared = n * sizes.get(attrs.get(b"DataType", b"NIFTI_TYPE_FLOAT32").split(b"_")[-1].decode(), 8)
        if declared > max(1 << 20, GIFTI_RATIO * encoded):
            raise InputError(f"{p}: a GIfTI data array declares {declared} bytes but holds {encoded} encoded: "
                             "its dimensions do not match its data")
    return xml


def read_gifti(p: Path, *, mode: str, force: bool, **_: Any) -> Density:
    """``.gii`` / ``.gii.gz`` through nibabel: :func:`mesh_from_gifti` (the XML bounded first by
    :func:`_gifti_xml`)."""
    from nibabel.gifti import GiftiImage

    return mesh_from_gifti(GiftiImage.from_bytes(_gifti_xml(p)), mode=mode, force=force)


def read_freesurfer(p: Path, *, mode: str, force: bool, **_: Any) -> Density:
    """A FreeSurfer surface (``lh.pial`` ...) through ``nibabel.freesurfer.read_geometry``: vertices in the
    file's surface (tkregister) RAS mm, as stored."""
    from nibabel.freesurfer import read_geometry

    _check_freesurfer_counts(p)
    coords, faces = read_geometry(str(p))
    return surface(coords, faces, mode=mode, force=force)


def _check_freesurfer_counts(p: Path) -> None:
    """A FreeSurfer surface's vertex and face counts, before nibabel reads them: not negative, and the
    coordinates and faces they declare within the file (nibabel reads a negative count as "all that
    is left", a short file as fewer)."""
    with open(p, "rb") as f:
        head = f.read(1 << 16)
    magic = int.from_bytes(head[:3], "big")
    if magic == 16777214:  # triangles: two text lines, then >i4 counts, >f4 coordinates, >i4 faces
        start = head.find(b"\n", head.find(b"\n", 3) + 1) + 1
        if start <= 0 or len(head) < start + 8:
            raise InputError("the FreeSurfer surface header is truncated")
        nv, nf = (int.from_bytes(head[start + k:start + k + 4], "big", signed=True) for k in (0, 4))
        need = start + 8 + 12 * nv + 12 * nf
    elif magic in (16777215, 16777213):  # quads: 3-byte counts, >i2 (old) or >f4 coordinates, 3-byte indices
        nv, nf = (int.from_bytes(head[k:k + 3], "big") for k in (3, 6))
        need = 9 + (6 if magic == 16777215 else 12) * nv + 12 * nf
    else:
        return  # nibabel names the bad magic number itself
    if nv < 0 or nf < 0:  # zero: the surface is empty, said by surface()
        raise InputError(f"the FreeSurfer surface header declares {nv} vertices and {nf} faces")
    if need > p.stat().st_size:
        raise InputError(f"the FreeSurfer surface header declares {nv} vertices and {nf} faces, {need} bytes, "
                         f"but the file holds {p.stat().st_size} (truncated or damaged)")
