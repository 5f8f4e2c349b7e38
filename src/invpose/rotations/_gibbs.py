"""Gibbs (rotation) vectors ``tan(theta/2) n`` and the rotor between two vectors; see
:mod:`invpose.rotations` for the conventions. Public names are re-exported there.

Source: Rosenhahn (1999), eqs. (2.11), (2.12) and Lemma 2.3 (rotation vectors), Lemma 2.4 and
eqs. (2.44), (2.56) (the rotor between two vectors).
"""

from __future__ import annotations

import numpy as np

from ._quaternion import _as_array, as_quaternion, matrix_from_quaternion, quaternion_from_matrix
from ..errors import InputError


def gibbs_from_quaternion(q: np.ndarray) -> np.ndarray:
    """Gibbs vectors ``g = q / q0 = tan(theta/2) n`` (Rosenhahn (1999), eqs. (2.11), (2.12)).

    The same for ``q`` and ``-q``. A half-turn (``q0 = 0``) has no finite Gibbs vector: its entries
    are ``+-inf`` (``0`` where the axis has a zero component).

    Parameters
    ----------
    q : ndarray of shape (..., 4)
        Quaternions, scalar first.

    Returns
    -------
    ndarray of shape (..., 3)
        ``tan(theta/2) n``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.11),
       (2.12).

    Examples
    --------
    >>> from invpose.rotations import gibbs_from_quaternion, quaternion_from_axis_angle
    >>> g = gibbs_from_quaternion(quaternion_from_axis_angle([0.0, 0.0, 1.0], np.pi / 2))
    >>> print(np.round(g, 12) + 0.0)  # tan(45 deg) about z
    [0. 0. 1.]
    """
    q = as_quaternion(q)
    w, v = q[..., :1], q[..., 1:]
    inf = np.where(v == 0, 0.0, np.copysign(np.inf, v))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(w == 0, inf, v / np.where(w == 0, 1.0, w))


def quaternion_from_gibbs(g: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(1, g) / sqrt(1 + |g|^2)`` (..., 4), scalar first, ``w > 0`` (Rosenhahn (1999), eq. (2.11)).

    Parameters
    ----------
    g : ndarray of shape (..., 3)
        Finite Gibbs vectors (a half-turn has none).

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions, scalar first, ``w > 0``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.11),
       (2.12).

    Examples
    --------
    >>> from invpose.rotations import gibbs_from_quaternion, quaternion_from_gibbs
    >>> g = np.array([0.2, -0.1, 0.4])
    >>> bool(np.allclose(gibbs_from_quaternion(quaternion_from_gibbs(g)), g))
    True
    """
    g = _as_array(g, (3,), "Gibbs vectors")
    one = np.ones(g.shape[:-1] + (1,))
    return np.concatenate([one, g], axis=-1) / np.sqrt(1.0 + np.sum(g * g, axis=-1, keepdims=True))


def matrix_from_gibbs(g: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of Gibbs vectors (..., 3).

    Parameters
    ----------
    g : array_like of shape (..., 3)
        Finite Gibbs vectors ``tan(theta/2) n``.

    Returns
    -------
    ndarray of shape (..., 3, 3)
        Proper rotation matrices.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.11),
       (2.12).

    Examples
    --------
    >>> from invpose.rotations import gibbs_from_matrix, matrix_from_gibbs
    >>> g = np.array([0.2, -0.1, 0.4])
    >>> bool(np.allclose(gibbs_from_matrix(matrix_from_gibbs(g)), g))
    True
    """
    return matrix_from_quaternion(quaternion_from_gibbs(g))


def gibbs_from_matrix(m: np.ndarray) -> np.ndarray:
    """Gibbs vectors (..., 3) of rotation matrices (..., 3, 3); ``+-inf`` entries for half-turns.

    Parameters
    ----------
    m : array_like of shape (..., 3, 3)
        Rotation matrices (``det > 0``).

    Returns
    -------
    ndarray of shape (..., 3)
        ``tan(theta/2) n``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.11),
       (2.12).

    Examples
    --------
    >>> from invpose.rotations import gibbs_from_matrix
    >>> print(gibbs_from_matrix(np.diag([1.0, -1.0, -1.0])))  # the half-turn about x
    [inf  0.  0.]
    """
    return gibbs_from_quaternion(quaternion_from_matrix(m))


def compose_gibbs(g_q: np.ndarray, g_p: np.ndarray) -> np.ndarray:
    """Gibbs vector of "q after p" (the rotation ``R(q) @ R(p)``, the quaternion ``q p``).

    ``g = (g_p + g_q + g_q x g_p) / (1 - g_q . g_p)``: what the quaternion product of Rosenhahn (1999),
    eq. (2.26), gives for ``q p`` divided by its scalar part, and what the thesis uses in eq. (3.5). Its
    Lemma 2.3, eq. (2.29), prints ``g_p x g_q`` instead: that is the Gibbs vector of "p after q" (see the tests
    and ``docs/rotations.md``).

    Parameters
    ----------
    g_q, g_p : ndarray of shape (..., 3)
        Finite Gibbs vectors; broadcast against each other.

    Returns
    -------
    ndarray of shape (..., 3)
        ``inf``/``nan`` entries where ``g_q . g_p = 1`` (the composition is a half-turn).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.26),
       (2.29), (3.5).

    Examples
    --------
    >>> from invpose.rotations import compose_gibbs, gibbs_from_matrix, matrix_from_gibbs
    >>> gq, gp = np.array([0.1, 0.2, 0.0]), np.array([0.0, -0.3, 0.5])
    >>> g = compose_gibbs(gq, gp)
    >>> bool(np.allclose(matrix_from_gibbs(g), matrix_from_gibbs(gq) @ matrix_from_gibbs(gp)))
    True
    """
    g_q = _as_array(g_q, (3,), "Gibbs vectors")
    g_p = _as_array(g_p, (3,), "Gibbs vectors")
    den = 1.0 - np.sum(g_q * g_p, axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (g_p + g_q + np.cross(g_q, g_p)) / den


def unit_vectors(
    v: np.ndarray, name: str = "vectors", *, dim: int | None = None, allow_zero: bool = False
) -> np.ndarray:
    """Vectors scaled to unit length along the last axis: the one check of invpose's directions.

    One rule for every caller: a non-finite entry is an error, a zero vector is an error unless
    ``allow_zero`` (homogeneous coordinates, where zero is the undetermined point or line: it stays
    zero). Complex vectors keep their dtype and are divided by ``sqrt(sum |v_i|^2)``.

    Parameters
    ----------
    v : array_like of shape (..., n), real or complex
        The vectors.
    name : str
        What the vectors are, for the error message.
    dim : int, optional
        Required length ``n`` of the last axis (any length when None).
    allow_zero : bool
        Return zero vectors as zero instead of raising.

    Returns
    -------
    ndarray of shape (..., n)
        Float (complex for complex input).

    Raises
    ------
    InputError
        ``"<name> must have shape (..., dim), got ..."``, ``"<name> must be numeric, ..."``,
        ``"<name> is not finite"`` (NaN or infinite entry) or ``"<name> has zero length"``.

    Examples
    --------
    >>> from invpose.rotations import unit_vectors
    >>> unit_vectors([3.0, 0.0, 4.0])
    array([0.6, 0. , 0.8])
    >>> unit_vectors([0.0, 0.0, 0.0], "axis")
    Traceback (most recent call last):
        ...
    invpose.errors.InputError: axis has zero length
    """
    a = np.asarray(v)
    if not (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
        raise InputError(f"{name} must be numeric, got dtype {a.dtype}")
    a = a.astype(complex if np.iscomplexobj(a) else float, copy=False)
    if a.ndim == 0 or (dim is not None and a.shape[-1] != dim):
        raise InputError(f"{name} must have shape (..., {dim or 'n'}), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} is not finite")
    n = np.linalg.norm(a, axis=-1, keepdims=True)
    if not allow_zero and np.any(n == 0):
        raise InputError(f"{name} has zero length")
    return np.divide(a, n, out=np.zeros_like(a), where=n > 0)


def rotor_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The shortest (geodesic) rotation taking direction ``u`` to direction ``v``, as a quaternion.

    Rosenhahn (1999), Lemma 2.4 and eqs. (2.44), (2.56): in G(3,0,0) the rotor taking ``c`` to ``b`` is
    ``R = (1 + b c) / |1 + b c|`` acting by ``x -> R x R~``; with ``b c = b.c + b ^ c`` and the
    quaternion units (2.41)-(2.43) this is the quaternion ``(1 + u . v, u x v)`` normalised (``u = c``,
    ``v = b``): the axis ``u x v``, the angle between ``u`` and ``v``. See
    :func:`invpose.ga.g3.rotor_between` for the multivector form.

    Parameters
    ----------
    u, v : ndarray of shape (..., 3)
        Directions (scaled to unit length here); broadcast against each other.

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions, scalar first, ``w >= 0``. ``u == v`` gives the identity. For antiparallel
        ``u, v`` the rotation is not unique: the half-turn about the unit axis ``u x e_k`` (``e_k`` the
        basis vector least aligned with ``u``) is returned.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 2.4, eqs.
       (2.44), (2.56).

    Examples
    --------
    >>> from invpose.rotations import quaternion_apply, rotor_between
    >>> q = rotor_between([1.0, 0.0, 0.0], [0.0, 2.0, 0.0])
    >>> print(np.round(quaternion_apply(q, [1.0, 0.0, 0.0]), 12) + 0.0)
    [0. 1. 0.]
    """
    u = unit_vectors(u, "u", dim=3)
    v = unit_vectors(v, "v", dim=3)
    u, v = np.broadcast_arrays(u, v)
    w = 1.0 + np.sum(u * v, axis=-1, keepdims=True)
    q = np.concatenate([w, np.cross(u, v)], axis=-1)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    anti = n[..., 0] < 1e-14
    if np.any(anti):
        e = np.zeros(u.shape)
        np.put_along_axis(e, np.abs(u).argmin(axis=-1)[..., None], 1.0, axis=-1)
        axis = np.cross(u, e)
        axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
        half = np.concatenate([np.zeros(u.shape[:-1] + (1,)), axis], axis=-1)
        q = np.where(anti[..., None], half, q)
        n = np.where(anti[..., None], 1.0, n)
    return q / n
