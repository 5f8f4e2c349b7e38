"""``python -m invpose``: the command-line interface (:func:`invpose.cli.main`)."""

from __future__ import annotations

import sys

from .cli import main

if __name__ == "__main__":  # pragma: no cover - exercised by the CLI tests as a subprocess
    sys.exit(main())
