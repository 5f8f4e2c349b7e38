"""What every subcommand shares: exit codes, the parser and its help format, ``--json``, JSON-safe
conversion."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._files import number_type
from ..errors import one_line

#: Exit codes of ``invpose`` (docs/cli.md): success; a bug (one line, ``INVPOSE_DEBUG=1`` shows the
#: traceback); bad input or usage (one line on stderr, nothing on stdout); an undetermined answer (the
#: JSON object is still printed, with ``"degenerate": true`` and a ``"reason"``).
EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
EXIT_DEGENERATE = 3


class HelpFormatter(argparse.HelpFormatter):
    """Every option's help ends with its range (from a :func:`bounded_int` / :func:`bounded_number`
    type) and its default, unless the text already says them; flags (no value) and options without a
    default (their text says what happens then) get no default note."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        notes = []
        span = getattr(action.type, "span", None)
        if span and span not in text:
            notes.append(span)
        shows_default = "default" in text.lower()
        if (action.option_strings and action.nargs != 0 and not action.required and not shows_default
                and action.default not in (None, argparse.SUPPRESS)):
            notes.append("default: %(default)s")
        if not notes:
            return text
        i = text.rfind(" (default")
        if span and i >= 0 and text.endswith(")") and len(notes) == 1:  # one parenthesis: range first
            return f"{text[:i]} ({span}; {text[i + 2:]}"
        return f"{text} ({'; '.join(notes)})"


class Parser(argparse.ArgumentParser):
    """argparse with :class:`HelpFormatter` and a one-line usage error ``invpose CMD: message``, exit 2."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # type: ignore[override]
        fail(self.prog, message)


def fail(prog: str, message: str) -> None:
    """Write ``prog: message`` as one line on stderr and exit with :data:`EXIT_BAD_INPUT`."""
    sys.stderr.write(f"{prog}: {one_line(message, default='invalid usage')}\n")
    raise SystemExit(EXIT_BAD_INPUT)


def _num(x: float) -> str:
    """A bound as a user types it, the shorter of ``1000`` / ``1e3`` (``0.001`` / ``1e-3``)."""
    def tidy(s: str) -> str:  # 1e+03 -> 1e3, 1e-05 -> 1e-5
        return s.replace("e+0", "e").replace("e-0", "e-").replace("e+", "e")

    plain = str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else tidy(f"{x:g}")
    power = tidy(f"{x:.0e}")
    return power if float(power) == x and len(power) < len(plain) else plain


def _span(low: float | None, high: float | None) -> str:
    """``"3..20"``, ``">= 1"`` or ``"<= 5"``."""
    if low is not None and high is not None:
        return f"{_num(low)}..{_num(high)}"
    return f">= {_num(low)}" if low is not None else f"<= {_num(high)}"  # type: ignore[arg-type]


def bounded_int(low: int | None = None, high: int | None = None, *, also: tuple[int, ...] = ()) -> Callable[[str], int]:
    """An argparse ``type=``: an integer within ``low..high`` (or one of ``also``); its ``span`` (e.g.
    ``"3..20"``) is shown in the help. A bad value is a one-line usage error (exit 2)."""
    span = _span(low, high) if (low, high) != (None, None) else ""
    span += "".join(f" or {a}" for a in also)

    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer ({span or 'any'}), got {text!r}") from None
        if n not in also and ((low is not None and n < low) or (high is not None and n > high)):
            raise argparse.ArgumentTypeError(f"must be an integer {span}, got {n}")
        return n

    parse.__name__ = "integer"
    parse.span = span  # type: ignore[attr-defined]
    return parse


def bounded_number(name: str, *, positive: bool = False, low: float | None = None,
                   high: float | None = None) -> Callable[[str], float]:
    """An argparse ``type=``: a finite float (:func:`invpose._files.number_type`) whose range is shown
    in the help (``"> 0"``, ``"1e-9..1e9"``)."""
    parse = number_type(name, positive=positive, low=low, high=high)
    span = _span(low, high) if (low, high) != (None, None) else ""
    if positive and (low is None or low <= 0):
        span = f"> 0, {span}" if span else "> 0"
    parse.span = span  # type: ignore[attr-defined]
    return parse


@dataclass
class CommandResult:
    """A handler's answer: the JSON ``payload``, the human ``text``, and the exit code."""

    payload: dict[str, Any]
    text: str
    exit_code: int = EXIT_OK


def add_command(
    sub: Any, name: str, handler: Callable[[argparse.Namespace], CommandResult], help: str, *,
    reads_volumes: bool = False,
) -> argparse.ArgumentParser:
    """Add subcommand ``name`` with ``--json`` (and ``--max-voxels`` where it ``reads_volumes``);
    ``handler(args)`` returns a CommandResult. ``args.command_prog`` is the subcommand's name for
    messages (``invpose camrot``)."""
    p = sub.add_parser(name, help=help, description=help)
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout (default: readable text)")
    if reads_volumes:
        p.add_argument("--max-voxels", type=bounded_int(1), default=None, metavar="N",
                       help="largest volume (voxels) read from a compressed or header-described file "
                            "(default 134217728 = 512^3; docs/io.md)")
    p.set_defaults(handler=handler, command_prog=p.prog)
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
