"""The optional numba kernels of the moment passes (extra ``[fast]``): found once, or None.

``INVPOSE_NO_NUMBA=1`` forces the pure-numpy paths (the tests compare both).
"""

from __future__ import annotations

import importlib
import os
from functools import cache
from typing import Any


@cache
def compiled(module: str, name: str) -> Any:
    """``module.name`` (a module of this package that imports numba), or None without numba or with
    ``INVPOSE_NO_NUMBA=1``."""
    if os.environ.get("INVPOSE_NO_NUMBA", "") not in ("", "0"):
        return None
    try:
        return getattr(importlib.import_module(module, __package__), name)
    except ImportError:
        return None
