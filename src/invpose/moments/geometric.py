"""Geometric moments of 3-D objects (volumes, meshes, point sets) and of 2-D images.

``M[p, q, r] = integral f(x) x^p y^q z^r dx`` in world coordinates, float64, shape
``(order + 1,) * 3``, zero where ``p + q + r > order``: the moments from which the spherical moments of
Canterakis (1995), eq. (6), are formed (his Sec. 3.1 defines moments as inner products with polynomials).
Conventions and the reasons for the choices: ``docs/moments.md``.

Every object is first measured about a reference point of its own (the volume's centre, the mesh's
vertex mean, the points' mean) for numerical conditioning, then shifted exactly by
:func:`translate_moments`; :func:`central_moments` shifts to the centroid directly from there, so it
never goes through the (possibly far-away) world origin.

References
----------
.. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects" (in
   German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 3.1 and eq. (6).
"""

from __future__ import annotations

from functools import cache
from math import comb
from typing import Any

import numpy as np

from ..density import Mesh, PointSet, Volume, as_density
from ..errors import InputError
from ._mesh import mesh_local_moments, monomials, points_local_moments
from ._volume import volume_index_moments
from .chunked import chunked_index_moments, is_dask_array

__all__ = [
    "geometric_moments",
    "central_moments",
    "centroid",
    "translate_moments",
    "linear_transform_moments",
    "image_moments",
]


def _check_order(order: Any) -> int:
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 0 <= order <= 64:
        raise InputError(f"the moment order must be an integer from 0 to 64, got {order!r}")
    return int(order)


def _check_moments(M: Any) -> np.ndarray:
    M = np.asarray(M, dtype=float)
    if M.ndim != 3 or not (M.shape[0] == M.shape[1] == M.shape[2]) or M.shape[0] == 0:
        raise InputError(f"moments must have shape (N+1, N+1, N+1), got {M.shape}")
    return M


def _truncate(M: np.ndarray) -> np.ndarray:
    M[_beyond(M.shape[0])] = 0.0
    return M


@cache
def _beyond(n1: int) -> np.ndarray:
    """Mask (n1, n1, n1) of the entries ``p + q + r > n1 - 1`` (read-only)."""
    p, q, r = np.indices((n1,) * 3)
    mask = p + q + r > n1 - 1
    mask.setflags(write=False)
    return mask


@cache
def _binomial_shift(n1: int) -> tuple[np.ndarray, np.ndarray]:
    """``C(a, p)`` (0 where ``p > a``) and the exponents ``max(a - p, 0)``, each (n1, n1), read-only."""
    a, p = np.indices((n1, n1))
    coef = np.array([[comb(i, j) for j in range(n1)] for i in range(n1)], dtype=float)
    expo = np.maximum(a - p, 0)
    for x in (coef, expo):
        x.setflags(write=False)
    return coef, expo


def translate_moments(M: Any, t: Any) -> np.ndarray:
    """Moments of the object shifted by ``t`` (every point ``x -> x + t``).

    Exact binomial expansion, one axis at a time:
    ``M'[a, b, c] = sum C(a, p) C(b, q) C(c, r) t_x^(a-p) t_y^(b-q) t_z^(c-r) M[p, q, r]``.

    Parameters
    ----------
    M : array_like of shape (N + 1, N + 1, N + 1)
        Moments (entries with p + q + r > N are not used).
    t : array_like of shape (3,)
        The shift, in the moments' coordinates.

    Returns
    -------
    ndarray of shape (N + 1, N + 1, N + 1), float64, zero where p + q + r > N

    Notes
    -----
    The spherical moments of Canterakis (1995), eq. (6), are taken of moments about the centroid: his
    Sec. 2 assumes the first-order moments normalized to zero (the translation invariance), which
    ``translate_moments(M, -centroid(M))`` achieves exactly.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 2 and eq. (6).

    Examples
    --------
    >>> from invpose.moments import translate_moments
    >>> M = invpose.geometric_moments(np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]), 2)
    >>> bool(np.allclose(translate_moments(translate_moments(M, [1.0, 2.0, 3.0]), [-1.0, -2.0, -3.0]), M))
    True
    >>> print(translate_moments(M, [1.0, 0.0, 0.0])[1, 0, 0])  # sum of x + 1 over the two points
    3.0
    """
    M = _check_moments(M)
    t = np.asarray(t, dtype=float).reshape(3)
    coef, expo = _binomial_shift(M.shape[0])
    B = coef * t[:, None, None] ** expo  # B[i, a, p] = C(a, p) t_i^(a-p)
    out = np.einsum("ap,pqr->aqr", B[0], _truncate(M.copy()))  # one axis at a time (no path search)
    out = np.einsum("bq,aqr->abr", B[1], out)
    return _truncate(np.einsum("cr,abr->abc", B[2], out))


@cache
def _shift_maps(order: int) -> tuple[tuple[np.ndarray, ...], ...]:
    """Per degree n >= 1: (parent row in degree n-1, axis removed, up_j for j = 0..2).

    Rows index the degree's monomials in the order of :func:`._mesh.monomials`. ``up_j[k]`` is the row
    in degree n of (degree n-1 monomial k) + e_j.
    """
    exps, starts, parents = monomials(order)
    maps = []
    for n in range(1, order + 1):
        s0, s1 = starts[n], starts[n + 1]
        e = exps[s0:s1]
        axis = np.argmax(e > 0, axis=1)  # the first non-zero exponent
        parent = parents[axis, np.arange(s0, s1)] - starts[n - 1]
        pos = {tuple(x): i for i, x in enumerate(e.tolist())}
        lower = exps[starts[n - 1] : starts[n]].tolist()
        ups = []
        for j in range(3):
            up = []
            for x in lower:
                x = list(x)
                x[j] += 1
                up.append(pos[tuple(x)])
            ups.append(np.array(up))
        maps.append((parent, axis, *ups))
    return tuple(maps)


def linear_transform_moments(M: Any, A: Any) -> np.ndarray:
    """Moments of the object pushed forward by ``x -> A x`` (mass conserved).

    The image of a density ``f`` is ``f(A^-1 x) / |det A|``, so ``M'[0, 0, 0] = M[0, 0, 0]`` and
    ``M'_a = integral f(x) (A x)^a dx``: for each degree n the moments mix by the matrix of the
    polynomial map ``prod_i (A_i . x)^(a_i)``, built one linear factor at a time (exact up to
    rounding; any invertible or singular ``A``, any sign of ``det A``). For a rotation or a reflection
    (``|det A| = 1``) this is simply the moments of the rotated copy; a *unit-density* solid mapped by
    a general ``A`` has ``|det A|`` times these moments.

    Parameters
    ----------
    M : array_like of shape (N + 1, N + 1, N + 1)
        Moments (entries with p + q + r > N are not used).
    A : array_like of shape (3, 3)
        The linear map, any determinant.

    Returns
    -------
    ndarray of shape (N + 1, N + 1, N + 1), float64, zero where p + q + r > N

    Notes
    -----
    For an orthogonal ``A = R`` this is the moved object ``f_R(x) = f(R^-1 x)`` of
    Canterakis (1995), Sec. 5, on whose spherical moments (eq. (6)) ``R`` acts by eq. (23)
    (:func:`~invpose.moments.spherical.action_matrix`); the example checks the two against each other.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 5 and eq. (23).

    Examples
    --------
    >>> from invpose.moments import (action_matrix, decompose_rotoreflection, linear_transform_moments,
    ...                              spherical_moments_from_geometric)
    >>> from invpose.rotations import matrix_from_rotvec
    >>> M = invpose.geometric_moments(np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3], [1, 1, 1]]), 3)
    >>> R = matrix_from_rotvec([0.3, -0.2, 0.5]) @ np.diag([1.0, 1.0, -1.0])
    >>> F_R = spherical_moments_from_geometric(linear_transform_moments(M, R), 3, 3)
    >>> D = action_matrix(3, *decompose_rotoreflection(R))
    >>> bool(np.allclose(F_R, D @ spherical_moments_from_geometric(M, 3, 3)))
    True
    """
    M = _check_moments(M)
    A = np.asarray(A, dtype=float)
    if A.shape != (3, 3) or not np.all(np.isfinite(A)):
        raise InputError(f"A must be a finite 3x3 matrix, got shape {A.shape}")
    order = M.shape[0] - 1
    if not np.any(A - np.diag(np.diagonal(A))):  # axis-aligned (voxel spacing): M'[p, q, r] = A_xx^p A_yy^q A_zz^r M
        k = np.arange(order + 1)
        sx, sy, sz = (np.diagonal(A)[:, None] ** k).tolist() if order else ([1.0],) * 3
        return _truncate(M * np.multiply.outer(np.multiply.outer(sx, sy), sz))
    exps, starts, _ = monomials(order)
    flat = M[exps[:, 0], exps[:, 1], exps[:, 2]]
    out = np.zeros_like(flat)
    out[0] = flat[0]
    C = np.ones((1, 1))  # degree-0 polynomial map
    for n, (parent, axis, *ups) in enumerate(_shift_maps(order), start=1):
        prev = C[parent]  # coefficient rows of the parents, (D_n, D_{n-1})
        C = np.zeros((len(parent), len(parent)))
        for j in range(3):
            C[:, ups[j]] += A[axis, j][:, None] * prev
        out[starts[n] : starts[n + 1]] = C @ flat[starts[n] : starts[n + 1]]
    res = np.zeros_like(M)
    res[exps[:, 0], exps[:, 1], exps[:, 2]] = out
    return res


def _finite(M: np.ndarray) -> np.ndarray:
    """``M``, or the one error for moments that overflowed."""
    if not np.isfinite(M).all():
        raise InputError("numbers too large (overflow): the moments are not finite; rescale the values or coordinates")
    return M


def _local_moments(obj: Any, order: int, exact: bool) -> tuple[np.ndarray, np.ndarray]:
    """Moments about a reference point of the object's own, and that point (world coordinates)."""
    if isinstance(obj, Volume):
        obj.check_measurable()
        shape = np.array(obj.shape)
        if is_dask_array(obj.data):  # out of core: chunk by chunk (moments/chunked.py)
            m = chunked_index_moments(obj.data, order, exact, signed=obj.signed or obj.weighted,
                                      level=obj.background, mask=obj.mask)
        elif obj.values_pending:  # an ndarray from the caller: its value checks ride on this pass
            m, rng = volume_index_moments(obj.data, order, exact, value_range=True)
            obj.record_value_range(rng.vmin, rng.vmax)
        else:
            m = volume_index_moments(obj.data, order, exact, level=obj.background, mask=obj.mask)
        A, b = obj.affine[:3, :3], obj.affine[:3, 3]
        centre = (shape - 1) / 2.0
        local = abs(np.linalg.det(A)) * linear_transform_moments(_truncate(m), A)
        return local, A @ centre + b
    if isinstance(obj, Mesh):
        return mesh_local_moments(obj.vertices, obj.faces, obj.mode, order)
    if isinstance(obj, PointSet):
        return points_local_moments(obj.points, obj.weights, order)
    raise InputError(f"cannot take moments of {type(obj).__name__}")  # pragma: no cover


def geometric_moments(
    data: Any,
    order: int = 3,
    *,
    spacing: Any = None,
    affine: Any = None,
    mode: str = "auto",
    exact: bool = False,
    weights: Any = None,
    force: bool = False,
    signed: bool = False,
) -> np.ndarray:
    """Geometric moments ``M[p, q, r] = integral f(x) x^p y^q z^r dx`` in world coordinates.

    Parameters
    ----------
    data : ndarray (I, J, K) volume, ndarray (N, 3) points, trimesh.Trimesh, Volume, Mesh or PointSet
        Anything :func:`invpose.density.as_density` accepts.
    order : int
        Highest total order N (0..64).
    spacing : array_like of shape (3,), optional
        Voxel spacing for an ndarray volume (world = index * spacing).
    affine : array_like of shape (4, 4), optional
        Voxel index -> world map for an ndarray volume (any sign of determinant).
    mode : {"auto", "solid", "surface", "points"}
        Mesh density (see :func:`~invpose.density.as_density`).
    exact : bool
        Volumes only: integrate each voxel as a cube of constant density (mapped by the affine)
        instead of putting its mass at its centre. Meshes are always exact; points are points.
    weights : array_like of shape (N,), optional
        Point weights.
    force : bool
        Allow ``mode="solid"`` on an open mesh (its moments then depend on the origin).
    signed : bool
        Allow negative densities or weights.

    Returns
    -------
    ndarray of shape (order + 1, order + 1, order + 1), float64
        Zero where ``p + q + r > order``. Volumes: voxel (i, j, k) contributes
        ``data[i, j, k] * |det A|`` (``A = affine[:3, :3]``, the voxel volume) at its centre
        ``affine @ (i, j, k, 1)``; meshes: unit volume (solid) or area (surface) density; points:
        ``sum w_i x_i^p y_i^q z_i^r``.

    Raises
    ------
    InputError
        Bad order, or anything :func:`~invpose.density.as_density` rejects.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 3.1.

    Examples
    --------
    >>> pts = np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3], [1, 1, 1]])
    >>> M = invpose.geometric_moments(pts, order=2)
    >>> M.shape, float(M[0, 0, 0]), float(M[0, 0, 2])  # count, sum of z^2
    ((3, 3, 3), 4.0, 10.0)
    >>> vol = np.zeros((3, 3, 3)); vol[2, 1, 1] = 1.0
    >>> float(invpose.geometric_moments(vol, 1, spacing=(2.0, 1.0, 1.0))[1, 0, 0])  # voxel volume 2 at x = 4
    8.0
    """
    order = _check_order(order)
    obj = as_density(
        data, mode=mode, weights=weights, spacing=spacing, affine=affine, signed=signed, force=force,
        check_values=False,  # an ndarray's value checks ride on the moment pass (one pass over memory)
    )
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported below, as one error
        local, origin = _local_moments(obj, order, exact)
        out = translate_moments(local, origin)
    return _finite(out)


def centroid(moments: Any) -> np.ndarray:
    """Centre of mass ``(M100, M010, M001) / M000``.

    Parameters
    ----------
    moments : array_like of shape (N + 1, N + 1, N + 1), N >= 1
        Geometric moments.

    Returns
    -------
    ndarray of shape (3,)
        The centroid, in the moments' coordinates.

    Raises
    ------
    InputError
        If ``N < 1`` or the mass ``M000`` is zero (possible only for signed densities).

    Examples
    --------
    >>> M = invpose.geometric_moments(np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3], [1, 1, 1]]), 1)
    >>> print(invpose.centroid(M))
    [0.5  0.75 1.  ]
    """
    M = _check_moments(moments)
    if M.shape[0] < 2:
        raise InputError("the centroid needs moments of order >= 1")
    if M[0, 0, 0] == 0 or not np.isfinite(M[0, 0, 0]):
        raise InputError("the total mass is zero: the centroid is undefined")
    return np.array([M[1, 0, 0], M[0, 1, 0], M[0, 0, 1]]) / M[0, 0, 0]


def central_moments(data: Any, order: int = 3, **kwargs: Any) -> np.ndarray:
    """Moments about the centroid, ``integral f(x) (x - c)^a dx``; same arguments as
    :func:`geometric_moments`.

    Parameters
    ----------
    data : object
        Anything :func:`geometric_moments` takes.
    order : int
        Highest total order (0..64).
    **kwargs
        The keyword arguments of :func:`geometric_moments` (``spacing``, ``affine``, ``mode``, ...).

    Returns
    -------
    ndarray of shape (order + 1, order + 1, order + 1), float64
        ``[0, 0, 0]`` is the mass; the first-order entries are zero up to rounding.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 2.

    Examples
    --------
    >>> C = invpose.central_moments(np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3], [1, 1, 1]]), 2)
    >>> float(C[0, 0, 0]), abs(float(C[1, 0, 0])) < 1e-12, float(C[2, 0, 0])
    (4.0, True, 1.0)
    """
    order = _check_order(order)
    out, _ = moments_about_centroid(data, max(order, 1), **kwargs)
    return out[: order + 1, : order + 1, : order + 1].copy()


def moments_about_centroid(data: Any, order: int = 3, **kwargs: Any) -> tuple[np.ndarray, np.ndarray]:
    """Central moments and the centroid in one pass; same arguments as :func:`geometric_moments`.

    The moments are taken about a point of the object's own and shifted straight to the centroid,
    never through the world origin (which would lose digits for objects far from it).

    Parameters
    ----------
    data, order, **kwargs
        As :func:`central_moments`.

    Returns
    -------
    central : ndarray of shape (order + 1, order + 1, order + 1), float64
    centroid : ndarray of shape (3,)
        World coordinates.

    Examples
    --------
    >>> pts = np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3], [1, 1, 1]]) + 1e6  # far from the origin
    >>> C, c = invpose.moments_about_centroid(pts, 2)
    >>> print(np.round(c - 1e6, 9), float(np.round(C[2, 0, 0], 9)))
    [0.5  0.75 1.  ] 1.0
    """
    order = _check_order(order)
    exact = bool(kwargs.pop("exact", False))
    obj = as_density(data, check_values=False, **kwargs)
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported below, as one error
        local, origin = _local_moments(obj, max(order, 1), exact)
        c_local = centroid(_finite(local))
        out = translate_moments(local, -c_local)
    return _finite(out)[: order + 1, : order + 1, : order + 1].copy(), origin + c_local


def image_moments(image: Any, order: int = 3, *, exact: bool = False, signed: bool = False) -> np.ndarray:
    """Moments ``M[p, q] = sum f x^p y^q`` of a 2-D image, x = column, y = row, pixel centres at
    integer coordinates (``docs/conventions.md``).

    Parameters
    ----------
    image : array_like of shape (H, W)
        Pixel values (rows are y, columns x).
    order : int
        Highest total order p + q (0..64).
    exact : bool
        Integrate each pixel as a unit square instead of sampling its centre.
    signed : bool
        Allow negative values.

    Returns
    -------
    ndarray of shape (order + 1, order + 1), float64, zero where p + q > order

    Examples
    --------
    >>> img = np.zeros((4, 5)); img[1, 3] = 2.0  # row 1, column 3
    >>> print(invpose.image_moments(img, 1))  # [[m00, m01], [m10, m11]]: m10 = 2 * x = 6, m01 = 2 * y = 2
    [[2. 2.]
     [6. 0.]]
    """
    img = np.asarray(image)
    if img.ndim != 2:
        raise InputError(f"an image must be a 2-D array, got shape {img.shape}")
    # the image as a (H, 1, W) volume, index (row, 0, col) -> (x, y, z) = (col, row, 0): rows are the
    # contiguous last axis (the moment kernel contracts whole rows)
    swap = np.array([[0.0, 0, 1, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
    M = geometric_moments(img[:, None, :], order, affine=swap, exact=exact, signed=signed)
    return M[:, :, 0].copy()
