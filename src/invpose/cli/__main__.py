"""``python -m invpose.cli``: the same as ``python -m invpose`` (kept for scripts written against it)."""

from __future__ import annotations

import sys

from . import main

if __name__ == "__main__":  # pragma: no cover - run as a subprocess
    sys.exit(main())
