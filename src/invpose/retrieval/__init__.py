"""Retrieval: measure many object files into one table, then search it by invariant distance.

* :mod:`invpose.retrieval.batch`: :func:`run_batch` writes one row per object file (pose, complete
  invariants, errors) to CSV or Parquet, resumable, in this process, a local pool or on dask;
* :mod:`invpose.retrieval.search`: :func:`search` ranks the rows of such a table (the *index*) by
  invariant distance to a query object.

The old import paths ``invpose.batch`` and ``invpose.search`` still work (they re-export these).
"""

from __future__ import annotations

from .batch import BatchOptions, BatchSummary, run_batch
from .search import Index, SearchHit, SearchResult, load_index, search

__all__ = ["BatchOptions", "BatchSummary", "run_batch", "Index", "SearchHit", "SearchResult", "load_index", "search"]
