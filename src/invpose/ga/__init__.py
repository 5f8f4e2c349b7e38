"""Geometric algebra for invpose (Rosenhahn (1999), ch. 2), a thin typed layer over kingdon.

* :mod:`invpose.ga.projective` -- projective plane geometry on plain numpy homogeneous 3-vectors
  (real or complex): bracket, join, meet, cross-ratio, homography, conics, Pascal.
* :mod:`invpose.ga.g3` -- G(3,0,0): rotors, the sandwich product, quaternions (2.41)-(2.43), and
  the incidence algebra of P^2 (join, meet, bracket as blades).
* :mod:`invpose.ga.pga` -- the motor algebra G(3,0,1)+: points, lines, planes, translators, rotors
  about lines, screw motors (2.64)-(2.94).
* :mod:`invpose.ga.projective3` -- P^3 in G(1,3,0) (2.57): brackets, join/meet of points, lines and
  planes (2.170)/(2.171), and the pinhole camera in it (projection by meets, epipoles, the absolute
  conic's image).

``g3``, ``pga`` and ``projective3`` import kingdon (and with it sympy) when first used;
``projective`` needs only numpy. See ``docs/ga.md`` for the math / code table.

References
----------
.. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
   mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, ch. 2.
"""

from __future__ import annotations

import importlib

from . import projective

__all__ = ["projective", "g3", "pga", "projective3"]


def __getattr__(name: str):
    if name in ("g3", "pga", "projective3"):
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
