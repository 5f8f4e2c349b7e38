"""Rigid (and affine) world transforms in the files other tools read: ITK, ANTs, FSL, AFNI, FreeSurfer, X5.

Convention: a transform is the 4x4 world (RAS mm, NIfTI's affine) matrix ``M`` of the map from the
*reference* (fixed) image's space to the *moving* image's space, ``x_moving = M x_reference``. It is
what :func:`invpose.align` returns (``x_b = R x_a + t``, A the reference, B the moving image), what
ITK's registration transforms hold (fixed points to moving points, in LPS) and nitransforms' own
convention (``nitransforms.linear.Affine``: reference -> moving, RAS+). Each format's conventions
(LPS, FSL's scaled-voxel coordinates, AFNI's de-obliqued DICOM frame, FreeSurfer's src/dst volume
geometry) come from nitransforms; invpose writes three files itself, each for a measured reason:

* ITK text (``.tfm``/``.txt``) and AFNI (``.aff12.1D``): nitransforms 25.1 prints them with ``%g``
  (six significant digits): 1.3e-5 deg and 1.5e-4 mm lost on a random pose (AFNI 2.7e-5 deg,
  3.9e-4 mm). invpose writes the same matrix with 17 significant digits (what SimpleITK writes).
* ITK HDF5 (``.h5``): nitransforms reads it but does not write a linear one; invpose writes ITK's
  composite layout (``/TransformGroup/0`` a ``CompositeTransform_double_3_3``, ``/1`` the affine),
  the layout ``antsRegistration`` writes and SimpleITK reads.

Suffixes: ``.tfm``/``.txt`` ITK text, ``.h5`` ITK HDF5, ``.mat`` FSL FLIRT (text) unless
``format="itk"`` or ``"ants"`` (then ITK's MATLAB v4 binary, ANTs' ``*GenericAffine.mat``),
``.1D``/``.aff12.1D`` AFNI, ``.lta`` FreeSurfer, ``.x5`` X5. On reading, a ``.mat`` is FSL when it
holds a 4x4 text matrix and ITK/ANTs otherwise.
"""

from __future__ import annotations

import contextlib
import os
import re
import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from ..errors import InputError, one_line
from ._base import native_stderr
from ._hdf5 import check_hdf5, in_child

PathLike = str | os.PathLike[str]

#: Transform formats by name: what each is and the suffixes it is chosen by.
TRANSFORM_FORMATS: dict[str, tuple[str, tuple[str, ...]]] = {
    "itk": ("ITK/SimpleITK/ANTs text (.tfm, .txt), HDF5 (.h5) or MATLAB binary (.mat with format itk)",
            (".tfm", ".txt", ".h5")),
    "ants": ("ANTs: ITK's MATLAB binary .mat (antsRegistration's GenericAffine.mat), or any ITK file",
             ()),
    "fsl": ("FSL FLIRT 4x4 text matrix (.mat): the moving image as -in, the reference as -ref", (".mat",)),
    "afni": ("AFNI 3dAllineate 12-number matrix (.aff12.1D, .1D)", (".aff12.1d", ".1d")),
    "lta": ("FreeSurfer linear transform array (.lta, RAS2RAS; src = the moving image)", (".lta",)),
    "x5": ("X5 (HDF5, nitransforms' own format)", (".x5",)),
}
#: The RAS <-> LPS flip ``diag(-1, -1, 1)`` as a 4x4.
LPS = np.diag([-1.0, -1.0, 1.0, 1.0])
_HINT = "pip install nitransforms (a dependency of invpose: reinstall with pip install invpose)"


@dataclass(frozen=True)
class Grid:
    """An image grid without its voxels: what the transform formats need of an image.

    Attributes
    ----------
    affine : ndarray of shape (4, 4)
        Voxel index ``(i, j, k)`` -> world (RAS mm for NIfTI).
    shape : tuple of int
        The grid's three dimensions.
    lps : bool
        The world frame is a patient frame (NIfTI/DICOM, mm), so ITK files are written in LPS; False
        for arrays and meshes (no patient frame: written as they are).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.io._transforms import Grid
    >>> g = Grid.of(np.zeros((4, 5, 6)))
    >>> g.shape, g.affine[0, 0], g.ndim
    ((4, 5, 6), np.float64(1.0), 3)
    """

    affine: np.ndarray
    shape: tuple[int, int, int]
    lps: bool = True

    @property
    def ndim(self) -> int:
        """3 (nitransforms asks)."""
        return 3

    @classmethod
    def of(cls, obj: Any, lps: bool | None = None) -> Grid:
        """The grid of a :class:`~invpose.density.Volume`, a nibabel image, a path, a Grid or an array.

        ``lps`` by default: True for objects that carry an affine and mm units (a NIfTI/DICOM volume,
        a nibabel image or file), False for bare arrays.
        """
        if isinstance(obj, Grid):
            return obj if lps is None else cls(obj.affine, obj.shape, lps)
        if isinstance(obj, (str, os.PathLike)):
            import nibabel as nib

            try:
                obj = nib.load(os.fspath(obj))
            except Exception as exc:  # nibabel raises several kinds for a file it cannot read
                raise InputError(f"cannot read the image {obj}: {exc}") from None
        if isinstance(obj, np.ndarray):
            aff, patient, shape = np.eye(4), False, obj.shape[:3]
        elif hasattr(obj, "affine") and hasattr(obj, "shape"):
            aff, shape = np.asarray(obj.affine, dtype=float), obj.shape[:3]
            patient = getattr(obj, "units", "mm") == "mm"
        else:
            raise InputError(f"an image grid needs an affine and a shape, got {type(obj).__name__}")
        shape = tuple(int(n) for n in shape)
        if aff.shape != (4, 4) or len(shape) != 3:
            raise InputError("an image grid needs a 4x4 affine and three dimensions")
        return cls(aff, shape, patient if lps is None else bool(lps))  # type: ignore[arg-type]


def _nitransforms() -> ModuleType:
    """Import nitransforms (and its io, linear modules) or raise a one-line :class:`InputError`."""
    try:
        import nitransforms.io
        import nitransforms.linear  # noqa: F401
    except ImportError:
        raise InputError(f"transform files need nitransforms: {_HINT}") from None
    return nitransforms


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """nitransforms' notes ("Reference space not set" where none is needed) kept off the caller's warnings."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", module=r"nitransforms(\.|$)")
        yield


def _suffix(path: Path) -> str:
    name = path.name.lower()
    for long in (".aff12.1d", ".nii.gz"):
        if name.endswith(long):
            return long
    return path.suffix.lower()


def transform_format(path: PathLike, format: str | None = None) -> str:
    """The format a transform file is written in: ``format`` if given, else from the suffix.

    Parameters
    ----------
    path : str or path-like
    format : {"itk", "ants", "fsl", "afni", "lta", "x5"}, optional

    Returns
    -------
    str
        A key of :data:`TRANSFORM_FORMATS`; ``"ants"`` is returned as ``"itk"`` (one family).

    Examples
    --------
    >>> from invpose.io._transforms import transform_format
    >>> [transform_format(p) for p in ("a.tfm", "a.mat", "a.aff12.1D", "a.lta", "a.x5", "a.h5")]
    ['itk', 'fsl', 'afni', 'lta', 'x5', 'itk']
    >>> transform_format("a.mat", "ants")
    'itk'
    """
    if format is not None:
        fmt = str(format).lower()
        if fmt not in TRANSFORM_FORMATS:
            raise InputError(f"unknown transform format {format!r}: one of {', '.join(TRANSFORM_FORMATS)}")
        return "itk" if fmt == "ants" else fmt
    suffix = _suffix(Path(path))
    for fmt, (_, suffixes) in TRANSFORM_FORMATS.items():
        if suffix in suffixes:
            return fmt
    known = sorted({s for _, ss in TRANSFORM_FORMATS.values() for s in ss})
    raise InputError(f"cannot tell the transform format of {Path(path).name}: name it with one of "
                     f"{', '.join(known)} or give the format (itk, ants, fsl, afni, lta, x5)")


def checked_output(path: PathLike, inputs: Iterable[PathLike], allowed: tuple[str, ...] | None) -> Path:
    """The output path, refused if it is one of ``inputs``, has a suffix outside ``allowed`` (None: any),
    or is not a path we may write (:func:`invpose._files.check_output`: a folder that does not exist, a
    directory, FIFO or device)."""
    from .._files import check_output

    out = Path(path)
    if allowed is not None and _suffix(out) not in allowed:
        raise InputError(f"cannot write {out.name}: the file name must end in {', '.join(allowed)}")
    for p in inputs:
        q = Path(p)
        if out.resolve() == q.resolve() or (out.exists() and q.exists() and os.path.samefile(out, q)):
            raise InputError(f"refusing to write over the input file {q}")
    check_output(out)
    return out


def atomic(out: Path, write: Any) -> None:
    """Call ``write(tmp)`` on a temporary file beside ``out`` (same suffix), then move it onto ``out``
    (:func:`invpose._files.atomic_write`, the one writer of every output)."""
    from .._files import atomic_write

    atomic_write(out, write, suffix=_suffix(out))


def check_matrix(matrix: Any) -> np.ndarray:
    """A finite 4x4 affine with last row (0, 0, 0, 1) and an invertible 3x3 part, as float64."""
    m = np.asarray(matrix, dtype=float)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise InputError("a transform must be a finite 4x4 matrix")
    if not np.allclose(m[3], [0.0, 0.0, 0.0, 1.0], atol=1e-9) or abs(np.linalg.det(m[:3, :3])) < 1e-12:
        raise InputError("a transform's last row must be (0, 0, 0, 1) and its 3x3 part invertible")
    return m


def _text(values: Iterable[float]) -> str:
    return " ".join(f"{float(v) + 0.0:.17g}" for v in values)  # + 0.0: no "-0"


def _itk_parameters(m: np.ndarray, lps: bool) -> np.ndarray:
    """ITK's 4x4 (LPS for a patient frame: ``F M F``, nitransforms' ``ITKLinearTransform.from_ras``)."""
    nt = _nitransforms()
    return np.asarray(nt.io.itk.ITKLinearTransform.from_ras(m).structarr["parameters"]) if lps else m


def _write_itk(out: Path, m: np.ndarray, lps: bool, binary: bool) -> None:
    p = _itk_parameters(m, lps)
    suffix = _suffix(out)
    if suffix == ".h5":
        import h5py

        def write(tmp: str) -> None:
            with h5py.File(tmp, "w") as f:
                text = h5py.string_dtype(encoding="ascii")  # ITK reads ASCII strings only
                group = f.create_group("TransformGroup")
                group.create_group("0").create_dataset("TransformType", data=["CompositeTransform_double_3_3"],
                                                       dtype=text)
                one = group.create_group("1")
                one.create_dataset("TransformType", data=["AffineTransform_double_3_3"], dtype=text)
                one.create_dataset("TransformParameters", data=np.r_[p[:3, :3].ravel(), p[:3, 3]])
                one.create_dataset("TransformFixedParameters", data=np.zeros(3))
        atomic(out, write)
    elif binary or suffix == ".mat":
        nt = _nitransforms()
        tf = nt.io.itk.ITKLinearTransform(parameters=p)
        atomic(out, lambda tmp: tf.to_filename(tmp))
    else:
        text = ("#Insight Transform File V1.0\n#Transform 0\nTransform: AffineTransform_double_3_3\n"
                f"Parameters: {_text(np.r_[p[:3, :3].ravel(), p[:3, 3]])}\nFixedParameters: 0 0 0\n")
        atomic(out, lambda tmp: Path(tmp).write_text(text))


def _need(reference: Grid | None, moving: Grid | None, fmt: str) -> tuple[Grid, Grid]:
    if reference is None or moving is None:
        raise InputError(f"a {fmt.upper()} transform needs both volumes, the reference and the moving image: their "
                         "grids define its coordinates (--reference/--moving on the command line)")
    return reference, moving


def write_transform(path: PathLike, matrix: Any, *, format: str | None = None, reference: Any = None,
                    moving: Any = None, lps: bool | None = None, inputs: Iterable[PathLike] = ()) -> Path:
    """Write the world transform ``x_moving = M x_reference`` in the format other tools read.

    Parameters
    ----------
    path : str or path-like
        The file; its suffix picks the format unless ``format`` is given (module docstring). Written
        atomically; never one of ``inputs``.
    matrix : array_like of shape (4, 4)
        ``M`` in world coordinates (RAS mm for NIfTI): reference (fixed, A) points to moving (B) points.
    format : {"itk", "ants", "fsl", "afni", "lta", "x5"}, optional
        Overrides the suffix (``"itk"``/``"ants"`` with ``.mat``: ITK's MATLAB binary, not FSL's).
    reference, moving : Volume, nibabel image, path or :class:`Grid`, optional
        The two images' grids. FSL needs both; AFNI uses them for oblique grids, LTA writes them as its
        ``dst`` (reference) and ``src`` (moving) volume info, X5 stores the reference as its domain.
    lps : bool, optional
        ITK only: write in ITK's LPS frame (``F M F``, ``F = diag(-1, -1, 1)``). Default: the
        reference grid's ``lps`` (True for NIfTI/DICOM), True without a reference.
    inputs : iterable of path-like
        Files never written over.

    Returns
    -------
    Path
        The file written.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from invpose.io._transforms import read_transform, write_transform
    >>> M = np.eye(4); M[:3, 3] = [1.0, 2.0, 3.0]
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_transform(os.path.join(tmp, "a_to_b.tfm"), M)
    ...     print(out.read_text().splitlines()[3])
    ...     print(np.allclose(read_transform(out), M))
    Parameters: 1 0 0 0 1 0 0 0 1 -1 -2 3
    True
    """
    m = check_matrix(matrix)
    fmt_name = None if format is None else str(format).lower()
    fmt = transform_format(path, format)
    allowed = None if format is not None else tuple(s for _, ss in TRANSFORM_FORMATS.values() for s in ss)
    out = checked_output(path, inputs, allowed)
    ref = None if reference is None else Grid.of(reference)
    mov = None if moving is None else Grid.of(moving)
    if fmt == "itk":
        _write_itk(out, m, ref.lps if lps is None and ref is not None else lps is not False,
                   binary=fmt_name in ("itk", "ants") and _suffix(out) == ".mat")
        return out
    with _quiet():
        _write_nitransforms(out, m, fmt, ref, mov)
    return out


def _write_nitransforms(out: Path, m: np.ndarray, fmt: str, ref: Grid | None, mov: Grid | None) -> None:
    """FSL, AFNI, LTA and X5 through nitransforms' own conversions."""
    nt = _nitransforms()
    if fmt == "fsl":
        ref, mov = _need(ref, mov, fmt)
        tf = nt.io.fsl.FSLLinearTransform.from_ras(m, moving=mov, reference=ref)
        atomic(out, lambda tmp: tf.to_filename(tmp))
    elif fmt == "afni":
        p = np.asarray(nt.io.afni.AFNILinearTransform.from_ras(m, moving=mov, reference=ref).structarr["parameters"])
        text = f"# 3dvolreg matrices (DICOM-to-DICOM, row-by-row):\n{_text(p[:3, :].ravel())}\n"
        atomic(out, lambda tmp: Path(tmp).write_text(text))
    elif fmt == "lta":  # FreeSurfer: the matrix maps src RAS to dst RAS; src = moving (--mov), dst = reference
        tf = nt.io.lta.FSLinearTransform.from_ras(m, reference=mov, moving=ref)
        atomic(out, lambda tmp: tf.to_filename(tmp))
    else:  # x5
        xfm = nt.linear.Affine(m, reference=ref)
        atomic(out, lambda tmp: xfm.to_filename(tmp, fmt="X5"))


def _is_fsl_text(path: Path) -> bool:
    """A ``.mat`` holding a 4x4 text matrix (FSL), not ITK's MATLAB binary."""
    head = path.read_bytes()[:4096]
    try:
        rows = [r.split() for r in head.decode("ascii").splitlines() if r.strip()]
        return len(rows) == 4 and all(len(r) == 4 for r in rows) and all(float(v) == float(v) for r in rows for v in r)
    except (UnicodeDecodeError, ValueError):
        return False


def _read_itk_sitk(sitk: ModuleType, path: Path, lps: bool) -> np.ndarray:
    """Any linear ITK transform (affine, Euler, versor, similarity, composites of them) as a world 4x4,
    found by mapping the origin and the unit vectors, and checked on a fifth point."""
    if path.suffix.lower() in (".h5", ".hdf5"):
        check_hdf5(path)
    try:
        with native_stderr():  # ITK's own messages on stderr: held, dropped when the read fails
            tx = sitk.ReadTransform(str(path))
    except UnicodeDecodeError:  # SimpleITK decodes its message, which quotes the file's bytes
        raise InputError(f"SimpleITK cannot read the transform {path.name}: it is not an ITK transform file "
                         "(bytes that are not text where text belongs)") from None
    except RuntimeError as exc:  # the "ITK ERROR" line says why (the last one may list registered transforms)
        lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()] or ["unknown error"]
        why = next((ln for ln in lines if "ERROR" in ln), lines[-1])
        why = re.sub(r"^ITK ERROR: \S+\(0x[0-9a-fA-F]+\): ", "", why)
        raise InputError(f"SimpleITK cannot read the transform {path.name}: {why[:300]}") from None
    f = LPS[:3, :3] if lps else np.eye(3)
    pts = np.vstack([np.zeros(3), 100.0 * np.eye(3), [37.0, -53.0, 71.0]])
    mapped = np.array([f @ np.array(tx.TransformPoint((f @ p).tolist())) for p in pts])
    m = np.eye(4)
    m[:3, 3] = mapped[0]
    m[:3, :3] = (mapped[1:4] - mapped[0]).T / 100.0
    if not np.isfinite(mapped).all():
        raise InputError(f"{path.name}: its transform maps points to NaN or infinity (damaged parameters)")
    if not np.allclose(m[:3, :3] @ pts[4] + m[:3, 3], mapped[4], atol=1e-6 * (1 + np.abs(mapped[4]).max())):
        raise InputError(f"{path.name} is not a linear transform (a displacement field?): only linear ones are read")
    return m


def read_transform(path: PathLike, *, format: str | None = None, reference: Any = None, moving: Any = None,
                   lps: bool | None = None) -> np.ndarray:
    """Read a linear transform file as the world matrix ``x_moving = M x_reference`` (RAS mm).

    ITK files (``.tfm``, ``.txt``, ``.h5``, ITK ``.mat``) are read by SimpleITK when it is installed
    (full precision; every linear ITK transform type, composites included), else by nitransforms
    (affine types only; its text reader keeps float32 precision). The other formats by nitransforms.

    Parameters
    ----------
    path : str or path-like
    format : {"itk", "ants", "fsl", "afni", "lta", "x5"}, optional
        Default: from the suffix (a ``.mat``: FSL when it is a 4x4 text matrix, else ITK).
    reference, moving : Volume, nibabel image, path or :class:`Grid`, optional
        FSL needs both; AFNI uses them for oblique grids.
    lps : bool, optional
        ITK only: the file is in LPS (default: the reference grid's ``lps``, True without one).

    Returns
    -------
    ndarray of shape (4, 4)

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from invpose.io._transforms import read_transform, write_transform
    >>> M = np.eye(4); M[:3, 3] = [1.0, 2.0, 3.0]
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_transform(os.path.join(tmp, "a_to_b.x5"), M)
    ...     print(np.allclose(read_transform(out), M))
    True
    """
    from .._files import existing_input

    p = existing_input(path)
    fmt = transform_format(p, format)
    if format is None and _suffix(p) == ".mat" and not _is_fsl_text(p):
        fmt = "itk"
    ref = None if reference is None else Grid.of(reference)
    mov = None if moving is None else Grid.of(moving)
    flip = ref.lps if lps is None and ref is not None else lps is not False
    if _suffix(p) in (".h5", ".hdf5", ".x5"):  # HDF5: libhdf5 may never return on a damaged file
        return in_child(_read, p, fmt, ref, mov, flip)
    return _read(p, fmt, ref, mov, flip)


def _read(p: Path, fmt: str, ref: Grid | None, mov: Grid | None, flip: bool) -> np.ndarray:
    """:func:`read_transform` once the format, the grids and the frame are known."""
    if fmt == "itk":
        try:
            import SimpleITK as sitk
        except ImportError:
            sitk = None
        if sitk is not None:
            return _read_itk_sitk(sitk, p, flip)
    if fmt == "fsl":
        ref, mov = _need(ref, mov, fmt)
    nt = _nitransforms()
    try:
        with _quiet(), np.errstate(over="raise", invalid="raise"):  # 1e300 cast to float32: an error, not inf
            if fmt == "x5":
                m = nt.linear.Affine.from_filename(str(p), fmt="X5").matrix
            else:
                m = nt.linear.load(str(p), fmt=fmt, reference=ref, moving=mov).matrix
    except (nt.io.TransformIOError, ValueError, KeyError, OSError, AssertionError, IndexError, TypeError,
            RuntimeError, AttributeError, FloatingPointError) as exc:  # h5py: RuntimeError on a damaged X5
        why = one_line(exc) or type(exc).__name__
        raise InputError(f"cannot read {p.name} as a {fmt.upper()} transform: {why[:300]}") from None
    m = np.asarray(m, dtype=float)
    if m.shape != (4, 4):
        raise InputError(f"{p.name} holds {m.shape[0] if m.ndim == 3 else 'no'} transforms; one is read")
    if fmt == "itk" and not flip:
        m = LPS @ m @ LPS  # nitransforms always reads ITK as LPS
    return check_matrix(m)


def transform_difference(m1: Any, m2: Any, reference: Any = None) -> dict[str, Any]:
    """How far apart two world transforms are: the rotation angle between them and the displacement
    ``|M1 x - M2 x|`` at the reference grid's centre and 8 corners (voxel centres at the extremes).

    Parameters
    ----------
    m1, m2 : array_like of shape (4, 4)
    reference : Volume, nibabel image, path or :class:`Grid`, optional
        Without one, the points are the world origin only.

    Returns
    -------
    dict
        ``rotation_deg`` (angle of the orthogonal polar factors' relative rotation; 180 where one is a
        reflection and the other not), ``displacement`` (``centre``, ``max``, ``mean``, world units),
        ``points`` (how many).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.io._transforms import transform_difference
    >>> shift = np.eye(4); shift[:3, 3] = [0.0, 0.0, 2.0]
    >>> d = transform_difference(np.eye(4), shift)
    >>> d["rotation_deg"], d["displacement"]["max"]
    (0.0, 2.0)
    """
    from ..rotations import angle_between

    a, b = check_matrix(m1), check_matrix(m2)

    def polar(m: np.ndarray) -> np.ndarray:
        u, _, vt = np.linalg.svd(m[:3, :3])
        return u @ vt

    if reference is None:
        pts = np.zeros((1, 3))
    else:
        g = Grid.of(reference)
        n = np.array(g.shape, dtype=float) - 1
        ijk = np.vstack([n / 2, np.array(np.meshgrid(*[[0.0, v] for v in n], indexing="ij")).reshape(3, -1).T])
        pts = ijk @ g.affine[:3, :3].T + g.affine[:3, 3]
    d = np.linalg.norm(pts @ (a[:3, :3] - b[:3, :3]).T + (a[:3, 3] - b[:3, 3]), axis=1)
    return {"rotation_deg": float(angle_between(polar(a), polar(b))),
            "displacement": {"centre": float(d[0]), "max": float(d.max()), "mean": float(d.mean())},
            "points": int(len(pts))}
