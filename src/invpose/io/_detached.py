"""Files that a header names: checked as inputs before any reader follows them.

A MetaImage header (``.mhd``, ``.mha``: ``ElementDataFile``), an NRRD header (``.nhdr``, ``.nrrd``:
``data file:``) and a glTF scene (``.gltf``, ``.glb``: ``buffers[].uri``, ``images[].uri``) may name
another file that holds the data. SimpleITK and trimesh follow such a name wherever it points: a
header could read any file of the machine as voxels, or hang on a FIFO. Here each named file must be
a regular, readable, non-empty file (:func:`invpose._files.existing_input`) in the header's own folder
or below it; anything else is an :class:`~invpose.errors.InputError` that names the header and the
file. Embedded data (``LOCAL``, ``data:`` URIs, the ``.glb`` binary chunk) needs no check.
"""

from __future__ import annotations

import json
import os
import struct
from pathlib import Path
from urllib.parse import unquote

from .._files import existing_input
from ..errors import InputError

__all__ = ["check_named_files"]

#: The most of a header read to find the names (headers are a few hundred bytes).
HEADER_BYTES = 1 << 16


def check_named_files(path: Path) -> None:
    """Check every data file that the header ``path`` names (no-op for formats that name none).

    Parameters
    ----------
    path : Path
        A ``.mhd``/``.mha``/``.nhdr``/``.nrrd``/``.gltf``/``.glb`` file (other suffixes: nothing to check).

    Raises
    ------
    InputError
        A named file outside the header's folder, missing, not a regular file (a FIFO, a device, a
        directory), empty or unreadable; or a file-name pattern (``%d`` lists), which is not followed.
    """
    name = path.name.lower()
    if name.endswith((".mhd", ".mha")):
        names = _metaimage_names(path)
    elif name.endswith((".nhdr", ".nrrd")):
        names = _nrrd_names(path)
    elif name.endswith(".gltf"):
        names = _gltf_names(path, _read_json(path))
    elif name.endswith(".glb"):
        names = _gltf_names(path, _glb_json(path))
    else:
        return
    for data_name in names:
        _check_companion(path, data_name)


def _check_companion(header: Path, data_name: str) -> None:
    if "%" in data_name:
        raise InputError(f"{header}: names its data by a pattern ({data_name!r}); give the files' names")
    if "\0" in data_name:
        raise InputError(f"{header}: names a data file with a NUL byte in its name ({data_name!r})")
    target = Path(data_name)
    target = target if target.is_absolute() else header.parent / target
    folder, resolved = header.parent.resolve(), target.resolve()
    if os.path.commonpath([folder, resolved]) != str(folder):
        raise InputError(f"{header}: its data file {data_name!r} lies outside the header's folder {folder}; "
                         "copy it beside the header")
    try:
        existing_input(resolved)  # a regular, readable, non-empty file (not a FIFO or a device)
    except InputError as exc:
        why = str(exc).removeprefix(f"{resolved}: ")
        raise InputError(f"{header}: its data file {data_name!r}: {why}") from None


def _head_lines(path: Path) -> list[str]:
    with open(path, "rb") as fh:
        raw = fh.read(HEADER_BYTES)
    return raw.decode("latin-1").splitlines()


def _metaimage_names(path: Path) -> list[str]:
    lines = _head_lines(path)
    for i, line in enumerate(lines):
        key, sep, value = line.partition("=")
        if sep and key.strip().lower() == "elementdatafile":
            value = value.strip()
            if value.upper() == "LOCAL":
                return []
            if value.upper().startswith("LIST"):
                return [ln.strip() for ln in lines[i + 1:] if ln.strip()]
            return [value]
    return []


def _nrrd_names(path: Path) -> list[str]:
    lines = _head_lines(path)
    for i, line in enumerate(lines):
        if not line.strip():
            return []  # the header ends at the first blank line: the data follow in this file
        key, sep, value = line.partition(":")
        if sep and key.strip().lower() in ("data file", "datafile"):
            value = value.strip()
            if value.upper().startswith("LIST"):
                return [ln.strip() for ln in lines[i + 1:] if ln.strip()]
            return [value]
    return []


def _read_json(path: Path) -> object:
    with open(path, "rb") as fh:
        raw = fh.read(HEADER_BYTES * 64)
    try:
        return json.loads(raw)
    except ValueError:
        raise InputError(f"{path}: not a glTF file (its JSON does not parse)") from None


def _glb_json(path: Path) -> object:
    with open(path, "rb") as fh:
        head = fh.read(20)
        if len(head) < 20 or head[:4] != b"glTF":
            raise InputError(f"{path}: not a binary glTF file")
        length, kind = struct.unpack("<I4s", head[12:20])
        if kind != b"JSON" or length > HEADER_BYTES * 64:
            raise InputError(f"{path}: a binary glTF file without a JSON chunk of a sensible size")
        raw = fh.read(length)
    try:
        return json.loads(raw)
    except ValueError:
        raise InputError(f"{path}: its glTF JSON chunk does not parse") from None


def _gltf_names(path: Path, doc: object) -> list[str]:
    if not isinstance(doc, dict):
        raise InputError(f"{path}: not a glTF document")
    names = []
    for section in ("buffers", "images"):
        for item in doc.get(section) or []:
            uri = item.get("uri") if isinstance(item, dict) else None
            if isinstance(uri, str) and not uri.startswith("data:"):
                names.append(unquote(uri))
    return names
