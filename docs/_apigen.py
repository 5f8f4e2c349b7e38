"""Write the API reference's module pages from each public module's ``__all__``.

``docs/conf.py`` runs :func:`write_pages` before autosummary reads the sources; the pages go to
``docs/api/generated/`` (not kept in git), one per module in :data:`MODULES`, each an ``automodule``
(the module docstring) followed by ``autosummary`` tables of its classes, functions and data, in
``__all__`` order. autosummary then writes one stub page per listed object into the same folder.
An object that several modules export (``invpose.pose`` is ``invpose.objects3d.pose``) has one page,
under its home module (:func:`homes`); the other tables link to it.

A module without ``__all__`` (``invpose.density``, ``invpose.background`` at the time of writing) lists
the public names defined in the module itself (not the ones it imports) and its upper-case constants.
Names in :data:`EXCLUDE` are left out (``conf.py`` says why each is there). Run
``python docs/_apigen.py`` to write the pages without Sphinx.
"""

from __future__ import annotations

import importlib
import inspect
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
OUT = HERE / "api" / "generated"

#: The public modules, in the order of the API reference's table of contents, with a one-line title.
MODULES: dict[str, str] = {
    "invpose": "top-level API",
    "invpose.density": "volumes, meshes, point sets",
    "invpose.io": "reading objects from files",
    "invpose.background": "the scanner background model",
    "invpose.datasets": "built-in sample objects",
    "invpose.moments": "geometric, spherical and Wigner moments",
    "invpose.objects3d": "pose, invariants and alignment of 3-D objects",
    "invpose.rotations": "rotation representations",
    "invpose.camera": "camera-rotation invariants, pinhole and epipolar geometry",
    "invpose.camera.selfcalib": "camera self-calibration",
    "invpose.camera.p3camera": "the pinhole camera in G(1,3,0)",
    "invpose.eye": "Listing's law and binocular heads",
    "invpose.imaging": "2-D warps and the affine group",
    "invpose.ga": "geometric algebra",
    "invpose.ga.projective": "projective plane geometry (numpy)",
    "invpose.ga.g3": "G(3,0,0): rotors and quaternions",
    "invpose.ga.pga": "the motor algebra G(3,0,1)",
    "invpose.ga.projective3": "P^3 in G(1,3,0)",
    "invpose.retrieval": "batch tables and shape retrieval",
    "invpose.plot": "figures",
}

#: ``{"module.name": "why"}``: objects left out of the reference. Filled from ``conf.py``.
EXCLUDE: dict[str, str] = {}


def public_names(module) -> list[str]:
    """``__all__`` of `module`, or its own public names when it has none (dunder names left out)."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [
            n
            for n, obj in vars(module).items()
            if not n.startswith("_")
            and not inspect.ismodule(obj)
            and (getattr(obj, "__module__", None) == module.__name__ if callable(obj) else n.isupper())
        ]
    return [n for n in names if not (n.startswith("__") and n.endswith("__"))]


def _kind(obj) -> str:
    if inspect.ismodule(obj):
        return "module"
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if callable(obj):
        return "function"
    return "data"


_SECTIONS = {
    "module": "Submodules",
    "class": "Classes",
    "exception": "Exceptions",
    "function": "Functions",
    "data": "Constants",
}


def _home_module(obj, exporters: list[str]) -> str:
    """Of the modules in `exporters` (each exports `obj`), the one whose object page describes it.

    The deepest public module the object is defined in (``invpose.Pose`` is documented as
    ``invpose.objects3d.Pose``: its ``__module__`` is ``invpose.objects3d.pose``); the first exporter
    when none contains it.
    """
    defined = getattr(obj, "__module__", None) or ""
    inside = [m for m in exporters if defined == m or defined.startswith(m + ".")]
    return max(inside, key=len) if inside else exporters[0]


def homes() -> dict[str, str]:
    """``{"module.name": "home.module.name"}`` for every listed class and function.

    One object re-exported by several public modules gets one page, under its home module's name
    (:func:`_home_module`); the other modules' tables link to that page. Documenting a class under two
    names would describe its canonical name twice (Sphinx: "duplicate object description").
    """
    exported: dict[int, list[tuple[str, str, object]]] = {}
    for modname in MODULES:
        module = importlib.import_module(modname)
        for name in public_names(module):
            obj = getattr(module, name)
            if _kind(obj) in ("class", "exception", "function"):
                exported.setdefault(id(obj), []).append((modname, name, obj))
    out = {}
    for entries in exported.values():
        obj = entries[0][2]
        home = _home_module(obj, [m for m, _, _ in entries])
        home_name = next(n for m, n, _ in entries if m == home)
        for modname, name, _ in entries:
            out[f"{modname}.{name}"] = f"{home}.{home_name}"
    return out


def module_page(modname: str, title: str, home: dict[str, str]) -> str:
    """The reStructuredText of one module's page."""
    module = importlib.import_module(modname)
    groups: dict[str, list[str]] = {k: [] for k in _SECTIONS}
    for name in public_names(module):
        full = f"{modname}.{name}"
        if (full in EXCLUDE or home.get(full) in EXCLUDE) and not inspect.ismodule(getattr(module, name)):
            continue
        groups[_kind(getattr(module, name))].append(name)
    head = f"``{modname}``: {title}"
    lines = [head, "=" * len(head), ""]
    if modname in EXCLUDE:  # the module docstring is left out (see conf.py), its members are not
        lines += [f".. py:module:: {modname}", "", ".. note::", "",
                  f"   The module docstring is left out of this build: {EXCLUDE[modname]}", ""]
    else:
        lines += [f".. automodule:: {modname}", "   :no-members:", ""]
    lines += [f".. currentmodule:: {modname}", ""]
    for kind, section in _SECTIONS.items():
        names = groups[kind]
        if not names:
            continue
        lines += [section, "-" * len(section), ""]
        if kind == "module":
            lines += [f"- :mod:`{modname}.{n}`" for n in names] + [""]
            continue
        lines += [".. autosummary::", "   :toctree: .", "   :nosignatures:"]
        if kind in ("class", "exception"):
            lines += ["   :template: class.rst"]
        lines += [""]
        for n in names:
            full = home.get(f"{modname}.{n}", f"{modname}.{n}")
            if full == f"{modname}.{n}":
                lines += [f"   {n}"]
            else:  # relative to the current module where it is inside it (autosummary asks for that)
                lines += [f"   ~{full.removeprefix(modname + '.')}"]
        lines += [""]
    return "\n".join(lines)


def filename_map() -> dict[str, str]:
    """Stub names that differ only in case (``invpose.pose`` and ``invpose.Pose``) get distinct files.

    Sphinx's ``autosummary_filename_map``: without it the two stubs overwrite each other on a
    case-insensitive file system (macOS, Windows).
    """
    seen: set[str] = set()
    out: dict[str, str] = {}
    for full in sorted(set(homes().values())):  # "invpose.X" sorts before "invpose.x": the class keeps its name
        if full.lower() in seen:
            out[full] = f"{full}-2"
        seen.add(full.lower())
    return out


def lookup(dotted: str):
    """The object a dotted name ``invpose.a.b.c`` names (importing its module), or None.

    An attribute wins over a submodule of the same name, as in autosummary: ``invpose.objects3d.pose``
    is the function that ``invpose.objects3d`` exports, not the module ``invpose/objects3d/pose.py``.
    """
    parts = dotted.split(".")
    for i in range(len(parts) - 1, 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        try:
            for part in parts[i:]:
                obj = getattr(obj, part)
        except AttributeError:
            break
        return obj
    try:
        return importlib.import_module(dotted)
    except ImportError:
        return None


def documented() -> dict[int, str]:
    """``{id(obj): "module.name"}`` for every object with a page of its own.

    Classes and functions under their home name (:func:`homes`); constants that are containers or
    arrays under the first module that lists them (numbers and strings are left out: equal values
    may be one object).
    """
    out = {}
    for modname in MODULES:
        module = importlib.import_module(modname)
        for name in public_names(module):
            obj = getattr(module, name)
            if _kind(obj) == "data" and not isinstance(obj, (int, float, complex, str, bytes, type(None))):
                out.setdefault(id(obj), f"{modname}.{name}")
    out.update({id(lookup(full)): full for full in set(homes().values())})
    return out


def long_values(limit: int = 200) -> list[str]:
    """Listed constants whose ``repr`` is longer than `limit` characters (a table of readers, an array).

    Their pages show the name, type and docstring but not the value (the data template reads this
    list through ``autosummary_context``).
    """
    out = []
    for modname in MODULES:
        module = importlib.import_module(modname)
        for name in public_names(module):
            obj = getattr(module, name)
            if _kind(obj) == "data" and len(repr(obj)) > limit:
                out.append(f"{modname}.{name}")
    return out


def write_pages() -> list[str]:
    """Write the module pages (only those whose text changed, so Sphinx rebuilds no more than needed)."""
    OUT.mkdir(parents=True, exist_ok=True)
    names = []
    home = homes()
    for modname, title in MODULES.items():
        path = OUT / f"{modname}.rst"
        text = module_page(modname, title, home)
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
        names.append(f"generated/{modname}")
    return names


if __name__ == "__main__":
    sys.path.insert(0, str(HERE.parent / "src"))
    print("\n".join(write_pages()))
