"""Exceptions shared by every floor of invpose.

``InputError`` is bad input (unreadable file, NaN, empty object, wrong shape): the CLI turns it into a
one-line message on stderr and exit code 2. An *undetermined* answer is never an exception: results
carry ``degenerate`` and ``reason`` fields and the CLI exits with code 3.
"""

from __future__ import annotations


class InputError(ValueError):
    """Input that cannot be processed; the message is one line meant for the user.

    Examples
    --------
    >>> from invpose.errors import InputError
    >>> try:
    ...     invpose.geometric_moments(np.zeros((4, 4, 4)))
    ... except InputError as exc:
    ...     print(exc)
    the volume is empty (all voxels are zero)
    """


class MissingExtraError(InputError, ImportError):
    """An optional dependency is not installed; the message names the extra that brings it, e.g.
    ``invpose.ga needs kingdon: pip install 'invpose[ga]'``. It is an :class:`InputError` (the CLI
    prints the one line and exits 2) and an :class:`ImportError` (``except ImportError`` catches it).

    Examples
    --------
    >>> from invpose.errors import InputError, MissingExtraError
    >>> exc = MissingExtraError("invpose.ga needs kingdon: pip install 'invpose[ga]'")
    >>> isinstance(exc, InputError), isinstance(exc, ImportError)
    (True, True)
    """


class UnknownOptionError(InputError, TypeError):
    """A keyword that the function does not take (a misspelt option): an :class:`InputError` that
    names the keyword and the known ones, and a :class:`TypeError` as Python raises for an unexpected
    keyword argument.

    Examples
    --------
    >>> from invpose.errors import UnknownOptionError
    >>> try:
    ...     invpose.pose(np.eye(3), wieghts=[1.0, 1.0, 1.0])  # misspelt
    ... except UnknownOptionError as exc:
    ...     print(isinstance(exc, TypeError), str(exc).split(';')[0])
    True unknown measuring option 'wieghts'
    """


class DegenerateError(RuntimeError):
    """Raised where a function must return a bare number but the answer is undetermined (e.g.
    :func:`invpose.invariants` of a symmetric object, ``camera_rotation(..., strict=True)``); the
    result-object functions report ``degenerate`` and ``reason`` instead.

    Examples
    --------
    >>> import trimesh
    >>> from invpose.errors import DegenerateError
    >>> try:  # a sphere: every odd moment vanishes, no normal form
    ...     invpose.invariants(trimesh.creation.icosphere(), 3)
    ... except DegenerateError as exc:
    ...     print(exc)
    the third-order dipole C vanishes (e.g. a centrally symmetric object: odd moments are zero)
    """


def one_line(text: object, *, limit: int | None = None, default: str = "") -> str:
    """``text`` as one line: every run of whitespace (newlines, tabs included) becomes one space.

    Parameters
    ----------
    text : object
        A message (anything with ``str``), e.g. an exception.
    limit : int, optional
        Keep at most this many characters (a table cell); the whole line by default.
    default : str
        What to return when nothing but whitespace is left (``""`` by default).

    Returns
    -------
    str
        The collapsed, stripped message.

    Examples
    --------
    >>> one_line("cannot read\\n  a.nii:\\tnot gzip")
    'cannot read a.nii: not gzip'
    >>> one_line("   ", default="error")
    'error'
    """
    line = " ".join(str(text).split())
    if limit is not None:
        line = line[:limit].rstrip()
    return line or default
