"""The ``invpose`` command.

Each topic registers its subcommands in a module of :mod:`invpose.cli` (``objects3d``,
``camera``, ``eye``, ``calib``, ``batch``, ``transform``); this file only builds the parser, runs the chosen handler
and turns its :class:`~invpose.cli._common.CommandResult` into output and an exit code:

* exit codes (:mod:`invpose.cli._common`): 0 success; 1 internal error (a bug: one line,
  ``INVPOSE_DEBUG=1`` shows the traceback); 2 bad input or usage (one line on stderr, nothing on
  stdout; also numbers so large that arithmetic overflows, data nested too deeply, out of memory); 3
  undetermined answer (degenerate): the JSON object is still printed, with ``"degenerate": true`` and
  a ``"reason"``.
* every error line names the subcommand: ``invpose camrot: --focal must be ...``.
* ``--json``: exactly one JSON object on stdout; otherwise readable text.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
import warnings
from collections.abc import Sequence

from . import batch, calib, camera, eye, objects3d, transform
from ._common import EXIT_BAD_INPUT, EXIT_DEGENERATE, EXIT_INTERNAL, EXIT_OK, Parser, fail
from ..errors import InputError, one_line

#: Topic modules that register subcommands, in the order of ``invpose --help`` (imported plainly: a broken
#: module is an error, not a missing command).
COMMAND_MODULES = (objects3d, camera, eye, calib, batch, transform)
#: Subcommands that measure many objects in one process: they use the compiled kernels from the start.
MANY_OBJECT_COMMANDS = ("batch", "search")


def build_parser() -> argparse.ArgumentParser:
    """The ``invpose`` parser with every topic's subcommands (``invpose COMMAND --help`` for each).

    Returns
    -------
    argparse.ArgumentParser

    Examples
    --------
    >>> from invpose.cli import build_parser
    >>> build_parser().parse_args(["moments", "v.npy", "--order", "2"]).order
    2
    """
    parser = Parser(prog="invpose", description="pose and invariants under rotation groups, without point "
                    "correspondences", epilog=f"exit codes: {EXIT_OK} success, {EXIT_INTERNAL} internal error, "
                    f"{EXIT_BAD_INPUT} bad input or usage, {EXIT_DEGENERATE} undetermined answer (degenerate); "
                    "docs/cli.md")
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"invpose {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for module in COMMAND_MODULES:
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``invpose argv``; returns the exit code (usage errors raise ``SystemExit(2)``).

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after ``invpose`` (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        0 success, 1 internal error, 2 bad input or usage, 3 undetermined answer (degenerate).

    Examples
    --------
    >>> import contextlib, io
    >>> from invpose.cli import main
    >>> with contextlib.redirect_stdout(io.StringIO()) as out:
    ...     code = main(["align", "--seed", "1", "--json"])
    >>> code, '"degenerate": false' in out.getvalue()
    (0, True)
    """
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    prog = getattr(args, "command_prog", None) or f"invpose {getattr(args, 'command', '')}".strip()
    if not getattr(args, "handler", None):
        where = " ".join(["invpose"] + [n for n in (getattr(args, "command", None),
                                                     getattr(args, "listing_command", None)) if n])
        fail(where, f"a subcommand is required ({where} --help lists them)")
    if extra:  # the subcommand's own message, not the top parser's "invpose: ..."
        fail(prog, f"unrecognized arguments: {' '.join(extra)}")
    code, out, notes, err = _run(args)
    if err is not None:
        sys.stderr.write(f"{prog}: {err}\n")
        return code
    sys.stdout.write(out)
    for w in notes:
        sys.stderr.write(f"warning: {w}\n")
    return code


#: Exceptions that are the input's fault wherever they arise: bad input (exit 2), never a traceback.
_BAD_INPUT = (InputError, OSError, MemoryError)
#: Numbers too large or nested data too deep: the input's fault too (exit 2, with the reason).
_TOO_LARGE = {OverflowError: "numbers too large (overflow)", FloatingPointError: "numbers too large (overflow)",
              RecursionError: "input nested too deeply"}


def _run(args: argparse.Namespace) -> tuple[int, str, list[str], str | None]:
    """Run the handler with the boundary's guards: the voxel limit (``--max-voxels``), overflow as an
    error, third-party warnings and log records kept off stderr. Returns ``(exit code, stdout text,
    warning lines, error line or None)``."""
    import numpy as np

    from .._files import limits

    max_voxels = getattr(args, "max_voxels", None)  # >= 1: its argparse type checks
    from .._accel import set_one_shot

    # one or two objects per process: numba starts (~1.5 s) only for work it speeds up by more than that
    previous_one_shot = set_one_shot(getattr(args, "command", None) not in MANY_OBJECT_COMMANDS)
    previous_log = logging.root.manager.disable
    logging.disable(logging.CRITICAL)  # tifffile, nibabel, distributed: no log lines before our one line
    try:
        with warnings.catch_warnings(record=True) as caught, np.errstate(over="raise"), limits(max_voxels=max_voxels):
            warnings.simplefilter("always")
            result = args.handler(args)
    except _BAD_INPUT as exc:
        return EXIT_BAD_INPUT, "", [], _message(exc)
    except tuple(_TOO_LARGE) as exc:
        detail = _message(exc)
        return EXIT_BAD_INPUT, "", [], f"{_TOO_LARGE[type(exc)]}{': ' + detail if detail != _NO_MESSAGE else ''}"
    except Exception as exc:  # a bug, not the user's fault: one line, exit 1 (INVPOSE_DEBUG=1 re-raises)
        if os.environ.get("INVPOSE_DEBUG"):
            raise
        return EXIT_INTERNAL, "", [], f"internal error: {type(exc).__name__}: {_message(exc)}"
    finally:
        logging.disable(previous_log)
        set_one_shot(previous_one_shot)  # in-process callers (tests, scripts) keep their own setting
    as_json = getattr(args, "json", False)
    if as_json:
        out = json.dumps(result.payload, allow_nan=False) + "\n"
    else:
        out = result.text.rstrip("\n") + "\n"
    notes = [] if as_json else [_cli_words(str(w)) for w in result.payload.get("warnings", [])]
    notes += [_cli_words(str(w.message)) for w in caught if _ours(w) and not as_json]
    return result.exit_code, out, notes, None


def _ours(w: warnings.WarningMessage) -> bool:
    """A warning raised by invpose itself (numpy's RuntimeWarnings and third-party notes are dropped)."""
    return "invpose" in str(w.filename) and not issubclass(w.category, RuntimeWarning)


def _cli_words(msg: str) -> str:
    """Library wording -> command-line wording (``force=True`` is ``--force`` here)."""
    return msg.replace("force=True", "--force").replace("lazy=True", "--lazy")


#: The line of an exception without a message.
_NO_MESSAGE = "invalid input"


def _message(exc: BaseException) -> str:
    """An exception's message as one line in command-line words."""
    return _cli_words(one_line(exc, default=_NO_MESSAGE))


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
