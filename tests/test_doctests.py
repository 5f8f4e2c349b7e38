"""The docstrings of the public API: their examples run (doctest), and they are complete numpydoc.

(a) Every public function and class of the public modules (their ``__all__``; a module listed there,
as in :mod:`invpose.ga`, contributes its own ``__all__``) has its ``>>>`` examples run in the globals of
the module that defines it (as :func:`doctest.testmod` does), with ``np`` and ``invpose`` added, and
``NORMALIZE_WHITESPACE | ELLIPSIS``. Examples print rounded numbers or
booleans, so the expected output is the same on every platform.

(b) Every public function of the core modules has numpydoc ``Parameters``, ``Returns`` and
``Examples`` sections (the last with at least one ``>>>`` line). A function without parameters needs
no ``Parameters`` section. The camera, eye, imaging and ga docstrings join this check module by module:
add a module's name to :data:`NUMPYDOC_READY` once its docstrings are complete.
"""

from __future__ import annotations

import doctest
import importlib
import importlib.util
import inspect
import re
from typing import Any

import numpy as np
import pytest

import invpose

CORE_MODULES = (
    "invpose",
    "invpose.rotations",
    "invpose.io",
    "invpose.datasets",
    "invpose.retrieval.search",
    "invpose.retrieval.batch",
    "invpose.background",
    "invpose.density",
    "invpose.errors",
    "invpose.plot",
    "invpose.moments",
    "invpose.objects3d",
)
OTHER_MODULES = ("invpose.camera", "invpose.eye", "invpose.imaging", "invpose.ga")
#: Modules of OTHER_MODULES whose docstrings are complete: the numpydoc check (b) runs on these.
NUMPYDOC_READY: tuple[str, ...] = ("invpose.camera", "invpose.eye", "invpose.imaging", "invpose.ga")

# Submodules that need an optional extra: left out where it is not installed (the [ga] extra).
_EXTRA = {"invpose.ga.g3": "kingdon", "invpose.ga.pga": "kingdon", "invpose.ga.projective3": "kingdon"}
_FLAGS = doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS


def _missing_extra(name: str) -> bool:
    return name in _EXTRA and importlib.util.find_spec(_EXTRA[name]) is None


def _public(name: str) -> list[tuple[str, Any]]:
    """``(qualified name, object)`` for the public functions and classes of a module (its ``__all__``,
    or the names it defines where it has none), submodules listed in ``__all__`` expanded."""
    mod = importlib.import_module(name)
    names = getattr(mod, "__all__", None)
    if names is None:
        names = [n for n, v in vars(mod).items() if not n.startswith("_") and getattr(v, "__module__", None) == name]
    out: list[tuple[str, Any]] = []
    for n in names:
        if _missing_extra(f"{name}.{n}"):
            continue
        obj = getattr(mod, n)
        if inspect.ismodule(obj):
            out += _public(obj.__name__)
        elif callable(obj):  # functions (lru_cache wrappers included) and classes
            out.append((f"{name}.{n}", obj))
    return out


def _section(doc: str, title: str) -> str | None:
    """The body of a numpydoc section (up to the next section header), or None where it is missing."""
    m = re.search(rf"^[ \t]*{title}\n[ \t]*-{{3,}}\n(.*?)(?=^[ \t]*\w[\w ]*\n[ \t]*-{{3,}}\n|\Z)", doc, re.M | re.S)
    return None if m is None else m.group(1)


def _missing_sections(func: Any) -> list[str]:
    doc = inspect.getdoc(func) or ""
    missing = []
    params = [p for p in inspect.signature(func).parameters.values() if p.name not in ("self", "cls")]
    if params and _section(doc, "Parameters") is None:
        missing.append("Parameters")
    if _section(doc, "Returns") is None and _section(doc, "Yields") is None:
        missing.append("Returns")
    examples = _section(doc, "Examples")
    if examples is None or ">>>" not in examples:
        missing.append("Examples")
    return missing


def _run_doctests(name: str) -> tuple[int, list[str]]:
    finder = doctest.DocTestFinder(recurse=False, exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=_FLAGS)
    failures: list[str] = []
    attempted = 0
    for qualname, obj in _public(name):
        globs = {**vars(inspect.getmodule(obj)), "np": np, "invpose": invpose}  # as doctest.testmod
        for test in finder.find(obj, qualname, globs=globs):
            result = runner.run(test, out=failures.append)
            attempted += result.attempted
    return attempted, failures


@pytest.mark.parametrize("name", CORE_MODULES + OTHER_MODULES)
def test_docstring_examples_run(name: str) -> None:
    _, failures = _run_doctests(name)
    assert not failures, "".join(failures)


def _check_numpydoc(name: str) -> None:
    incomplete = {
        qualname: missing
        for qualname, obj in _public(name)
        if not inspect.isclass(obj) and (missing := _missing_sections(obj))
    }
    assert not incomplete, f"{len(incomplete)} public functions lack numpydoc sections: {incomplete}"


@pytest.mark.parametrize("name", CORE_MODULES)
def test_core_numpydoc_complete(name: str) -> None:
    _check_numpydoc(name)


@pytest.mark.parametrize(
    "name", [pytest.param(m, marks=pytest.mark.skipif(m not in NUMPYDOC_READY, reason="docstrings not complete yet"))
             for m in OTHER_MODULES]
)
def test_other_numpydoc_complete(name: str) -> None:
    _check_numpydoc(name)


def test_section_parser() -> None:
    def documented(x: int) -> int:
        """One line.

        Parameters
        ----------
        x : int
            A number.

        Returns
        -------
        int

        Examples
        --------
        >>> documented(1)
        1
        """
        return x

    def bare(x: int) -> int:
        """One line; ``Examples`` named in the text is no section."""
        return x

    assert _missing_sections(documented) == []
    assert _missing_sections(bare) == ["Parameters", "Returns", "Examples"]
