"""Kanatani's camera-rotation features of an image: invariant measure, C, a, B and higher weights.

Source: Kanatani (1987), Secs. 2-6 and App. C. With image coordinates ``(x, y)`` measured
from the principal point (x right, y down), ``v = (x, y, f)``, ``r = |v|`` and ``n = v / r``:

* invariant measure ``rho = r^-3`` (eq. 5.12; ``f rho dx dy`` is the solid angle of a pixel),
* invariant area ``C = f^3 int F rho`` (eq. 6.3), a scalar,
* vector ``a = int F x_i r^-4`` i.e. ``int F n rho`` (eq. 6.5), ``a' = R^T a``,
* tensor ``B = int F v v^T r^-5`` i.e. ``int F n n^T rho`` (eq. 6.7), ``B' = R^T B R``,
* higher weights (eq. C.22): ``m_l = F_l(n) rho`` with ``F_l`` the spherical harmonics of degree l; they
  are the traceless (harmonic) parts of the moment tensors ``M_l = int F n^{(x)l} rho``. We store the
  full symmetric tensor ``T = M_3`` (3, 3, 3), which transforms as ``T'_ijk = R_ai R_bj R_ck T_abc``;
  its trace ``T_iik`` equals ``a`` exactly (``n . n = 1``), its traceless part has weight 3.

Note: ``Tr B = C / f^3`` identically, so the invariants ``C`` and ``Tr(B)`` of eq. (7.4) are one and the
same up to the factor ``f^3`` (Kanatani's table prints equal values for f = 1).

Integration: the image is a piecewise-constant function (each pixel a unit square centred at its
integer coordinate, value = the pixel value; for an anti-aliased mask that value is the coverage).
Each pixel's square is integrated with a 3 x 3 Gauss-Legendre rule, so partially covered boundary
pixels carry the exact pixel-area integral of the smooth weights, not a pixel-centre sample. The sum
over rows is contracted through a Chebyshev interpolant in ``y`` (the weights are analytic with their
nearest singularity at ``|y| = sqrt(x^2 + f^2)``): the number of nodes is chosen for 1e-15 relative
interpolation error, so the result equals the full 9-point-per-pixel sum to rounding, at the cost of
one (n x H) @ (H x W) product.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from functools import lru_cache
from itertools import combinations_with_replacement

import numpy as np

from ..errors import InputError

__all__ = ["Features", "rotation_features", "harmonic_part", "rotate_tensor", "rotation_invariants"]

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(3)
_GAUSS_X = _GAUSS_X / 2.0
_GAUSS_W = _GAUSS_W / 2.0


@dataclass(frozen=True)
class Features:
    """Camera-rotation features of one image (Kanatani (1987), eqs. (6.3), (6.5), (6.7), (C.22)).

    Attributes
    ----------
    C : float
        Invariant area (6.3), ``f^3 int F r^-3``; pixels^2 (for a mask: the area the region would have
        at the image centre).
    a : ndarray of shape (3,)
        Vector (6.5), ``int F v r^-4``.
    B : ndarray of shape (3, 3)
        Symmetric tensor (6.7), ``int F v v^T r^-5``.
    T : ndarray of shape (3, 3, 3)
        Symmetric weight-3 moment tensor ``int F n n n r^-3`` (C.22 for l = 3 is its traceless part,
        :func:`harmonic_part`).
    focal : float
        Focal length in pixels.
    principal_point : tuple of float
        ``(cx, cy)`` in pixels.
    shape : tuple of int
        Image shape (H, W).
    mass : float
        Plain sum of the pixel values (the non-invariant area (6.2) for a mask).
    boundary : float
        Number of pixel edges between the support (F > 0) and zero pixels (the perimeter in pixels),
        used by :func:`invpose.camera.equivalence` to scale its threshold to the discretization noise.
    support : float
        Number of pixels with a non-zero value.
    higher : tuple of ndarray
        Moment tensors of order 4, 5, ... (shape (3,)*l) when requested with ``order > 3``.
    imaging_noise : float
        Relative noise of the features from real imaging (noise, compression) beyond the
        pixelization: 0 for given weights, :data:`invpose.camera._region.IMAGING_NOISE` when the
        weights come from a background model (``background=``); :func:`invpose.camera.equivalence`
        adds it to its noise.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and
       Image Processing 39(3), 328-354, 1987, eqs. (6.3), (6.5), (6.7), (C.22).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera import rotation_features
    >>> from invpose.camera.synthetic import ellipse_region, render
    >>> f = rotation_features(render(ellipse_region((31.5, 31.5), (12.0, 6.0), 0.3), (64, 64), 100.0), 100.0)
    >>> f.a.shape, f.B.shape, f.T.shape, bool(np.isclose(np.trace(f.B), f.C / f.focal**3))  # Tr B = C / f^3
    ((3,), (3, 3), (3, 3, 3), True)
    """

    C: float
    a: np.ndarray
    B: np.ndarray
    T: np.ndarray
    focal: float
    principal_point: tuple[float, float]
    shape: tuple[int, int]
    mass: float
    boundary: float
    support: float
    higher: tuple[np.ndarray, ...] = field(default_factory=tuple)
    imaging_noise: float = 0.0

    def tensor(self, order: int) -> np.ndarray:
        """Moment tensor ``M_l = int F n^{(x)l} rho`` of shape (3,)*l (``M_0 = C / f^3``)."""
        if order == 0:
            return np.asarray(self.C / self.focal**3)
        if order <= 3:
            return (self.a, self.B, self.T)[order - 1]
        if order - 4 < len(self.higher):
            return self.higher[order - 4]
        raise InputError(f"features were computed up to order {3 + len(self.higher)}, not {order}")

    def harmonic(self, l: int) -> np.ndarray:
        """Weight-l irreducible part (C.22): the traceless part of ``M_l``, shape (3,)*l."""
        return harmonic_part(self.tensor(l))

    def transformed(self, R: np.ndarray) -> Features:
        """The features predicted after the camera turns by ``R``: ``C, R^T a, R^T B R, ...``.

        Kanatani (1987), eqs. (2.4), (3.1), (3.2) with (C.12), (C.20).
        """
        R = np.asarray(R, dtype=float)
        return Features(
            C=self.C,
            a=rotate_tensor(self.a, R),
            B=rotate_tensor(self.B, R),
            T=rotate_tensor(self.T, R),
            focal=self.focal,
            principal_point=self.principal_point,
            shape=self.shape,
            mass=self.mass,
            boundary=self.boundary,
            support=self.support,
            higher=tuple(rotate_tensor(t, R) for t in self.higher),
            imaging_noise=self.imaging_noise,
        )


def rotate_tensor(t: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Camera-rotation law of a rank-l tensor: ``t'_{i..} = R_{a i} ... t_{a..}`` (``a' = R^T a``).

    Kanatani (1987), eq. (3.2) for rank 2 (``B' = R^T B R``); the same law on every index for
    any rank.

    Parameters
    ----------
    t : ndarray of shape (3,) * l
        A rank-l tensor.
    R : ndarray of shape (3, 3)
        Camera rotation.

    Returns
    -------
    ndarray of shape (3,) * l

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, eq. (3.2).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import rotate_tensor
    >>> R = Rotation.from_rotvec([0.1, 0.2, -0.3]).as_matrix()
    >>> a, B = np.array([1.0, 2.0, 3.0]), np.diag([3.0, 2.0, 1.0])
    >>> np.allclose(rotate_tensor(a, R), R.T @ a), np.allclose(rotate_tensor(B, R), R.T @ B @ R)
    (True, True)
    """
    t = np.asarray(t, dtype=float)
    for axis in range(t.ndim):
        t = np.moveaxis(np.tensordot(R.T, t, axes=([1], [axis])), 0, axis)
    return t


def harmonic_part(t: np.ndarray) -> np.ndarray:
    """Traceless part of a symmetric tensor of rank 0-3 (the weight-l irreducible part).

    Kanatani (1987), eq. (C.22).

    Rank 2: ``t - tr(t) I / 3``. Rank 3: ``t_ijk - (d_ij u_k + d_ik u_j + d_jk u_i) / 5`` with
    ``u_k = t_iik``. Ranks 0 and 1 are returned unchanged.

    Parameters
    ----------
    t : ndarray of shape (), (3,), (3, 3) or (3, 3, 3)
        Symmetric tensor.

    Returns
    -------
    ndarray of the shape of ``t``
        Its traceless part.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, eq. (C.22).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera import harmonic_part
    >>> harmonic_part(np.diag([3.0, 2.0, 1.0])).tolist()
    [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
    """
    t = np.asarray(t, dtype=float)
    eye = np.eye(3)
    if t.ndim <= 1:
        return t.copy()
    if t.ndim == 2:
        return t - np.trace(t) * eye / 3.0
    if t.ndim == 3:
        u = np.einsum("iik->k", t)
        return t - (
            np.einsum("ij,k->ijk", eye, u) + np.einsum("ik,j->ijk", eye, u) + np.einsum("jk,i->ijk", eye, u)
        ) / 5.0
    raise InputError("harmonic_part is implemented for ranks 0-3")


def rotation_invariants(features: Features) -> np.ndarray:
    """Kanatani's seven camera-rotation invariants (Kanatani (1987), Thm 5, eq. (7.4)).

    Formerly ``invpose.camera.invariants`` (renamed: :func:`invpose.invariants` is the 3-D moment
    invariants); the old name is a deprecated alias.

    Parameters
    ----------
    features : Features
        From :func:`rotation_features`.

    Returns
    -------
    ndarray of shape (7,)
        ``C, a^T a, Tr(B), Tr(B^2), Tr(B^3), a^T B a, a^T B^2 a``. (``Tr B = C / f^3`` always.)

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and
       Image Processing 39(3), 328-354, 1987, Thm 5, eq. (7.4).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import rotation_features
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> region = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [15.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> R = Rotation.from_rotvec(np.radians([4.0, -3.0, 20.0])).as_matrix()  # the camera turns by R
    >>> view_a, view_b = render(region, (96, 96), 120.0), render(region, (96, 96), 120.0, R)
    >>> fa, fb = rotation_features(view_a, 120.0), rotation_features(view_b, 120.0)
    >>> from invpose.camera import rotation_invariants
    >>> rotation_invariants(fa).shape, np.allclose(rotation_invariants(fa), rotation_invariants(fb), rtol=2e-3)
    ((7,), True)
    """
    a, B = features.a, features.B
    B2 = B @ B
    return np.array(
        [features.C, a @ a, np.trace(B), np.trace(B2), np.trace(B2 @ B), a @ B @ a, a @ B2 @ a]
    )


def invariants(features: Features) -> np.ndarray:
    """Deprecated alias of :func:`rotation_invariants` (the name clashed with :func:`invpose.invariants`).

    .. deprecated:: 0.1.0
       Use :func:`invpose.camera.rotation_invariants`; this alias emits a :class:`DeprecationWarning`.

    Parameters
    ----------
    features : Features
        From :func:`rotation_features`.

    Returns
    -------
    ndarray of shape (7,)
        :func:`rotation_invariants` of ``features``.

    Examples
    --------
    >>> import warnings
    >>> from invpose.camera import invariants, rotation_features, rotation_invariants
    >>> from invpose.camera.synthetic import ellipse_region, render
    >>> f = rotation_features(render(ellipse_region((31.5, 31.5), (12.0, 6.0), 0.3), (64, 64), 100.0), 100.0)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     old = invariants(f)
    >>> bool((old == rotation_invariants(f)).all()), caught[0].category.__name__
    (True, 'DeprecationWarning')
    """
    warnings.warn(
        "invpose.camera.invariants is deprecated; use invpose.camera.rotation_invariants "
        "(invpose.invariants is the 3-D moment invariants)",
        DeprecationWarning,
        stacklevel=2,
    )
    return rotation_invariants(features)


# --------------------------------------------------------------------------------------------------
# integration


def _monomials(order: int) -> list[tuple[int, ...]]:
    return [c for k in range(order + 1) for c in combinations_with_replacement(range(3), k)]


def _bernstein_rho(s: float, centre: float, half: float) -> float:
    """Bernstein-ellipse parameter of the singularity ``y = centre +- i s`` on an interval."""
    z = complex(-centre, s) / half
    w = z + np.sqrt(z * z - 1)
    return float(max(abs(w), 1.0 / abs(w)))


def _cheb_nodes(n: int, lo: float, hi: float) -> np.ndarray:
    k = np.arange(n)
    return 0.5 * (lo + hi) + 0.5 * (hi - lo) * np.cos((2 * k + 1) * np.pi / (2 * n))


def _lagrange(nodes: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Barycentric Lagrange basis at ``y`` (len(y), n) for Chebyshev first-kind nodes."""
    n = len(nodes)
    k = np.arange(n)
    w = (-1.0) ** k * np.sin((2 * k + 1) * np.pi / (2 * n))
    d = y[:, None] - nodes[None, :]
    hit = d == 0
    d[hit] = 1.0
    t = w / d
    L = t / t.sum(axis=1, keepdims=True)
    rows, cols = np.nonzero(hit)
    L[rows] = 0.0
    L[rows, cols] = 1.0
    return L


@lru_cache(maxsize=16)
def _geometry(h: int, w: int, y0: float, x0: float, f: float, order: int):
    """Row basis (H, n) and weight table (n * W, n_monomials) for rows y0.., columns x0.. (cached)."""
    y = y0 + np.arange(h, dtype=float)
    x = x0 + np.arange(w, dtype=float)
    lo, hi = y[0] - 0.5, y[-1] + 0.5
    xmin = 0.0 if x[0] - 0.5 <= 0.0 <= x[-1] + 0.5 else min(abs(x[0] - 0.5), abs(x[-1] + 0.5))
    rho = _bernstein_rho(float(np.hypot(xmin, f)), 0.5 * (lo + hi), 0.5 * (hi - lo))
    n = int(np.ceil(15 * np.log(10) / np.log(rho))) + 2 if rho > 1.0 else h
    if n >= 3 * h:  # small images: the 3 Gauss rows of every pixel row are the nodes themselves
        ys = (y[:, None] + _GAUSS_X[None, :]).reshape(-1)
        Ly = np.kron(np.eye(h), _GAUSS_W[None, :])  # (H, 3H): row i -> its 3 Gauss rows
        nodes = ys
    else:
        nodes = _cheb_nodes(n, lo, hi)
        Ly = sum(gw * _lagrange(nodes, y + gx) for gx, gw in zip(_GAUSS_X, _GAUSS_W))
    X = x[None, :, None] + _GAUSS_X[None, None, :]
    Y = nodes[:, None, None]
    ir = 1.0 / np.sqrt(X * X + Y * Y + f * f)
    base = ir**3 * _GAUSS_W
    comps = (X * ir, Y * ir + 0 * X, f * ir)
    cols = []
    for mono in _monomials(order):
        g = base
        for i in mono:
            g = g * comps[i]
        cols.append(g.sum(axis=-1).reshape(-1))
    table = np.stack(cols, axis=1)
    Ly = np.ascontiguousarray(Ly.T)  # (n, H)
    Ly.setflags(write=False)
    table.setflags(write=False)
    return Ly, table


def _check_image(image_or_mask: np.ndarray) -> tuple[np.ndarray, float]:
    """The image as float64 (no copy when it already is) and its sum; InputError on bad input."""
    arr = np.asarray(image_or_mask)
    if arr.ndim != 2:
        raise InputError(f"image must be 2-D (H, W), got shape {arr.shape}")
    if arr.size == 0:
        raise InputError("image is empty")
    if arr.dtype == bool:
        arr = arr.astype(np.float64)
    elif not np.issubdtype(arr.dtype, np.number) or np.iscomplexobj(arr):
        raise InputError(f"image must be real-valued, got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    total = float(arr.sum())
    if not np.isfinite(total) and not np.all(np.isfinite(arr)):
        raise InputError("image contains NaN or infinite values")
    if arr.min() < 0:
        raise InputError("image has negative values (features need a non-negative density)")
    return arr, total


def _count_boundary(F: np.ndarray) -> tuple[float, float]:
    """Pixel edges between the support (F > 0) and the rest (crop border counted), and the support size."""
    s = F > 0
    inner = np.count_nonzero(s[:, 1:] != s[:, :-1]) + np.count_nonzero(s[1:, :] != s[:-1, :])
    border = (
        np.count_nonzero(s[0]) + np.count_nonzero(s[-1]) + np.count_nonzero(s[:, 0]) + np.count_nonzero(s[:, -1])
    )
    return float(inner + border), float(np.count_nonzero(s))


def _support_box(F: np.ndarray) -> tuple[int, int, int, int]:
    """Bounding box (r0, r1, c0, c1) of the non-zero pixels (the whole image when its border is hit)."""
    H, W = F.shape
    if F[0].any() and F[-1].any() and F[:, 0].any() and F[:, -1].any():
        return 0, H, 0, W
    rows = np.flatnonzero(F.any(axis=1))
    if rows.size == 0:
        raise InputError("image is all zero: no region to measure")
    cols = np.flatnonzero(F[rows[0] : rows[-1] + 1].any(axis=0))
    return int(rows[0]), int(rows[-1] + 1), int(cols[0]), int(cols[-1] + 1)


def rotation_features(
    image_or_mask: np.ndarray,
    focal: float,
    principal_point: tuple[float, float] | None = None,
    *,
    order: int = 3,
    background=None,
) -> Features:
    """Kanatani's features ``C, a, B`` (Kanatani (1987), eqs. (6.3), (6.5), (6.7)) and the weight-3 tensor (C.22).

    Parameters
    ----------
    image_or_mask : ndarray of shape (H, W)
        A boolean mask, an anti-aliased mask (coverage in [0, 1]) or a non-negative gray image; the
        features are integrals of the piecewise-constant image (pixel squares centred on integer
        coordinates) against the weights.
    focal : float
        Focal length ``f`` in pixels.
    principal_point : (cx, cy), optional
        In pixels; default the image centre ``((W-1)/2, (H-1)/2)``.
    order : int
        Highest moment tensor order (>= 3); orders above 3 go to ``Features.higher``.
    background : "auto", float, RegionModel or None
        ``None`` (default): the values are the weights, as given. ``"auto"`` or a level: a real
        image's background model (:func:`invpose.camera.estimate_region_model`: background level and
        noise from the border ring, weights ``I - level`` on the region's support, divided by the
        region's intensity scale, so gain- and offset-free); a two-valued image is a 0/1 mask. A
        :class:`~invpose.camera.RegionModel` (from :func:`invpose.camera.pair_models`, which gives
        two views one support threshold and, where one is clipped, one cap): its weights.

    Returns
    -------
    Features

    Raises
    ------
    InputError
        Not 2-D, NaN/inf, negative values, non-positive focal length, or an all-zero image.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, eqs. (5.12), (6.3), (6.5), (6.7), (C.22).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import rotation_features
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> region = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [15.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> R = Rotation.from_rotvec(np.radians([4.0, -3.0, 20.0])).as_matrix()  # the camera turns by R
    >>> view_a, view_b = render(region, (96, 96), 120.0), render(region, (96, 96), 120.0, R)
    >>> fa, fb = rotation_features(view_a, 120.0), rotation_features(view_b, 120.0)
    >>> round(fb.C / fa.C, 3)  # the invariant area (6.3) does not change
    1.0
    >>> np.allclose(fb.a, R.T @ fa.a, rtol=1e-3), np.allclose(fb.B, R.T @ fa.B @ R, rtol=1e-3, atol=1e-9)
    (True, True)
    """
    image_or_mask, imaging_noise = _weights(image_or_mask, background, focal, principal_point)
    F, total = _check_image(image_or_mask)
    f = float(focal)
    if not np.isfinite(f) or f <= 0:
        raise InputError(f"focal length must be positive and finite, got {focal}")
    H, W = F.shape
    cx, cy = ((W - 1) / 2.0, (H - 1) / 2.0) if principal_point is None else map(float, principal_point)
    if not (np.isfinite(cx) and np.isfinite(cy)):
        raise InputError("principal point must be finite")
    order = max(3, int(order))
    if total <= 0:
        raise InputError("image is all zero: no region to measure")
    r0, r1, c0, c1 = _support_box(F)
    crop = F[r0:r1, c0:c1]
    Ly, table = _geometry(r1 - r0, c1 - c0, r0 - cy, c0 - cx, f, order)
    tensors = _symmetric_tensors((Ly @ crop).reshape(-1) @ table, order)
    boundary, support = _count_boundary(crop)
    return Features(
        C=float(f**3 * tensors[0]),
        a=tensors[1],
        B=tensors[2],
        T=tensors[3],
        focal=f,
        principal_point=(cx, cy),
        shape=(H, W),
        mass=total,
        boundary=boundary,
        support=support,
        higher=tuple(tensors[4:]),
        imaging_noise=imaging_noise,
    )


def _weights(image, background, focal: float, principal_point) -> tuple[np.ndarray, float]:
    """The weights the features integrate and their imaging noise: the image itself (``background``
    None, noise 0) or a real image's background model (:mod:`invpose.camera._region`)."""
    if background is None:
        return image, 0.0
    from ._region import IMAGING_NOISE, RegionModel, region_weights

    img = _check_image(image)[0]
    model = background if isinstance(background, RegionModel) else None
    if model is None:
        img, model = region_weights(img, background, focal, principal_point)
    else:
        img = model.weights(img)
    return img, IMAGING_NOISE if model is not None else 0.0


def _symmetric_tensors(sums: np.ndarray, order: int) -> list[np.ndarray]:
    """Symmetric tensors of orders 0..order from their distinct entries (monomials in the order of
    ``combinations_with_replacement``)."""
    tensors: list[np.ndarray] = []
    k = 0
    for l in range(order + 1):
        t = np.zeros((3,) * l)
        for mono in combinations_with_replacement(range(3), l):
            val = sums[k]
            k += 1
            for perm in set(_permutations(mono)):
                t[perm] = val
        tensors.append(t)
    return tensors


def _permutations(mono: tuple[int, ...]):
    from itertools import permutations

    return permutations(mono)
