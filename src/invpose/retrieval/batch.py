"""Batch mode: one table row per object file (pose, invariants, errors), resumable, local or on dask.

:func:`run_batch` measures every object file of a directory or glob (pose, complete invariants,
degenerate flag, error message) and writes one row per file to a CSV or Parquet table, with a progress
bar; a file that cannot be read gives a row with ``ok = False`` and its one-line error (the batch goes
on); files already in the table are skipped (resumable); the work runs in this process, in a local pool
(``"threads"``, ``"processes"``) or on a ``dask.distributed`` cluster given its address (the workers
read the files themselves: the paths must be valid on them).

:func:`invpose.retrieval.search.search` ranks the objects of such a table (the *index*) by invariant distance
to a query object. Columns and their meaning: ``docs/scale.md``.
"""

from __future__ import annotations

import csv
import glob
import json
import math
import os
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from .._files import atomic_write, check_output, csv_rows, existing_input
from ..errors import InputError, MissingExtraError, one_line

#: The public names; ``columns``, ``expand_inputs``, ``process_file`` and ``write_table`` are the table's
#: internals (used by :mod:`invpose.retrieval.search` and the tests), not part of the API.
__all__ = ["BatchOptions", "BatchSummary", "invariant_labels", "run_batch", "read_table"]

#: Columns every row has (then the pose columns with ``pose``, then inv_*, norm_*).
BASE_COLUMNS = ("file", "ok", "error", "degenerate", "reason", "density", "mode", "mass", "radius",
                "inv_order", "inv_group", "inv_scale", "seconds")
#: Pose columns: rotation row-major ``R_ij`` (``x_world = R x_normal + t``), translation = centroid.
POSE_COLUMNS = tuple(f"R_{i}{j}" for i in range(3) for j in range(3)) + (
    "t_x", "t_y", "t_z", "reflection", "conditioning", "method")
_BOOL = {"ok", "degenerate", "reflection", "inv_scale"}
_TEXT = {"file", "error", "reason", "density", "mode", "inv_group", "method"}
_INT = {"inv_order"}
_CELL_CHARS = 500  # an error message in a table cell is cut here


@dataclass(frozen=True)
class BatchOptions:
    """What each row measures.

    Attributes
    ----------
    invariants : int
        Order N of the complete invariants (3..12), 0 for none. They are the scale-invariant O(3)
        invariants (mirror images and scaled copies equal): the ones :func:`search` compares.
    pose : bool
        Add the pose columns (:func:`invpose.pose`, ``method="auto"``).
    mode : {"auto", "solid", "surface", "points"}
        Mesh density (applies to mesh files only; volumes and point sets ignore it).
    exact : bool
        Integrate voxels as cubes.

    Examples
    --------
    >>> from invpose.retrieval import BatchOptions
    >>> opts = BatchOptions(invariants=5, pose=True)
    >>> opts.invariants, opts.pose, opts.mode
    (5, True, 'auto')
    """

    invariants: int = 4
    pose: bool = False
    mode: str = "auto"
    exact: bool = False

    def __post_init__(self) -> None:
        if self.invariants != 0 and not 3 <= self.invariants <= 12:
            raise InputError(f"--invariants must be 0 (none) or an order from 3 to 12, got {self.invariants}")
        if not self.invariants and not self.pose:
            raise InputError("nothing to compute: give --invariants N (N >= 3) or --pose")
        if self.mode not in ("auto", "solid", "surface", "points"):
            raise InputError(f"unknown mode {self.mode!r}: use auto, solid, surface or points")


@cache
def invariant_labels(order: int) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Labels of the ``inv_i`` and ``norm_j`` columns for invariants of ``order``.

    Parameters
    ----------
    order : int
        Order N of the invariants (3..12).

    Returns
    -------
    (inv_labels, norm_labels) : tuple of str each
        ``inv_i`` is :func:`invpose.objects3d.invariant_labels` ``(order)[i]`` (e.g. ``"F_3,1^1 im"``);
        ``norm_j`` is ``|F_n,l|`` for ``(n, l)`` in :func:`invpose.objects3d.invariant_layout` ``(order)``.

    Examples
    --------
    >>> from invpose.retrieval.batch import invariant_labels
    >>> inv, norms = invariant_labels(3)
    >>> len(inv), inv[:2], norms
    (17, ('F_0,0^0 re', 'F_2,2^2 re'), ('|F_2,2|', '|F_2,0|', '|F_3,3|', '|F_3,1|'))
    """
    from ..objects3d.invariants import invariant_labels as labels_of
    from ..objects3d.invariants import invariant_layout

    return labels_of(order), tuple(f"|F_{n},{l}|" for n, l in invariant_layout(order))


def columns(options: BatchOptions) -> list[str]:
    """The table's columns, in order, for these options."""
    cols = list(BASE_COLUMNS) + (list(POSE_COLUMNS) if options.pose else [])
    if options.invariants:
        inv, norms = invariant_labels(options.invariants)
        cols += [f"inv_{i}" for i in range(len(inv))] + [f"norm_{j}" for j in range(len(norms))]
    return cols


def _empty_row(path: Any, options: BatchOptions, error: str = "") -> dict[str, Any]:
    row: dict[str, Any] = {c: math.nan for c in columns(options)}
    row.update(file=str(path), ok=False, error=error, degenerate=False, reason="", density="", mode=options.mode,
               inv_order=options.invariants, inv_group="O(3)" if options.invariants else "",
               inv_scale=bool(options.invariants))
    if options.pose:
        row.update(reflection=False, method="")
    return row


def _load_object(path: Path, mode: str) -> Any:
    """The file's object; in ``"surface"`` mode a file that holds only points (a PLY point cloud, a
    scanner's samples) is taken as it is: equal-weight points sampled from a surface are a Monte Carlo
    sample of its surface density (area-uniform sampling), so they are compared with surface meshes."""
    from dataclasses import replace

    from ..density import Mesh
    from ..io import load

    if mode != "surface":
        return load(path, mode=mode)
    obj = load(path, mode="auto")
    return replace(obj, mode="surface") if isinstance(obj, Mesh) and obj.mode != "surface" else obj


def process_file(path: str | os.PathLike[str], options: BatchOptions) -> dict[str, Any]:
    """Measure one object file; never raises (a failure is a row with ``ok = False`` and ``error``).

    Returns
    -------
    dict
        One row: every key of :func:`columns` ``(options)``; NaN / "" where a value does not apply.
    """
    from ..io import reader_for
    from ..objects3d.invariants import invariants_from_moments
    from ..objects3d._moments_of import object_moments
    from ..objects3d.pose import pose_from_moments

    t0 = time.perf_counter()
    row = _empty_row(path, options)
    try:
        p = Path(path)
        row_of = reader_for(p)  # the --mode applies to the files of mesh and surface formats only
        obj = _load_object(p, options.mode if row_of is not None and row_of.kind in ("mesh", "surface") else "auto")
        row["density"] = getattr(obj, "mode", None) or type(obj).__name__.lower()
        moms = object_moments(obj, order=max(options.invariants, 3), exact=options.exact)
        row.update(mass=moms.mass, radius=moms.radius)
        reasons = []
        if options.pose:
            ps = pose_from_moments(moms)
            row.update({f"R_{i}{j}": ps.rotation[i, j] for i in range(3) for j in range(3)})
            row.update(t_x=ps.translation[0], t_y=ps.translation[1], t_z=ps.translation[2],
                       reflection=bool(ps.reflection), conditioning=ps.conditioning, method=ps.method)
            if ps.degenerate:
                reasons.append(_reason("pose", ps.reason))
        if options.invariants:
            inv = invariants_from_moments(moms, options.invariants, reflection_invariant=True, scale_invariant=True)
            row.update({f"inv_{i}": float(v) for i, v in enumerate(inv.values)})
            row.update({f"norm_{j}": float(v) for j, v in enumerate(inv.norms)})
            if inv.degenerate:
                reasons.append(_reason("invariants", inv.reason))
        row.update(ok=True, degenerate=bool(reasons), reason="; ".join(reasons))
    except MemoryError:
        row["error"] = "out of memory"
    except Exception as exc:  # InputError from the loaders; anything else is still one row, not a stop
        msg = one_line(exc, limit=_CELL_CHARS, default="error")
        row["error"] = msg if isinstance(exc, InputError) else f"{type(exc).__name__}: {msg}"
    row["seconds"] = time.perf_counter() - t0
    return {k: v.item() if isinstance(v, np.generic) else v for k, v in row.items()}  # plain Python types


#: The closed form's parity hint names a Python keyword only; the table is read by CLI users too.
_PARITY_HINT = ("(a proper rotation fixes eps = +1: without --allow-reflection / allow_reflection=True, or for "
                "invariants without --reflection-invariant / reflection_invariant=True)")
_PARITY_FIX = {
    "pose": "(a proper rotation fixes eps = +1: invpose align without --allow-reflection, invpose.pose "
            "without allow_reflection=True)",
    "invariants": "(SO(3) invariants fix eps = +1: invpose invariants without --reflection-invariant, "
                  "invpose.invariants with reflection_invariant=False)",
}


def _reason(part: str, reason: str) -> str:
    """``"<part>: <reason>"`` for the ``reason`` cell, the parity hint naming the CLI flag and the keyword."""
    return f"{part}: {reason.replace(_PARITY_HINT, _PARITY_FIX[part])}"


# ----------------------------------------------------------------------------------------- inputs


def expand_inputs(specs: str | Iterable[str], exclude: Iterable[str | os.PathLike[str]] = ()) -> list[Path]:
    """Object files named by directories (their object files, not recursive) and globs (every match;
    ``**`` recurses), resolved, sorted, without duplicates and without ``exclude``. A directory of DICOM
    files is one object (:func:`invpose.io.is_object_path`)."""
    from ..io import is_object_path

    specs = [specs] if isinstance(specs, (str, os.PathLike)) else list(specs)
    skip = {Path(e).resolve() for e in exclude}
    found: dict[Path, None] = {}
    for spec in specs:
        spec = os.fspath(spec)
        if os.path.isdir(spec):  # its object files and DICOM-series subdirectories; itself if it holds DICOM files
            hits = [spec] if is_object_path(spec) else []  # a DICOM series
            hits += [str(q) for q in Path(spec).iterdir() if is_object_path(q)]
        elif any(ch in spec for ch in "*?["):
            hits = [h for h in glob.glob(spec, recursive=True) if os.path.isfile(h) or is_object_path(h)]
        else:
            hits = [spec]  # a single file (a missing one becomes a row with its error)
        for h in hits:
            r = Path(h).resolve()
            if r not in skip and not r.name.endswith(".partial"):
                found[r] = None
    return sorted(found)


# ------------------------------------------------------------------------------------------ tables


def _parse(col: str, text: str) -> Any:
    if col in _TEXT:
        return text
    if col in _BOOL:
        return text.strip().lower() in ("true", "1")
    if text == "":
        return math.nan if col not in _INT else 0
    return int(float(text)) if col in _INT else float(text)


def read_table(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """Rows of a batch table (``.csv`` or ``.parquet``), typed as :func:`process_file` makes them.

    A CSV whose last line was cut off (an interrupted batch) is read without that line.

    Parameters
    ----------
    path : str or path-like
        A table written by ``invpose batch`` (or :func:`run_batch`).

    Returns
    -------
    list of dict
        One dict per row, column name -> value (bool, int, float or str; NaN where empty).

    Raises
    ------
    InputError
        A missing or unreadable file, no ``file`` column, a value that does not parse.

    Examples
    --------
    >>> import os, shutil, tempfile
    >>> from invpose.retrieval.batch import read_table, write_table
    >>> tmp = tempfile.mkdtemp()
    >>> path = os.path.join(tmp, "t.csv")
    >>> write_table([{"file": "a.stl", "ok": True, "mass": 2.5}], path, ["file", "ok", "mass"])
    >>> read_table(path)
    [{'file': 'a.stl', 'ok': True, 'mass': 2.5}]
    >>> shutil.rmtree(tmp)
    """
    p = Path(path)
    if not p.exists():
        raise InputError(f"{p}: no such file")
    existing_input(p, "file")  # a regular file (not a FIFO or device), not empty
    if p.suffix.lower() == ".parquet":
        _, pq = _pyarrow()
        try:
            rows = pq.read_table(p).to_pylist()
        except Exception as exc:
            raise InputError(f"{p}: cannot read as Parquet ({one_line(exc, limit=200)})") from None
        return [{k: (math.nan if v is None and k not in _TEXT else v) for k, v in r.items()} for r in rows]
    table = csv_rows(p)  # csv on the file object: quoted newlines stay in their field
    with open(p, "rb") as f:
        f.seek(-1, os.SEEK_END)
        if f.read(1) not in (b"\n", b"\r"):
            table = table[:-1]  # the last line was cut off (an interrupted batch)
    if not table or "file" not in table[0]:
        raise InputError(f"{p}: not a batch table (no 'file' column)")
    names = table[0]
    return [_parse_row(p, n, dict(zip(names, r))) for n, r in enumerate(table[1:], start=2) if len(r) == len(names)]


def _parse_row(p: Path, n: int, row: dict[str, str]) -> dict[str, Any]:
    try:
        return {k: _parse(k, v) for k, v in row.items()}
    except (ValueError, OverflowError):
        bad = next(k for k, v in row.items() if not _parses(k, v))
        raise InputError(f"{p}: row {n}, column {bad!r}: not a valid value {row[bad][:40]!r}") from None


def _parses(col: str, text: str) -> bool:
    try:
        _parse(col, text)
    except (ValueError, OverflowError):
        return False
    return True


def _pyarrow() -> tuple[Any, Any]:
    """``(pyarrow, pyarrow.parquet)``, or one clear error naming the extra that brings them."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise MissingExtraError("Parquet tables need pyarrow: pip install 'invpose[scale]' (or write .csv)") from None
    return pa, pq


def _arrow_schema(cols: list[str]) -> Any:
    pa, _ = _pyarrow()

    def kind(c: str) -> Any:
        return pa.string() if c in _TEXT else pa.bool_() if c in _BOOL else pa.int64() if c in _INT else pa.float64()

    return pa.schema([(c, kind(c)) for c in cols])


def write_table(rows: list[dict[str, Any]], path: str | os.PathLike[str], cols: list[str],
                metadata: dict[str, Any] | None = None) -> None:
    """Write ``rows`` as CSV or Parquet (by suffix), atomically (a temporary file, then a rename)."""
    p = Path(path)

    def write(tmp: str) -> None:
        if p.suffix.lower() == ".parquet":
            pa, pq = _pyarrow()
            schema = _arrow_schema(cols).with_metadata({"invpose": json.dumps(metadata or {})})
            pq.write_table(pa.Table.from_pylist([{c: r.get(c) for c in cols} for r in rows], schema=schema), tmp)
        else:
            with open(tmp, "w", newline="", encoding="utf-8") as f:
                w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
                w.writeheader()
                w.writerows(_csv_row(r) for r in rows)

    atomic_write(p, write)  # a unique temporary file beside p, then os.replace


def _csv_row(row: dict[str, Any]) -> dict[str, Any]:
    return {k: ("" if isinstance(v, float) and math.isnan(v) else repr(float(v)) if isinstance(v, float) else v)
            for k, v in row.items()}


# ------------------------------------------------------------------------------------------ runner


@dataclass(frozen=True)
class BatchSummary:
    """What :func:`run_batch` did: ``total`` inputs, ``processed`` now, ``skipped`` (already in the
    table), ``failed`` and ``degenerate`` among the processed, the first errors ``(file, error)``.

    Attributes
    ----------
    out : str
        The table written.
    total, processed, skipped, failed, degenerate : int
        Counts of input files.
    seconds : float
        Wall time of the run.
    errors : tuple of (str, str)
        ``(file, error)`` of the first 20 failed files.

    Examples
    --------
    See :func:`run_batch`.

    >>> from invpose.retrieval import BatchSummary
    >>> BatchSummary("t.csv", 3, 2, 1, 0, 0, 0.5, ()).skipped
    1
    """

    out: str
    total: int
    processed: int
    skipped: int
    failed: int
    degenerate: int
    seconds: float
    errors: tuple[tuple[str, str], ...]


def _submit_all(paths: list[Path], options: BatchOptions, scheduler: Any,
                workers: int | None) -> Iterator[dict[str, Any]]:
    """Rows as they complete: in this process, a local pool, or a dask.distributed cluster."""
    if scheduler in (None, "", "sync", "inprocess"):
        for p in paths:
            yield process_file(p, options)
        return
    if scheduler in ("threads", "processes"):
        from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor, as_completed

        pool_cls = ThreadPoolExecutor if scheduler == "threads" else ProcessPoolExecutor
        with pool_cls(max_workers=workers) as pool:
            futs = {pool.submit(process_file, p, options): p for p in paths}
            for fut in as_completed(futs):
                yield _result_or_error(fut.result, futs[fut], options)
        return
    client, own = _client(scheduler)
    try:
        from distributed import as_completed as dist_completed

        futs = client.map(process_file, [str(p) for p in paths], options=options, pure=False)
        by_key = {f.key: p for f, p in zip(futs, paths)}
        for fut in dist_completed(futs):
            yield _result_or_error(fut.result, by_key[fut.key], options)
            fut.release()
    finally:
        if own:
            client.close()


def _client(scheduler: Any) -> tuple[Any, bool]:
    if hasattr(scheduler, "submit") and hasattr(scheduler, "map"):
        return scheduler, False
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--scheduler ADDRESS needs dask.distributed (pip install 'invpose[scale]')") from None
    try:
        return Client(str(scheduler), timeout="10s"), True
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"cannot reach the dask scheduler at {scheduler}: {one_line(exc)}") from None


def _result_or_error(get: Callable[[], dict[str, Any]], path: Path, options: BatchOptions) -> dict[str, Any]:
    try:
        return get()
    except Exception as exc:  # a worker died or the task was lost: still one row
        return _empty_row(path, options, f"worker failed: {type(exc).__name__}: {one_line(exc, limit=_CELL_CHARS)}")


def _check_existing(out: Path, cols: list[str]) -> list[dict[str, Any]]:
    if not out.exists() or out.stat().st_size == 0:
        return []
    rows = read_table(out)
    have = list(rows[0].keys()) if rows else _header(out)
    if have and have != cols:
        raise InputError(f"{out} was written with other options (its columns differ: another --invariants "
                         f"or --pose?); give a new --out or the same options")
    return rows


def _header(out: Path) -> list[str]:
    if out.suffix.lower() == ".parquet":
        _, pq = _pyarrow()
        return list(pq.read_schema(out).names)
    return next(iter(csv_rows(out)), [])


def run_batch(
    inputs: str | Iterable[str],
    out: str | os.PathLike[str],
    options: BatchOptions = BatchOptions(),
    *,
    scheduler: Any = None,
    workers: int | None = None,
    progress: bool = True,
    retry_failed: bool = False,
    flush_every: int = 20,
) -> BatchSummary:
    """Measure every object file of ``inputs`` and write one row per file to ``out``.

    Parameters
    ----------
    inputs : str or iterable of str
        Directories (their object files), globs, or files (:func:`expand_inputs`).
    out : path
        ``.csv`` or ``.parquet``; rows already there are kept and their files skipped (resume). The
        table is rewritten atomically every ``flush_every`` new rows and at the end.
    options : BatchOptions
    scheduler : None, "threads", "processes", a dask.distributed address (``"tcp://host:port"``) or Client
        None: one file after another in this process.
    workers : int, optional
        Pool size for ``"threads"`` / ``"processes"``.
    progress : bool
        A progress bar on stderr (rich).
    retry_failed : bool
        Measure again the files whose rows have ``ok = False``.
    flush_every : int
        Rewrite the table after this many new rows.

    Returns
    -------
    BatchSummary
        The counts, the time and the first errors.

    Raises
    ------
    InputError
        Bad output suffix, an existing table with other columns, no input files, an unreachable scheduler.

    Examples
    --------
    >>> import os, shutil, tempfile
    >>> from invpose.datasets import sample_points
    >>> from invpose.retrieval import BatchOptions, run_batch
    >>> tmp = tempfile.mkdtemp()
    >>> np.savetxt(os.path.join(tmp, "cloud.xyz"), sample_points(n=300)[0])
    >>> with open(os.path.join(tmp, "broken.xyz"), "w") as f:
    ...     _ = f.write("not numbers\\n")
    >>> out = os.path.join(tmp, "table.csv")
    >>> s = run_batch(tmp, out, BatchOptions(invariants=3), progress=False)
    >>> s.total, s.processed, s.failed  # the broken file is a row with its error
    (2, 2, 1)
    >>> run_batch(tmp, out, BatchOptions(invariants=3), progress=False).skipped  # resumed: nothing new
    2
    >>> shutil.rmtree(tmp)
    """
    out = Path(out)
    if out.suffix.lower() not in (".csv", ".parquet"):
        raise InputError(f"--out must end in .csv or .parquet, got {out.name}")
    if out.suffix.lower() == ".parquet":
        _pyarrow()  # before any file is measured, not at the end
    check_output(out)  # not a FIFO, device or directory
    cols = columns(options)
    paths = expand_inputs(inputs, exclude=[out])
    if not paths:
        raise InputError(f"no object files match {inputs if isinstance(inputs, str) else ' '.join(map(str, inputs))}")
    rows = _check_existing(out, cols)
    if retry_failed:
        rows = [r for r in rows if r.get("ok")]
    done = {r["file"] for r in rows}
    todo = [p for p in paths if str(p) not in done]
    meta = {"version": 1, "options": options.__dict__, "columns_doc": "docs/scale.md"}
    if options.invariants:
        inv_labels, norm_labels = invariant_labels(options.invariants)
        meta.update(inv_labels=list(inv_labels), norm_labels=list(norm_labels))
    t0 = time.perf_counter()
    new: list[dict[str, Any]] = []
    with _progress_bar(progress, len(todo)) as advance:
        for row in _submit_all(todo, options, scheduler, workers):
            new.append(row)
            advance(row)
            if len(new) % flush_every == 0:
                write_table(rows + new, out, cols, meta)
        if new or not out.exists():  # inside the bar: a failed write wipes it, the error is all of stderr
            write_table(rows + new, out, cols, meta)
    failed = [(r["file"], r["error"]) for r in new if not r["ok"]]
    return BatchSummary(str(out), len(paths), len(new), len(paths) - len(todo), len(failed),
                        sum(bool(r["degenerate"]) for r in new), time.perf_counter() - t0, tuple(failed[:20]))


class _progress_bar:
    """``with _progress_bar(show, total) as advance: advance(row)`` (a rich bar on stderr, or nothing)."""

    def __init__(self, show: bool, total: int) -> None:
        self.show, self.total, self.bar = show and total > 0, total, None

    def __enter__(self) -> Callable[[dict[str, Any]], None]:
        if not self.show:
            return lambda row: None
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        self.bar = Progress(TextColumn("batch"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                            TextColumn("{task.fields[last]}"), console=Console(stderr=True))
        self.bar.start()
        task = self.bar.add_task("batch", total=self.total, last="")

        def advance(row: dict[str, Any]) -> None:
            mark = ("degenerate" if row["degenerate"] else "ok") if row["ok"] else "FAILED"
            self.bar.update(task, advance=1, last=f"{Path(row['file']).name}: {mark}")

        return advance

    def __exit__(self, *exc: Any) -> None:
        if self.bar is not None:
            if exc[0] is not None:  # an error follows: the bar is wiped (a terminal) or never printed (a file),
                self.bar.live.transient = True  # so that the one-line error is all of stderr
                self.bar.console.quiet = not self.bar.console.is_terminal
            self.bar.stop()
