"""Rosenhahn's basis (2.57) of G(1,3,0) on kingdon's ``Algebra(1, 3, 0)`` (private).

Used by :mod:`invpose.ga.projective3`. Blades of P^3 are handled as coordinate arrays in Rosenhahn's
basis order (Rosenhahn (1999), eq. (2.57)), batched over leading axes, and turned into kingdon
multivectors only for the products.

kingdon's ``Algebra(1, 3, 0)`` has ``e1^2 = +1`` and ``e2^2 = e3^2 = e4^2 = -1``; the thesis has
``sigma_4^2 = 1`` (2.58) and ``sigma_k^2 = -1`` (2.59). So ``sigma_1, sigma_2, sigma_3, sigma_4 ->
e2, e3, e4, e1``: the split ``sigma_4`` (the homogeneous coordinate ``W``) is kingdon's ``e1``.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ._kingdon import algebra as _algebra
from ._kingdon import MultiVector, mv, stack, vec

#: Rosenhahn's blades of each grade in the order of his eq. (2.57), as (kingdon key, sign): sigma_blade = sign * key.
BASIS: dict[int, tuple[tuple[str, float], ...]] = {
    0: (("e", 1.0),),
    # sigma_1, sigma_2, sigma_3, sigma_4
    1: (("e2", 1.0), ("e3", 1.0), ("e4", 1.0), ("e1", 1.0)),
    # sigma_2 sigma_3, sigma_3 sigma_1, sigma_1 sigma_2, sigma_4 sigma_1, sigma_4 sigma_2, sigma_4 sigma_3
    2: (("e34", 1.0), ("e24", -1.0), ("e23", 1.0), ("e12", 1.0), ("e13", 1.0), ("e14", 1.0)),
    # sigma_2 sigma_3 sigma_4, sigma_3 sigma_1 sigma_4, sigma_1 sigma_2 sigma_4, sigma_1 sigma_2 sigma_3
    3: (("e134", 1.0), ("e124", -1.0), ("e123", 1.0), ("e234", 1.0)),
    # I = sigma_1 sigma_2 sigma_3 sigma_4
    4: (("e1234", -1.0),),
}

#: Plane coordinates ``u_k = [Phi ^ sigma_k]`` from the trivector coordinates ``c`` of ``Phi``:
#: ``u = PLANE_SIGN * c`` (``[sigma_2 sigma_3 sigma_4 sigma_1] = -1`` etc., Lemma 2.7).
PLANE_SIGN = np.array([-1.0, -1.0, -1.0, 1.0])


def algebra():
    """kingdon's ``Algebra(1, 3, 0)`` (cached), signature (+, -, -, -).

    Returns
    -------
    kingdon.Algebra
        The same object on every call.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.57)-(2.59).

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> p3.algebra() is p3.algebra(), p3.algebra().d
    (True, 4)
    """
    return _algebra(1, 3, 0)


def grade_of(m: MultiVector, name: str = "blade") -> int:
    """The single grade of a homogeneous multivector; InputError for mixed grades or other algebras."""
    if not isinstance(m, MultiVector):
        raise InputError(f"{name} must be a kingdon MultiVector of G(1,3,0) or a (..., 4) array")
    if list(m.algebra.signature) != [1, -1, -1, -1]:
        raise InputError(f"{name} belongs to an algebra with signature {list(m.algebra.signature)}, not G(1,3,0)")
    grades = m.grades
    if len(grades) != 1:
        raise InputError(f"{name} must have a single grade, got grades {grades}")
    return int(grades[0])


def coords(m: MultiVector, grade: int) -> np.ndarray:
    """Coefficients (..., C(4, grade)) of ``m`` on Rosenhahn's blades of that grade, (2.57) order."""
    keys, signs = zip(*BASIS[grade])
    return stack(m, keys, signs)


def blade(c: np.ndarray, grade: int) -> MultiVector:
    """The multivector with coordinates ``c`` on Rosenhahn's blades (..., C(4, grade)), real or complex."""
    n = len(BASIS[grade])
    c = vec(c, n, name=f"grade-{grade} coordinates")
    return mv(algebra(), {k: s * c[..., i] for i, (k, s) in enumerate(BASIS[grade])})


def as_blade(x, name: str = "blade") -> tuple[np.ndarray, int]:
    """Coordinates and grade of a blade, or of a point given as a homogeneous array (..., 4)."""
    if isinstance(x, MultiVector):
        g = grade_of(x, name)
        return coords(x, g), g
    return vec(x, 4, name=name), 1


def unit_rows(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``c / |c|`` along the last axis (complex-safe) and ``|c|``; zero rows stay zero."""
    n = np.linalg.norm(c, axis=-1)
    return np.divide(c, n[..., None], out=np.zeros_like(c), where=(n > 0)[..., None]), n


def wedge(*items: tuple[np.ndarray, int]) -> tuple[np.ndarray, int]:
    """Outer product of blades given as (coordinates, grade); returns (coordinates, grade)."""
    g = sum(gr for _, gr in items)
    out = blade(*items[0])
    for c, gr in items[1:]:
        out = out ^ blade(c, gr)
    return coords(out, g), g


def dual(c: np.ndarray, grade: int) -> tuple[np.ndarray, int]:
    """``A~ = A I^-1`` (Rosenhahn (1999), eq. (2.133)); ``I^-1 = -I`` since ``I^2 = -1``."""
    i_inv = algebra().blades["e1234"]  # I = -e1234, so I^-1 = e1234
    return coords(blade(c, grade) * i_inv, 4 - grade), 4 - grade


def undual(c: np.ndarray, grade: int) -> tuple[np.ndarray, int]:
    """``M I``, the inverse of :func:`dual`."""
    i = -algebra().blades["e1234"]
    return coords(blade(c, grade) * i, 4 - grade), 4 - grade


def regressive(a: tuple[np.ndarray, int], b: tuple[np.ndarray, int]) -> tuple[np.ndarray, int]:
    """The meet ``A v B = (A~ ^ B~) I`` (Rosenhahn (1999), eq. (2.145); Sec. 2.6.2, "Repraesentation des P^3")."""
    return undual(*wedge(dual(*a), dual(*b)))
