"""The file boundary (private): every input path, text read, CSV table, size limit and written file.

One place per class of hostile or careless input:

* :func:`existing_input` -- a path is a regular file (or a directory where one is expected), never a
  FIFO, device or socket (which would hang or read forever), and not larger than ``max_bytes``.
* :func:`read_text` / :func:`csv_rows` / :func:`csv_stream` -- bounded UTF-8 text (a BOM is accepted, everywhere); CSV
  through the :mod:`csv` module on the file object (``newline=""``: quoted newlines stay in their field).
* :func:`check_voxels` / :func:`check_pixels` / :func:`check_declared_bytes` -- what a header declares,
  checked before anything is allocated: against the file size for uncompressed data, against
  :data:`MAX_VOXELS` / :data:`MAX_PIXELS` otherwise (``--max-voxels`` / :func:`limits` override).
* :func:`atomic_write` -- every file we write goes to a temporary file in the same folder, then
  ``os.replace``: an existing output is replaced whole or not at all; a FIFO, device or directory is
  refused as an output; a temporary file that a killed run left is removed by the next write
  (:func:`remove_stale_temps`).
* :func:`finite_number` -- numbers given on the command line: finite, positive, within a range.

Limits are documented in ``docs/io.md``.
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
import re
import socket
import stat
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from .errors import InputError

#: Largest text input (CSV tables, point lists, JSON, listings), in bytes.
MAX_TEXT_BYTES = 256 << 20
#: Largest number of voxels read from a compressed or header-described volume (512^3); ``--max-voxels``.
MAX_VOXELS = 1 << 27
#: Largest number of pixels of a 2-D image (64 Mpx: ~512 MB as float64 gray).
MAX_PIXELS = 1 << 26
_limits = {"max_voxels": MAX_VOXELS, "max_pixels": MAX_PIXELS}


@contextlib.contextmanager
def limits(*, max_voxels: int | None = None, max_pixels: int | None = None) -> Iterator[None]:
    """Within the block, use other voxel / pixel limits (``None``: keep the current one)."""
    old = dict(_limits)
    if max_voxels is not None:
        _limits["max_voxels"] = int(max_voxels)
    if max_pixels is not None:
        _limits["max_pixels"] = int(max_pixels)
    try:
        yield
    finally:
        _limits.update(old)


def _kind_of(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def existing_input(path: str | os.PathLike[str], kind: str = "file", max_bytes: int | None = None) -> Path:
    """``path`` as a readable input, else :class:`InputError` (one line, naming the path).

    Parameters
    ----------
    path : path-like
    kind : {"file", "dir", "file_or_dir"}
        What is expected. A file must be regular (not a FIFO, device or socket) and not empty.
    max_bytes : int, optional
        Largest size of a file (text inputs: :data:`MAX_TEXT_BYTES`).
    """
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise InputError(f"{p}: no such file") from None
    except OSError as exc:
        raise InputError(f"{p}: cannot read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(st.st_mode):
        if kind == "file":
            raise InputError(f"{p}: a directory, not a regular file")
        if not os.access(p, os.R_OK | os.X_OK):
            raise InputError(f"{p}: permission denied")
        return p
    if kind == "dir":
        raise InputError(f"{p}: not a directory")
    if not stat.S_ISREG(st.st_mode):
        extra = " or a directory of DICOM files" if kind == "file_or_dir" else ""
        raise InputError(f"{p}: {_kind_of(st.st_mode)}; expected a regular file{extra}")
    if not os.access(p, os.R_OK):
        raise InputError(f"{p}: permission denied")
    if st.st_size == 0:
        raise InputError(f"{p}: the file is empty (0 bytes)")
    if max_bytes is not None and st.st_size > max_bytes:
        raise InputError(f"{p}: {st.st_size} bytes is larger than the {max_bytes >> 20} MiB limit for this input")
    return p


def read_text(path: str | os.PathLike[str], max_bytes: int = MAX_TEXT_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``max_bytes`` (a leading BOM is dropped)."""
    p = existing_input(path, "file", max_bytes)
    with open(p, "rb") as f:
        data = f.read(max_bytes + 1)
    if len(data) > max_bytes:  # the file grew since the check
        raise InputError(f"{p}: larger than the {max_bytes >> 20} MiB limit for this input")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"{p}: not UTF-8 text (byte {exc.start})") from None


def csv_rows(path: str | os.PathLike[str], max_bytes: int = MAX_TEXT_BYTES) -> list[list[str]]:
    """Rows of a CSV file read by :mod:`csv` on the file object (``newline=""``, UTF-8, BOM accepted).

    A field may hold a quoted newline, U+2028 or U+0085; they stay inside the field.
    """
    p = existing_input(path, "file", max_bytes)
    try:
        with open(p, newline="", encoding="utf-8-sig") as fh:
            return list(csv.reader(fh))
    except UnicodeDecodeError as exc:
        raise InputError(f"{p}: not UTF-8 text (byte {exc.start})") from None
    except csv.Error as exc:
        raise InputError(f"{p}: not a valid CSV file ({exc})") from None


def csv_stream(path: str | os.PathLike[str], max_bytes: int = MAX_TEXT_BYTES) -> Iterator[list[str]]:
    """The rows of a CSV file one at a time (as :func:`csv_rows`, without holding them all: a long table
    costs one row of Python strings, not the whole file many times over)."""
    p = existing_input(path, "file", max_bytes)
    try:
        with open(p, newline="", encoding="utf-8-sig") as fh:
            yield from csv.reader(fh)
    except UnicodeDecodeError as exc:
        raise InputError(f"{p}: not UTF-8 text (byte {exc.start})") from None
    except csv.Error as exc:
        raise InputError(f"{p}: not a valid CSV file ({exc})") from None


def check_voxels(shape: Any, what: str = "the volume") -> int:
    """The number of voxels (or elements) of ``shape``, refused above the current voxel limit."""
    n = math.prod(int(s) for s in shape)
    if any(int(s) < 0 for s in shape):
        raise InputError(f"{what} declares a negative size {tuple(shape)}")
    if n > _limits["max_voxels"]:
        raise InputError(f"{what} declares {tuple(int(s) for s in shape)} = {n} voxels, more than the limit "
                         f"{_limits['max_voxels']} (--max-voxels N, or invpose._files.limits(max_voxels=N) in Python, "
                         "to allow more)")
    return n


def check_pixels(width: int, height: int, what: str = "the image") -> None:
    """Refuse an image of more than :data:`MAX_PIXELS` pixels before decoding it."""
    if int(width) * int(height) > _limits["max_pixels"]:
        raise InputError(f"{what} has {width} x {height} pixels, more than the limit {_limits['max_pixels']}")


def check_declared_bytes(declared: int, offset: int, path: Path) -> None:
    """Uncompressed data: the header's promise ``offset + declared`` bytes must fit in the file."""
    size = path.stat().st_size
    if offset + declared > size:
        raise InputError(f"the header declares {declared} bytes of data, the file holds {max(size - offset, 0)} "
                         "(truncated or damaged)")


def check_output(out: Path) -> None:
    """An output path we may write: absent or a regular file, in an existing folder."""
    try:
        st = out.stat()
    except FileNotFoundError:
        st = None
    if st is not None and not stat.S_ISREG(st.st_mode):
        what = "a directory" if stat.S_ISDIR(st.st_mode) else _kind_of(st.st_mode)
        raise InputError(f"cannot write {out}: it is {what}, not a regular file")
    if not out.parent.is_dir():
        raise InputError(f"cannot write {out}: the folder {out.parent} does not exist")


#: When this process started (at the latest): a temporary file of this pid older than this is a dead one's.
_STARTED = time.time()


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9]", "-", socket.gethostname())[:40] or "host"


def _temp_prefix(out: Path) -> str:
    """``.<name>.tmp-<host>-<pid>-``: the temporary files of :func:`atomic_write` say whose they are."""
    return f".{out.name}.tmp-{_host()}-{os.getpid()}-"


def remove_stale_temps(out: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporary files that :func:`atomic_write` left beside ``out`` in a run killed before
    its rename (kill -9, power loss): those of this host whose process is gone, and this pid's from
    before this process started (a reused pid). Files of a running process (another writer of the
    same output, on this host or another) are kept. Returns the paths removed.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = pathlib.Path(tmp) / "t.csv"
    ...     _ = (pathlib.Path(tmp) / ".t.csv.tmp-otherhost-1-abc.csv").write_text("kept: another host's")
    ...     [p.name for p in remove_stale_temps(out)], len(list(pathlib.Path(tmp).iterdir()))
    ([], 1)
    """
    out = Path(out)
    pattern = re.compile(rf"\.{re.escape(out.name)}\.tmp-{re.escape(_host())}-(\d+)-[A-Za-z0-9_]+[^/]*")
    removed = []
    try:
        names = [q for q in out.parent.iterdir() if pattern.fullmatch(q.name)]
    except OSError:
        return removed
    for q in names:
        pid = int(pattern.fullmatch(q.name).group(1))
        with contextlib.suppress(OSError):
            st = q.lstat()
            if not stat.S_ISREG(st.st_mode):
                continue
            if (pid == os.getpid() and st.st_mtime < _STARTED - 1) or (pid != os.getpid() and not _alive(pid)):
                q.unlink()
                removed.append(q)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # another user's process (or a pid we cannot ask about): not ours to judge
    return True


def atomic_write(path: str | os.PathLike[str], write: Callable[[str], Any], *, suffix: str | None = None) -> Path:
    """Call ``write(tmp)`` on a new temporary file in ``path``'s folder, then move it onto ``path``.

    The temporary name is unique (never a file of the user's); an existing ``path`` is replaced whole
    (``os.replace``) or, when ``write`` fails or the process is killed, left as it was. ``suffix``: the
    temporary file's suffix (default ``path``'s, for writers that pick the format by name). The name,
    ``.<name>.tmp-<host>-<pid>-XXXX<suffix>``, lets a later write of the same output remove what a
    killed run left (:func:`remove_stale_temps`).
    """
    out = Path(path)
    check_output(out)
    remove_stale_temps(out)
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=_temp_prefix(out),
                               suffix=out.suffix if suffix is None else suffix)
    os.close(fd)
    try:
        write(tmp)
        if out.exists():  # keep the user's permissions on a replaced file
            with contextlib.suppress(OSError):
                os.chmod(tmp, stat.S_IMODE(out.stat().st_mode))
        else:
            with contextlib.suppress(OSError):
                umask = os.umask(0)
                os.umask(umask)
                os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, out)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return out


def finite_number(value: Any, name: str, *, positive: bool = False, low: float | None = None,
                  high: float | None = None) -> float:
    """``value`` as a finite float (``positive``: > 0; within ``[low, high]``), else InputError naming ``name``."""
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise InputError(f"{name} must be finite, got {value!r}")
    if positive and not x > 0:
        raise InputError(f"{name} must be positive, got {value!r}")
    if low is not None and x < low:
        raise InputError(f"{name} must be at least {low:g}, got {value!r}")
    if high is not None and x > high:
        raise InputError(f"{name} must be at most {high:g}, got {value!r}")
    return x


def number_type(name: str, **rules: Any) -> Callable[[str], float]:
    """An argparse ``type=`` for :func:`finite_number` (a bad value is a one-line usage error, exit 2)."""
    import argparse

    def parse(text: str) -> float:
        try:
            return finite_number(text, "the value", **rules)
        except InputError as exc:  # argparse prefixes "argument NAME: ": say the flag once
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = "number"
    return parse
