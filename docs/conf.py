"""Sphinx configuration: the API reference from the numpydoc docstrings, the Markdown pages as the user guide.

Build (warnings are errors, as in CI)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html

Needs the ``[docs]`` extra (``pip install -e ".[test,docs]"``; kingdon, from ``[ga]``/``[test]``, for
``invpose.ga.g3``, ``pga`` and ``projective3``). The build runs no example and reaches no network:
there is no intersphinx, and cross-references that do not resolve (numpy, scipy, python names) stay
plain text because ``nitpicky`` is off.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))  # for _apigen
sys.path.insert(0, str(HERE.parent / "src"))  # the checkout's invpose, installed or not

import _apigen  # noqa: E402

import invpose  # noqa: E402

project = "invpose"
author = "the invpose developers"
copyright = "the invpose developers"
release = invpose.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_templates", "examples", "figures", "Thumbs.db", ".DS_Store"]
templates_path = ["_templates"]

# -- the API reference ------------------------------------------------------------------------------
# Objects left out of the API reference, {"module.name": "why"}: only docstrings whose real defects
# (malformed reStructuredText) break the -W build and cannot be fixed here (src/ is not this file's to
# edit). An object is left out of every page that lists it; for a module, only its docstring is left
# out (the page says so) and its members stay.
# TODO: remove each entry once its docstring is fixed in src/; the goal is an empty dict.
API_EXCLUDE_DOCSTRING_DEFECTS: dict[str, str] = {}

_apigen.EXCLUDE.update(API_EXCLUDE_DOCSTRING_DEFECTS)
_apigen.write_pages()  # docs/api/generated/<module>.rst from each module's __all__

autosummary_generate = True
# What each module page lists comes from __all__ (docs/_apigen.py writes the lists); the stubs
# autosummary writes are for the listed objects only.
autosummary_ignore_module_all = False
autosummary_imported_members = False
# Stubs whose names differ only in case (invpose.pose / invpose.Pose) get distinct file names.
autosummary_filename_map = _apigen.filename_map()

# Constants with a long value (io.READERS, an array) are shown without it (docs/_templates/autosummary/data.rst).
autosummary_context = {"long_values": _apigen.long_values()}

autodoc_member_order = "bysource"
autodoc_typehints = "signature"
# invpose.ga.g3/pga/projective3 import kingdon lazily; nothing is mocked: a missing import is an error.
autodoc_mock_imports: list[str] = []

# numpydoc: class pages list their methods and properties through autodoc (:members: in the class
# template); numpydoc's own member tables would list them a second time (and as stub pages of their own).
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
# Types in Parameters/Returns stay plain text: with no intersphinx they would be unresolved links.
numpydoc_xref_param_type = False
# The docstring rules are checked by tests/test_doctests.py, not by the docs build.
numpydoc_validation_checks: set[str] = set()

nitpicky = False  # unresolved :func:/:class: roles (numpy, scipy, python objects) stay plain text


def _fix_summaries() -> None:
    """autosummary's one-line summaries: do not cut a sentence inside inline markup or after "eq.".

    Tooling, not the docstrings: autosummary takes the text up to the first ". " and means to go on to
    the next one when that cut breaks inline markup, but its check parses the whole paragraph instead
    of the cut (Sphinx 8 and 9), so a first sentence with a literal such as {q : q . m = 0} left an
    unclosed literal in the table ("Inline literal start-string without end-string"); and "eq.", "Sec.", ...
    in a citation ended the sentence. The docstrings themselves are rendered and checked in full.
    """
    from docutils import nodes
    from sphinx.ext import autosummary

    original = autosummary.extract_summary
    abbreviations = (*autosummary.WELL_KNOWN_ABBREVIATIONS, "eq.", "eqs.", "Eq.", "Sec.", "Secs.", "sec.",
                     "Ch.", "ch.", "Thm.", "App.", "Fig.", "cf.", "n.d.", "No.", "no.", "p.", "pp.")

    def clean(text: str, settings) -> bool:
        return not any(autosummary._parse_summary([text], settings).findall(nodes.system_message))

    def extract_summary(doc, settings) -> str:
        summary = original(doc, settings)
        if clean(summary, settings) and not summary.endswith(abbreviations):
            return summary
        stanza: list[str] = []
        for line in doc:  # the first paragraph, as autosummary takes it
            if line.strip():
                stanza.append(line.strip())
            elif stanza:
                break
        sentences = autosummary.periods_re.split(" ".join(stanza))
        for i in range(1, len(sentences)):
            candidate = ". ".join(sentences[:i]).rstrip(".") + "."
            if not candidate.endswith(abbreviations) and clean(candidate, settings):
                return candidate
        return " ".join(stanza)

    autosummary.extract_summary = extract_summary


_fix_summaries()


def _reference_module_citations(app, what, name, obj, options, lines) -> None:
    """Module docstrings' References sections: cite each entry once in a LaTeX-only line.

    Tooling, not the docstrings: numpydoc does this for functions and classes (so a References section
    whose entries the text does not cite raises no "Citation ... is not referenced"), but it leaves
    module docstrings as they are. This does the same for modules, after numpydoc has given the
    labels their unique prefixes.
    """
    if what != "module":
        return
    labels = [m.group(1) for m in (re.match(r"^\s*\.\. +\[([^\]]+)\]", line) for line in lines) if m]
    if labels:
        lines += ["", ".. only:: latex", "", "   " + ", ".join(f"[{label}]_" for label in labels), ""]


_DOCUMENTED = _apigen.documented()


def _resolve_other_names(app, env, node, contnode):
    """A cross-reference to a documented object under another of its names links to its page.

    ``:func:`invpose.pose``` and ``:func:`invpose.moments.wigner.generators``` name objects whose page
    is ``invpose.objects3d.pose`` and ``invpose.moments.generators`` (one page per object, see
    ``_apigen.homes``); without this they would stay plain text. Names that are no documented object
    (numpy, scipy, private helpers) stay unresolved, as before: nitpicky is off.
    """
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "").lstrip("~.")
    module = node.get("py:module") or ""
    for name in (target, f"{module}.{target}" if module else None):
        if not name or not name.startswith("invpose"):
            continue
        full = _DOCUMENTED.get(id(_apigen.lookup(name)))
        if full and full != name:
            return env.domains["py"].resolve_xref(env, node["refdoc"], app.builder, "obj", full, node, contnode)
    return None


def setup(app) -> None:
    app.connect("autodoc-process-docstring", _reference_module_citations, priority=900)
    app.connect("missing-reference", _resolve_other_names)


# -- the Markdown pages -----------------------------------------------------------------------------
# Links such as [scale.md](scale.md#columns) need the headings' anchors.
myst_heading_anchors = 4

# -- HTML -------------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"invpose {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_show_sourcelink = False
