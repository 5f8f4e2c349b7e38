"""The ``invpose`` command.

Each topic registers its subcommands in a module of :mod:`invpose.commands` (``objects3d``,
``camera``, ``eye``, ``calib``, ``batch``); this file only builds the parser, runs the chosen handler
and turns its :class:`~invpose.commands.common.CommandResult` into output and an exit code:

* 0 success; 1 internal error (a bug: one line, ``INVPOSE_DEBUG=1`` shows the traceback);
  2 bad input or usage (one line on stderr, nothing on stdout); 3 undetermined answer
  (degenerate): the JSON object is still printed, with ``"degenerate": true`` and a ``"reason"``.
* ``--json``: exactly one JSON object on stdout; otherwise readable text.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
from typing import Sequence

from .errors import InputError

#: Topic modules that register subcommands; a module that does not exist yet is skipped.
COMMAND_MODULES = ("objects3d", "camera", "eye", "calib", "batch")


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line usage error and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"invpose: error: {message}\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="invpose", description="pose and invariants under rotation groups, without point correspondences")
    from . import __version__

    parser.add_argument("--version", action="version", version=f"invpose {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMAND_MODULES:
        try:
            mod = importlib.import_module(f"invpose.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"invpose.commands.{name}":
                continue
            raise
        mod.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "handler", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        result = args.handler(args)
    except InputError as exc:
        sys.stderr.write(f"invpose {args.command}: error: {_one_line(str(exc))}\n")
        return 2
    except (OSError, MemoryError) as exc:
        sys.stderr.write(f"invpose {args.command}: error: {_one_line(str(exc))}\n")
        return 2
    except Exception as exc:  # a bug, not the user's fault: one line, exit 1 (INVPOSE_DEBUG=1 re-raises)
        if os.environ.get("INVPOSE_DEBUG"):
            raise
        sys.stderr.write(f"invpose {args.command}: internal error: {type(exc).__name__}: {_one_line(str(exc))}\n")
        return 1
    if getattr(args, "json", False):
        sys.stdout.write(json.dumps(result.payload, allow_nan=False) + "\n")
    else:
        sys.stdout.write(result.text.rstrip("\n") + "\n")
    for w in result.payload.get("warnings", []) if not getattr(args, "json", False) else []:
        sys.stderr.write(f"warning: {w}\n")
    return result.exit_code


def _one_line(msg: str) -> str:
    return " ".join(msg.split()) or "invalid input"


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
