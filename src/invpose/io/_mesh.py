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
    if suffix in (".ply", ".off") and len(geoms) == 1:
        faces = getattr(geoms[0], "faces", None)
        _check_header_counts(p, len(geoms[0].vertices), None if faces is None else len(faces))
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
        if len(loaded.vertices) == 0:
            raise InputError("the file holds no points")
        return PointSet(np.asarray(loaded.vertices, dtype=float))
    if not isinstance(loaded, trimesh.Trimesh):
        raise InputError(f"not a triangle mesh (trimesh read a {type(loaded).__name__})")
    if len(loaded.faces) == 0:
        if len(loaded.vertices) and suffix == ".ply":
            return PointSet(np.asarray(loaded.vertices, dtype=float))
        raise InputError("the mesh has no faces")
    return as_density(loaded, mode=mode, force=force)


def _header_counts(p: Path) -> tuple[bytes, bytes]:
    """The vertex and face counts a PLY (``element vertex N`` / ``element face N``) or OFF (``OFF`` then
    ``NV NF NE``, comments skipped) header declares, as written (b"" where absent)."""
    with open(p, "rb") as f:
        head = f.read(1 << 16)
    if p.suffix.lower() == ".ply":
        found = {b"vertex": b"", b"face": b""}
        for line in head.split(b"end_header", 1)[0].splitlines():
            parts = line.split()
            if len(parts) == 3 and parts[0] == b"element" and parts[1] in found:
                found[parts[1]] = parts[2]
        return found[b"vertex"], found[b"face"]
    words = b" ".join(line.split(b"#", 1)[0] for line in head.splitlines()[:50]).split()
    if words and words[0].endswith(b"OFF"):
        counts = (words[1:3] if words[0] == b"OFF" or words[0].isalpha() else []) + [b"", b""]
        return counts[0], counts[1]
    return b"", b""


def _check_header_counts(p: Path, n_vertices: int, n_faces: int | None) -> None:
    """A PLY's or OFF's declared counts against what trimesh read (a truncated or damaged file is refused):
    the vertices exactly, the faces at least once each (a polygon is read as several triangles)."""
    nv, nf = _header_counts(p)
    if nv and (not nv.isdigit() or int(nv) != n_vertices):
        raise InputError(f"the header declares {nv.decode(errors='replace')} vertices, the file holds {n_vertices} "
                         "(truncated or damaged)")
    if nf and (not nf.isdigit() or int(nf) > (n_faces or 0)):
        raise InputError(f"the header declares {nf.decode(errors='replace')} faces, the file holds {n_faces or 0} "
                         "(truncated or damaged)")
