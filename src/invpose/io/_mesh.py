"""Mesh files (private helper of :mod:`invpose.io`): ``.stl`` ``.ply`` ``.obj`` ``.off`` ``.glb`` ``.gltf``
through trimesh, see ``docs/io.md``. Scenes are concatenated with their transforms; a ``.ply`` without
faces is a PointSet."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..density import Density, PointSet, as_density
from ..errors import InputError


def read_mesh(p: Path, *, mode: str, force: bool, **_: Any) -> Density:
    """A mesh file as :func:`invpose.density.as_density` makes a mesh (``mode``, ``force``); NaN/inf
    vertices and truncated PLY files are refused."""
    import trimesh

    suffix = p.suffix.lower()
    # process=False first: trimesh's processing silently drops NaN/inf vertices, which must be an error
    loaded = trimesh.load(p, file_type=suffix.lstrip("."), process=False)
    geoms = list(loaded.geometry.values()) if isinstance(loaded, trimesh.Scene) else [loaded]
    for g in geoms:
        if len(getattr(g, "vertices", ())) and not np.isfinite(np.asarray(g.vertices)).all():
            raise InputError("the mesh vertices contain NaN or infinite values")
        faces = getattr(g, "faces", None)
        if faces is not None and len(faces) and int(np.min(faces)) < 0:  # numpy would wrap them to the last vertices
            raise InputError("mesh faces index vertices that do not exist (negative vertex indices)")
    if isinstance(loaded, trimesh.Scene):
        if geoms and all(isinstance(g, trimesh.PointCloud) for g in geoms):
            loaded = trimesh.PointCloud(np.concatenate([g.vertices for g in loaded.dump()]))
        else:
            loaded = loaded.to_mesh() if geoms else trimesh.Trimesh()
    if isinstance(loaded, trimesh.Trimesh):
        loaded.process()  # merge duplicate vertices (STL stores each triangle's own), as trimesh.load does
    if isinstance(loaded, trimesh.PointCloud):
        if suffix != ".ply":
            raise InputError("the mesh has no faces (vertices only: a point set is read from .ply only)")
        _check_ply_count(p, len(loaded.vertices))
        if len(loaded.vertices) == 0:
            raise InputError("the file holds no points")
        return PointSet(np.asarray(loaded.vertices, dtype=float))
    if not isinstance(loaded, trimesh.Trimesh):
        raise InputError(f"not a triangle mesh (trimesh read a {type(loaded).__name__})")
    if len(loaded.faces) == 0:
        if len(loaded.vertices) and suffix == ".ply":
            _check_ply_count(p, len(loaded.vertices))
            return PointSet(np.asarray(loaded.vertices, dtype=float))
        raise InputError("the mesh has no faces")
    return as_density(loaded, mode=mode, force=force)


def _check_ply_count(p: Path, n_read: int) -> None:
    """A PLY's ``element vertex N`` must be the number of vertices read (a truncated file is refused)."""
    with open(p, "rb") as f:
        head = f.read(1 << 16)
    for line in head.split(b"end_header", 1)[0].splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[:2] == [b"element", b"vertex"]:
            declared = int(parts[2]) if parts[2].isdigit() else -1
            if declared != n_read:
                raise InputError(f"the header declares {parts[2].decode(errors='replace')} vertices, the file "
                                 f"holds {n_read} (truncated or damaged)")
