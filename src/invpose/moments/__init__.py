"""Moments of 3-D densities and their behaviour under rotoreflections.

* :mod:`invpose.moments.geometric`: geometric moments of volumes, meshes and point sets
  (:func:`geometric_moments`, :func:`central_moments`, :func:`centroid`), and their exact change under a
  translation (:func:`translate_moments`) or a linear map (:func:`linear_transform_moments`)
* :mod:`invpose.moments.spherical`: spherical moments from geometric ones (Canterakis (1995),
  eq. (6)), the O(3) action on them (eqs. (23), (24)) and the rotation-invariant norms
* :mod:`invpose.moments.wigner`: the action's blocks and generators, for refinement in the rotation group

The dask layer (:mod:`invpose.moments.chunked`) is reached through :func:`geometric_moments` on a
dask array and stays out of this namespace.
"""

from __future__ import annotations

from .geometric import (
    central_moments,
    centroid,
    geometric_moments,
    image_moments,
    linear_transform_moments,
    moments_about_centroid,
    translate_moments,
)
from .spherical import (
    action_matrix,
    decompose_rotoreflection,
    harmonic_polynomials,
    invariant_norm,
    mobius_transform,
    moment_indices,
    norm_weights,
    normalization,
    spherical_moment_set,
    spherical_moments,
    spherical_moments_from_geometric,
    transform_moment_set,
)
from .wigner import (action_block, action_blocks, action_substitution, block_offsets, generators, mobius_stack,
                     stacked_blocks, unitary_block)

__all__ = [
    "geometric_moments",
    "central_moments",
    "moments_about_centroid",
    "centroid",
    "translate_moments",
    "linear_transform_moments",
    "image_moments",
    "spherical_moments",
    "spherical_moments_from_geometric",
    "spherical_moment_set",
    "moment_indices",
    "normalization",
    "norm_weights",
    "invariant_norm",
    "harmonic_polynomials",
    "mobius_transform",
    "action_matrix",
    "decompose_rotoreflection",
    "transform_moment_set",
    "action_block",
    "unitary_block",
    "stacked_blocks",
    "mobius_stack",
    "action_blocks",
    "action_substitution",
    "block_offsets",
    "generators",
]
