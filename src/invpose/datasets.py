"""Built-in sample objects: generated, deterministic, clearly asymmetric (the product never needs files).

Three families, each with an ``"asymmetric"`` and an ``"isotropic"`` variant:

* :func:`sample_mesh`: a watertight, star-shaped solid (an icosphere pushed out by four smooth bumps
  with fixed coefficients). It has no rotational or mirror symmetry, well separated inertia
  eigenvalues and third-order moments well away from zero. ``"isotropic"`` is the same solid after the
  volume-preserving linear map ``A = det(S)^(1/6) S^(-1/2)`` that whitens its exact second central
  moments ``S``: its inertia is a sphere (principal axes undefined), its third order still asymmetric.
* :func:`sample_points`: a weighted point cloud drawn from a fixed mixture of anisotropic Gaussians
  (deterministic for a given ``seed``), and its exactly whitened variant.
* :func:`sample_blobs` / :func:`sample_volume`: a sum of anisotropic Gaussian blobs (an analytic density,
  :class:`GaussianBlobs`) and its samples on a voxel grid, with a margin of at least eight standard
  deviations to the border of the grid.

:func:`rotoreflected_volume` makes a moved copy ``x -> f(R^T (x - t))`` of either an analytic density
(exact: evaluated at the moved coordinates) or a sampled :class:`~invpose.density.Volume` (real
resampling with :func:`scipy.ndimage.affine_transform`). Random rotoreflections come from
:func:`invpose.rotations.random_rotoreflection`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import trimesh
from scipy import ndimage
from scipy.spatial.transform import Rotation

from .density import Volume, affine_from_spacing
from .errors import InputError

Kind = Literal["asymmetric", "isotropic"]

__all__ = [
    "GaussianBlobs",
    "sample_mesh",
    "sample_points",
    "sample_blobs",
    "sample_volume",
    "rotoreflected_volume",
    "volume_center",
    "whitening_map",
]

# Fixed bumps of the sample mesh: r(u) = 1 + sum_k a_k exp((u . d_k - 1) / w_k^2) on unit directions u.
# Chosen (once, by a small search) for well separated inertia eigenvalues (gaps >= 20 % of the largest)
# and a chiral third-order tensor, before and after whitening; the tests check both properties on the generated mesh.
_BUMP_DIRECTIONS = np.array(
    [[0.24, 1.14, -1.29], [-0.87, -0.44, 0.91], [-2.12, 0.03, -0.48], [1.41, -0.79, 0.75]]
)
_BUMP_AMPLITUDES = np.array([0.51, 0.23, 0.47, 0.77])
_BUMP_WIDTHS = np.array([0.60, 0.60, 0.43, 0.65])
_ICOSPHERE_SUBDIVISIONS = 4  # 2562 vertices, 5120 faces

# Gaussian mixture of the sample point cloud: means, per-axis standard deviations, fractions.
_CLUSTER_MEANS = np.array([[0.0, 0.0, 0.0], [1.6, 0.3, -0.2], [-0.5, 1.3, 0.4], [0.3, -0.7, 1.2]])
_CLUSTER_SIGMAS = np.array([[0.8, 0.5, 0.3], [0.3, 0.4, 0.2], [0.25, 0.2, 0.45], [0.2, 0.35, 0.15]])
_CLUSTER_FRACTIONS = np.array([0.4, 0.25, 0.2, 0.15])

# Gaussian blobs of the sample volume, in units of the grid's half-extent ("u" space, the grid is
# [-1, 1]^3): centres, principal standard deviations, fixed orientations (rotation vectors), peaks.
_BLOB_CENTERS = np.array([[-0.08, -0.05, 0.0], [0.2, 0.06, -0.08], [-0.05, 0.22, 0.1], [0.06, -0.12, 0.2]])
_BLOB_SIGMAS = np.array([[0.11, 0.07, 0.05], [0.06, 0.05, 0.04], [0.05, 0.07, 0.04], [0.04, 0.05, 0.06]])
_BLOB_ROTVECS = np.array([[0.3, -0.2, 0.5], [1.0, 0.4, -0.3], [-0.6, 0.9, 0.2], [0.2, 0.1, -1.1]])
_BLOB_PEAKS = np.array([1.0, 0.8, 0.6, 0.5])


def _check_kind(kind: str) -> None:
    if kind not in ("asymmetric", "isotropic"):
        raise InputError(f"unknown sample kind {kind!r}: use 'asymmetric' or 'isotropic'")


def whitening_map(covariance: np.ndarray) -> np.ndarray:
    """The volume-preserving whitening map ``A = det(S)^(1/6) S^(-1/2)`` of a covariance ``S``.

    Parameters
    ----------
    covariance : ndarray of shape (3, 3)
        Symmetric positive definite.

    Returns
    -------
    ndarray of shape (3, 3)
        Symmetric, ``det(A) = 1`` and ``A S A^T = det(S)^(1/3) I`` (isotropic).

    Examples
    --------
    >>> from invpose.datasets import whitening_map
    >>> S = np.diag([4.0, 1.0, 0.25])
    >>> A = whitening_map(S)
    >>> round(float(np.linalg.det(A)), 12), bool(np.allclose(A @ S @ A.T, np.eye(3)))
    (1.0, True)
    """
    s = 0.5 * (np.asarray(covariance, dtype=float) + np.asarray(covariance, dtype=float).T)
    evals, evecs = np.linalg.eigh(s)
    if evals[0] <= 0:
        raise InputError("the covariance is not positive definite: the object is flat")
    scale = np.prod(evals) ** (1.0 / 6.0)
    return scale * (evecs / np.sqrt(evals)) @ evecs.T


# ----------------------------------------------------------------------------------------- meshes


def _bumpy_sphere() -> trimesh.Trimesh:
    ico = trimesh.creation.icosphere(subdivisions=_ICOSPHERE_SUBDIVISIONS)
    u = ico.vertices / np.linalg.norm(ico.vertices, axis=1)[:, None]
    dirs = _BUMP_DIRECTIONS / np.linalg.norm(_BUMP_DIRECTIONS, axis=1)[:, None]
    radius = 1.0 + (_BUMP_AMPLITUDES * np.exp((u @ dirs.T - 1.0) / _BUMP_WIDTHS**2)).sum(axis=1)
    # a radial deformation with r > 0 keeps every triangle's orientation seen from the origin: the
    # result is star-shaped, watertight and consistently outward-oriented
    return trimesh.Trimesh(u * radius[:, None], np.array(ico.faces), process=False)


def _solid_covariance(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    """Exact centre of mass (3,) and second central moments / volume (3, 3) of a watertight mesh."""
    props = mesh.mass_properties  # exact polyhedral integrals (trimesh.triangles.mass_properties)
    inertia = np.asarray(props.inertia)  # about the centre of mass, unit density
    # inertia = trace(C) I - C with C = integral (x - c)(x - c)^T dV  =>  C = trace(inertia)/2 I - inertia
    second = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    return np.asarray(props.center_mass, dtype=float), second / float(props.volume)


def sample_mesh(kind: Kind = "asymmetric") -> trimesh.Trimesh:
    """A watertight, clearly asymmetric sample solid, centred at its centre of mass.

    Parameters
    ----------
    kind : {"asymmetric", "isotropic"}
        ``"asymmetric"``: inertia eigenvalues well separated. ``"isotropic"``: the same solid after
        :func:`whitening_map` of its exact solid covariance, so the inertia is isotropic up to float
        rounding (principal axes undefined); still chiral in third order.

    Returns
    -------
    trimesh.Trimesh
        2562 vertices, 5120 faces, about unit size; watertight, outward oriented; a new object each call.

    Examples
    --------
    >>> from invpose.datasets import sample_mesh
    >>> mesh = sample_mesh()
    >>> len(mesh.vertices), len(mesh.faces), bool(mesh.is_watertight)
    (2562, 5120, True)
    >>> print(np.round(mesh.center_mass, 9) + 0.0)
    [0. 0. 0.]
    """
    _check_kind(kind)
    mesh = _bumpy_sphere()
    centre, cov = _solid_covariance(mesh)
    vertices = mesh.vertices - centre
    if kind == "isotropic":
        vertices = vertices @ whitening_map(cov).T
    return trimesh.Trimesh(vertices, np.array(mesh.faces), process=False)


# ------------------------------------------------------------------------------------ point sets


def sample_points(kind: Kind = "asymmetric", n: int = 2000, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A weighted, asymmetric point cloud centred at its weighted mean.

    Parameters
    ----------
    kind : {"asymmetric", "isotropic"}
        ``"isotropic"`` whitens the weighted covariance exactly (:func:`whitening_map`).
    n : int
        Number of points (>= 10).
    seed : int
        Seed of :func:`numpy.random.default_rng`; the same seed gives the same cloud.

    Returns
    -------
    points : ndarray of shape (n, 3)
        Centred at their weighted mean.
    weights : ndarray of shape (n,)
        Positive, in [0.5, 1.5).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> pts, w = sample_points(n=500)
    >>> pts.shape, bool(np.allclose(w @ pts, 0.0)), bool(np.array_equal(pts, sample_points(n=500)[0]))
    ((500, 3), True, True)
    """
    _check_kind(kind)
    if int(n) < 10:
        raise InputError(f"sample_points needs n >= 10, got {n}")
    n = int(n)
    rng = np.random.default_rng(seed)
    counts = np.floor(_CLUSTER_FRACTIONS * n).astype(int)
    counts[0] += n - counts.sum()
    labels = np.repeat(np.arange(len(counts)), counts)
    points = _CLUSTER_MEANS[labels] + rng.standard_normal((n, 3)) * _CLUSTER_SIGMAS[labels]
    weights = rng.uniform(0.5, 1.5, n)
    points = points - weights @ points / weights.sum()
    if kind == "isotropic":
        cov = (points * weights[:, None]).T @ points / weights.sum()
        points = points @ whitening_map(cov).T
    return points, weights


# ---------------------------------------------------------------------------------------- volumes


@dataclass(frozen=True, eq=False)
class GaussianBlobs:
    """An analytic density: ``f(x) = sum_k peak_k exp(-(x - m_k)^T S_k^-1 (x - m_k) / 2)``.

    Attributes
    ----------
    means : ndarray of shape (K, 3)
        The blobs' centres ``m_k``, world coordinates.
    covariances : ndarray of shape (K, 3, 3)
        Their covariances ``S_k`` (symmetric positive definite).
    peaks : ndarray of shape (K,)
        Their peak values.

    Examples
    --------
    >>> from invpose.datasets import GaussianBlobs
    >>> blob = GaussianBlobs(np.zeros((1, 3)), np.eye(3)[None] * 4.0, np.array([1.0]))
    >>> float(blob(np.zeros((1, 3)))[0]), round(float(blob.masses[0]), 6)  # peak 1, mass (2 pi)^1.5 * 8
    (1.0, 125.99688)
    >>> print(blob.moved(np.eye(3), [1.0, 2.0, 3.0]).mean)
    [1. 2. 3.]
    """

    means: np.ndarray
    covariances: np.ndarray
    peaks: np.ndarray

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Evaluate at world points ``x`` of shape (..., 3); returns shape (...)."""
        x = np.asarray(x, dtype=float)
        out = np.zeros(x.shape[:-1])
        for mean, cov, peak in zip(self.means, self.covariances, self.peaks):
            d = x - mean
            q = np.einsum("...i,...i->...", d @ np.linalg.inv(cov), d)
            out += peak * np.exp(-0.5 * q)
        return out

    @property
    def masses(self) -> np.ndarray:
        """Integral of each blob, shape (K,): ``peak (2 pi)^(3/2) sqrt(det S)``."""
        return self.peaks * (2.0 * np.pi) ** 1.5 * np.sqrt(np.linalg.det(self.covariances))

    @property
    def mean(self) -> np.ndarray:
        """Centre of mass of the whole density, shape (3,)."""
        return self.masses @ self.means / self.masses.sum()

    @property
    def covariance(self) -> np.ndarray:
        """Second central moments / mass, shape (3, 3) (exact, mixture formula)."""
        w = self.masses / self.masses.sum()
        d = self.means - self.mean
        return np.einsum("k,kij->ij", w, self.covariances) + np.einsum("k,ki,kj->ij", w, d, d)

    def moved(self, rotation: np.ndarray, translation: np.ndarray) -> GaussianBlobs:
        """The exact moved copy ``x -> f(R^T (x - t))`` (means ``R m + t``, covariances ``R S R^T``)."""
        r = np.asarray(rotation, dtype=float)
        t = np.asarray(translation, dtype=float)
        return GaussianBlobs(self.means @ r.T + t, r @ self.covariances @ r.T, self.peaks.copy())

    def sample(self, shape: tuple[int, int, int], affine: np.ndarray | None = None, dtype: Any = np.float64) -> Volume:
        """Sample at the voxel centres of a grid of ``shape`` with 4x4 ``affine`` (identity by default)."""
        return Volume(_evaluate_on_grid(self, shape, affine, dtype), affine=_affine_or_identity(affine))


def _affine_or_identity(affine: np.ndarray | None) -> np.ndarray:
    return np.eye(4) if affine is None else np.asarray(affine, dtype=float)


def _check_shape(shape: Any) -> tuple[int, int, int]:
    shp = tuple(int(s) for s in np.atleast_1d(shape))
    if len(shp) != 3 or min(shp) < 2:
        raise InputError(f"a grid shape must be three sizes >= 2, got {shape}")
    return shp  # type: ignore[return-value]


def _evaluate_on_grid(
    f: Callable[[np.ndarray], np.ndarray], shape: Any, affine: np.ndarray | None, dtype: Any
) -> np.ndarray:
    """Evaluate ``f`` at the world coordinates of every voxel centre, slab by slab along axis 0."""
    shape = _check_shape(shape)
    aff = _affine_or_identity(affine)
    out = np.empty(shape, dtype=dtype)
    jk = np.stack(np.meshgrid(np.arange(shape[1]), np.arange(shape[2]), indexing="ij"), axis=-1)
    plane = jk.reshape(-1, 2) @ aff[:3, 1:3].T + aff[:3, 3]  # world coords of slab i = 0, (J*K, 3)
    step = max(1, 2**20 // plane.shape[0])
    for i0 in range(0, shape[0], step):
        i = np.arange(i0, min(i0 + step, shape[0]))
        pts = plane[None, :, :] + i[:, None, None] * aff[:3, 0]
        out[i0 : i0 + len(i)] = np.asarray(f(pts)).reshape(len(i), shape[1], shape[2])
    if np.issubdtype(out.dtype, np.floating):
        # Far Gaussian tails (and their products with small moment weights) are subnormal numbers,
        # which slow BLAS (and so the moments) ~3-8x; below sqrt(tiny) (1e-19 in float32) of the
        # peak (~1) they change no moment measurably, so they are flushed to zero.
        out[np.abs(out) < np.sqrt(np.finfo(out.dtype).tiny)] = 0
    return out


def volume_center(shape: tuple[int, int, int], affine: np.ndarray | None = None) -> np.ndarray:
    """World coordinates (3,) of the centre of a grid: the image of the index ``(shape - 1) / 2``.

    Parameters
    ----------
    shape : tuple of 3 ints
        The grid's shape.
    affine : ndarray of shape (4, 4), optional
        Index -> world; the identity by default.

    Returns
    -------
    ndarray of shape (3,)
        ``affine @ ((shape - 1) / 2, 1)``.

    Examples
    --------
    >>> from invpose.datasets import volume_center
    >>> print(volume_center((10, 20, 31), np.diag([2.0, 1.0, 1.0, 1.0])))
    [ 9.   9.5 15. ]
    """
    aff = _affine_or_identity(affine)
    return aff[:3, :3] @ ((np.asarray(_check_shape(shape), dtype=float) - 1.0) / 2.0) + aff[:3, 3]


def sample_blobs(
    kind: Kind = "asymmetric", shape: tuple[int, int, int] = (64, 64, 64), spacing: Any = 1.0
) -> GaussianBlobs:
    """The analytic density behind :func:`sample_volume`, in the world coordinates of that grid.

    The blobs are defined on ``[-1, 1]^3`` scaled to the grid's half-extents, then shifted so the
    density's centre of mass is the grid centre. Every blob's centre lies at least eight of its
    standard deviations inside the grid (for ``"isotropic"`` too), so truncation is below 1e-13.

    Parameters
    ----------
    kind : {"asymmetric", "isotropic"}
        ``"isotropic"`` applies :func:`whitening_map` of the analytic covariance about the centre.
    shape : tuple of 3 ints
        The grid's shape.
    spacing : float or (3,) floats
        Voxel size in world units along axes 0, 1, 2 (the grid's affine is ``diag(spacing, 1)``).

    Returns
    -------
    GaussianBlobs
        Callable on world points (..., 3); its centre of mass is the grid centre.

    Examples
    --------
    >>> from invpose.datasets import sample_blobs, volume_center
    >>> blobs = sample_blobs(shape=(32, 32, 32))
    >>> centre = volume_center((32, 32, 32))
    >>> bool(blobs(centre[None])[0] > 0), float(blobs(np.array([[-100.0, 0.0, 0.0]]))[0])
    (True, 0.0)
    """
    _check_kind(kind)
    aff = affine_from_spacing(spacing)
    shape = _check_shape(shape)
    half = np.diag(aff[:3, :3]) * (np.asarray(shape) - 1.0) / 2.0
    rots = Rotation.from_rotvec(_BLOB_ROTVECS).as_matrix()
    cov_u = np.einsum("kij,kj,klj->kil", rots, _BLOB_SIGMAS**2, rots)
    blobs = GaussianBlobs(_BLOB_CENTERS * half, half[:, None] * cov_u * half[None, :], _BLOB_PEAKS.copy())
    centre = volume_center(shape, aff)
    a = whitening_map(blobs.covariance) if kind == "isotropic" else np.eye(3)
    return GaussianBlobs((blobs.means - blobs.mean) @ a.T + centre, a @ blobs.covariances @ a.T, blobs.peaks)


def sample_volume(
    kind: Kind = "asymmetric",
    shape: tuple[int, int, int] = (64, 64, 64),
    spacing: Any = 1.0,
    dtype: Any = np.float64,
) -> Volume:
    """A smooth asymmetric density sampled at voxel centres: :func:`sample_blobs` on its grid.

    Parameters
    ----------
    kind : {"asymmetric", "isotropic"}
        As :func:`sample_blobs`.
    shape : tuple of 3 ints
        The grid's shape.
    spacing : float or (3,) floats
        Voxel size along axes 0, 1, 2.
    dtype : numpy dtype
        The data's floating type.

    Returns
    -------
    Volume
        ``data`` of ``shape`` and ``dtype``, ``affine = diag(spacing, 1)``.

    Examples
    --------
    >>> from invpose.datasets import sample_volume
    >>> vol = sample_volume(shape=(16, 20, 24), spacing=(1.0, 1.0, 2.0), dtype=np.float32)
    >>> vol.shape, vol.data.dtype, float(vol.affine[2, 2])
    ((16, 20, 24), dtype('float32'), 2.0)
    """
    aff = affine_from_spacing(spacing)
    return sample_blobs(kind, shape, spacing).sample(shape, aff, dtype)


def rotoreflected_volume(
    source: Volume | np.ndarray | Callable[[np.ndarray], np.ndarray],
    rotation: np.ndarray,
    translation: np.ndarray,
    shape: tuple[int, int, int] | None = None,
    *,
    affine: np.ndarray | None = None,
    order: int = 1,
    dtype: Any = np.float64,
) -> Volume:
    """The moved copy ``g(x) = f(R^T (x - t))`` of a density, on a voxel grid, in world coordinates.

    ``g`` is the object carried by ``x_B = R x_A + t``: ``align(f, g)`` should return ``(R, t)``.
    To turn an object about the grid centre ``c`` use ``t = c - R c`` (:func:`volume_center`).

    Parameters
    ----------
    source : callable, Volume or ndarray of shape (I, J, K)
        A callable (e.g. :class:`GaussianBlobs`) taking world points (..., 3) is evaluated at the moved
        coordinates (exact). A Volume (or an array, identity affine) is resampled with
        :func:`scipy.ndimage.affine_transform` (spline ``order``, zero outside); for ``order > 1`` the
        spline's small negative overshoots are clipped to 0 unless the volume is ``signed``.
    rotation : ndarray of shape (3, 3)
        ``R`` (orthogonal; a reflection if ``det(R) = -1``).
    translation : ndarray of shape (3,)
        ``t``, world units.
    shape : tuple of 3 ints, optional
        Output grid shape; required for a callable, the source's shape by default.
    affine : ndarray of shape (4, 4), optional
        Output grid index -> world; the source's affine by default (identity for a callable).
    order : int
        Spline order for resampling a sampled volume (0 to 5; 1 = trilinear, 3 = cubic).
    dtype : numpy dtype
        Output dtype for a callable source (a resampled volume keeps the source's float dtype).

    Returns
    -------
    Volume
        The moved copy on the output grid (``scan=False``).

    Examples
    --------
    >>> from invpose.datasets import rotoreflected_volume, sample_blobs, volume_center
    >>> from invpose.rotations import angle_between, matrix_from_rotvec
    >>> shape = (24, 24, 24)
    >>> blobs, c = sample_blobs(shape=shape), volume_center(shape)
    >>> R = matrix_from_rotvec([0.0, 0.0, 0.4])
    >>> a = rotoreflected_volume(blobs, np.eye(3), np.zeros(3), shape)
    >>> b = rotoreflected_volume(blobs, R, c - R @ c, shape)
    >>> bool(angle_between(invpose.align(a, b).rotation, R) < 0.5)  # degrees; sampling limits it
    True
    """
    r = np.asarray(rotation, dtype=float)
    t = np.asarray(translation, dtype=float).reshape(3)
    if r.shape != (3, 3) or not np.allclose(r.T @ r, np.eye(3), atol=1e-9):
        raise InputError("rotation must be an orthogonal 3x3 matrix")
    inverse = np.eye(4)
    inverse[:3, :3] = r.T
    inverse[:3, 3] = -r.T @ t
    if callable(source) and not isinstance(source, (Volume, np.ndarray)):
        if shape is None:
            raise InputError("a grid shape is needed to sample a density function")
        out_aff = _affine_or_identity(affine)

        def moved(x: np.ndarray) -> np.ndarray:
            return source(x @ inverse[:3, :3].T + inverse[:3, 3])

        return Volume(_evaluate_on_grid(moved, shape, out_aff, dtype), affine=out_aff)
    vol = source if isinstance(source, Volume) else Volume(np.asarray(source))
    out_shape = vol.shape if shape is None else _check_shape(shape)
    out_aff = vol.affine if affine is None else np.asarray(affine, dtype=float)
    m = np.linalg.inv(vol.affine) @ inverse @ out_aff  # output index -> source index
    data = np.asarray(vol.data)
    if not np.issubdtype(data.dtype, np.floating):
        data = data.astype(np.float64)
    out = ndimage.affine_transform(
        data, m[:3, :3], offset=m[:3, 3], output_shape=out_shape, order=order, mode="constant", cval=0.0
    )
    if order > 1 and not vol.signed:
        np.maximum(out, 0.0, out=out)
    return Volume(out, affine=out_aff, signed=vol.signed)
