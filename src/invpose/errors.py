"""Exceptions shared by every floor of invpose.

``InputError`` is bad input (unreadable file, NaN, empty object, wrong shape): the CLI turns it into a
one-line message on stderr and exit code 2. An *undetermined* answer is never an exception: results
carry ``degenerate`` and ``reason`` fields and the CLI exits with code 3.
"""

from __future__ import annotations


class InputError(ValueError):
    """Input that cannot be processed; the message is one line meant for the user."""


class DegenerateError(RuntimeError):
    """Raised where a function must return a bare number but the answer is undetermined (e.g.
    :func:`invpose.invariants` of a symmetric object, ``camera_rotation(..., strict=True)``); the
    result-object functions report ``degenerate`` and ``reason`` instead."""
