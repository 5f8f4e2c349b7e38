"""Projective 3-space P^3 in G(1,3,0) (Rosenhahn (1999), Secs. 2.4.1, 2.6.2), and the camera in it.

Points are 4-vectors, lines 2-blades ``x1 ^ x2``, planes 3-blades ``x1 ^ x2 ^ x3``; join is the
outer product and meet the dual of the join of the duals, ``(A v B)~ = A~ ^ B~`` (2.145). All
functions are batched over leading axes and work for real **and complex** coordinates (bilinear,
nothing conjugates), so the absolute conic's points (4.58) can be projected.

Conventions (checked in ``tests/ga/test_projective3.py``; table in ``docs/ga.md``)
----------------------------------------------------------------------------------
* Basis (2.57) on kingdon's ``Algebra(1, 3, 0)`` (signature (+, -, -, -)): Rosenhahn's
  ``sigma_1, sigma_2, sigma_3`` (square -1, (2.59)) are kingdon's ``e2, e3, e4``; the projective split
  ``sigma_4`` (square +1, (2.58)) is kingdon's ``e1``. ``I = sigma_1 sigma_2 sigma_3 sigma_4 = -e1234``,
  ``I^2 = -1``, ``I^-1 = -I``.
* A homogeneous point ``X = (X, Y, Z, W)`` is ``X sigma_1 + Y sigma_2 + Z sigma_3 + W sigma_4``;
  ``W = 0`` are the points at infinity.
* Bracket ``[x1 x2 x3 x4] = (x1 ^ x2 ^ x3 ^ x4) I^-1 = det[x1 x2 x3 x4]`` (Lemma 2.7).
* Dual ``A~ = A I^-1`` (2.133): a point's dual is the plane with coordinates ``diag(-1,-1,-1,1) X``
  (the metric of (2.58)/(2.59)), and ``A~~ = -A``. Meet ``A v B = (A~ ^ B~) I`` (the metric and the
  dual's sign cancel in it). With this sign the line-plane meet is exactly (2.170); the plane-plane
  meet is Rosenhahn's item-5 formula times -1 (= ``Phi_2 v Phi_1``).
* Plane coordinates ``u`` (:func:`plane_coordinates`): ``u . X = [Phi X]`` for every point ``X``; for
  ``Phi = x1 ^ x2 ^ x3`` they are the cofactors ``u_k = det[x1 x2 x3 e_k]``.
* Pluecker coordinates (:func:`line_plucker`) follow :mod:`invpose.ga.pga`: direction ``d`` and
  moment ``m = d x c`` for a point ``c`` on the line (the classical moment ``c x d`` is ``-m``). For
  ``join(X1, X2)`` with ``W = 1``: ``d = X2 - X1``, ``m = d x X1``. The line's bivector has ``d`` on
  ``sigma_4 sigma_k`` and ``-m`` on ``sigma_2 sigma_3, sigma_3 sigma_1, sigma_1 sigma_2``.

:func:`join`, :func:`meet` and their flags (:class:`Subspace`) are in :mod:`invpose.ga._p3_incidence`
(its notes list the degenerate cases; never NaN), the points, lines, planes, bracket and dual in
:mod:`invpose.ga._p3_elements`; every name is re-exported here. The pinhole camera in P^3 (projection by
meets, epipoles, the absolute conic's image) builds on this module from above: :mod:`invpose.camera.p3camera`.

References
----------
.. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
   mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Secs. 2.4.1, 2.6.2, eqs.
   (2.57)-(2.59), (2.133), (2.145), (2.170), (2.171).
"""

from __future__ import annotations



from ._blades3 import algebra as algebra
from ._p3_elements import (bracket, dual, line_from_plucker, line_plucker, plane, plane_coordinates, point,
                           point_coordinates)
from ._p3_incidence import Subspace, coplanar, incident, join, join_checked, meet, meet_checked

__all__ = [
    "algebra",
    "point",
    "point_coordinates",
    "plane",
    "plane_coordinates",
    "line_from_plucker",
    "line_plucker",
    "bracket",
    "dual",
    "join",
    "join_checked",
    "meet",
    "meet_checked",
    "Subspace",
    "incident",
    "coplanar",
]
