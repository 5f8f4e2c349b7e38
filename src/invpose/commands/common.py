"""What every subcommand shares: the result type, ``--json``, JSON-safe conversion."""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_DEGENERATE = 3


@dataclass
class CommandResult:
    """A handler's answer: the JSON ``payload``, the human ``text``, and the exit code."""

    payload: dict[str, Any]
    text: str
    exit_code: int = EXIT_OK


def add_command(
    sub: Any, name: str, handler: Callable[[argparse.Namespace], CommandResult], help: str
) -> argparse.ArgumentParser:
    """Add subcommand ``name`` with ``--json`` and ``--max-voxels``; ``handler(args)`` returns a CommandResult."""
    p = sub.add_parser(name, help=help, description=help)
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--max-voxels", type=int, default=None, metavar="N",
                   help="largest volume (voxels) read from a compressed or header-described file "
                        "(default 134217728 = 512^3; docs/io.md)")
    p.set_defaults(handler=handler)
    return p


def jsonable(x: Any) -> Any:
    """Convert numpy scalars/arrays (nested) to plain Python; non-finite floats become None."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.floating, float)):
        f = float(x)
        return f if math.isfinite(f) else None
    if isinstance(x, complex):
        return [jsonable(x.real), jsonable(x.imag)]
    return x


def degenerate_exit(degenerate: bool) -> int:
    return EXIT_DEGENERATE if degenerate else EXIT_OK


def format_matrix(m: np.ndarray, indent: str = "  ", digits: int = 6) -> str:
    rows = [" ".join(f"{v: .{digits}f}" for v in row) for row in np.asarray(m)]
    return "\n".join(indent + r for r in rows)
