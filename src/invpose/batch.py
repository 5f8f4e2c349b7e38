"""The old import path of :mod:`invpose.retrieval.batch`, kept so that code written against it still runs.

New code imports :mod:`invpose.retrieval.batch` (or :mod:`invpose.retrieval`); this module re-exports its
public names and nothing else.
"""

from __future__ import annotations

from .retrieval.batch import *  # noqa: F403
from .retrieval.batch import __all__  # noqa: F401
from .retrieval.batch import columns, expand_inputs, process_file, write_table  # noqa: F401 - public here before
