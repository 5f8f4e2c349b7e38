"""The old import path of :mod:`invpose.retrieval.search`, kept so that code written against it still runs.

New code imports :mod:`invpose.retrieval.search` (or :mod:`invpose.retrieval`); this module re-exports its
public names and nothing else.
"""

from __future__ import annotations

from .retrieval.search import *  # noqa: F403
from .retrieval.search import __all__  # noqa: F401
