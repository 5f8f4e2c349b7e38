"""CLI for many objects: ``batch`` (one table row per file) and ``search`` (nearest by invariants)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..errors import InputError
from ._common import CommandResult, add_command, bounded_int, degenerate_exit, jsonable


def register(sub: Any) -> None:
    """Add this module's subcommands to the ``invpose`` parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers of :func:`invpose.cli.build_parser`.

    Returns
    -------
    None

    Examples
    --------
    >>> from invpose.cli import build_parser
    >>> "batch" in build_parser().format_help()
    True
    """
    p = add_command(sub, "batch", _batch, "measure every object file of a directory or glob into a CSV/Parquet table",
                    reads_volumes=True)
    p.add_argument("inputs", nargs="+", metavar="INPUT_DIR_OR_GLOB", help="directories, globs (quote them) or files")
    p.add_argument("--out", required=True, metavar="RESULTS.csv|.parquet",
                   help="the table; rows already in it are skipped (resume)")
    p.add_argument("--invariants", type=bounded_int(3, 12, also=(0,)), default=4, metavar="N",
                   help="order of the scale-invariant O(3) invariants (0: none)")
    p.add_argument("--pose", action="store_true", help="add the pose columns (rotation R_ij, translation, ...)")
    p.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="dask.distributed scheduler address (tcp://host:port), or 'threads' / 'processes' "
                        "for a local pool; default: one file after another in this process")
    p.add_argument("--workers", type=bounded_int(1), default=None, metavar="N",
                   help="pool size for --scheduler threads/processes (default: Python's, the number of CPUs for "
                        "processes, CPUs + 4 up to 32 for threads)")
    p.add_argument("--mode", choices=("auto", "solid", "surface", "points"), default="auto",
                   help="mesh density (mesh files only): solid, surface, points; auto: solid for a watertight "
                        "mesh, else surface")
    p.add_argument("--exact", action="store_true",
                   help="integrate voxels as cubes (default: each voxel a point sample at its centre)")
    p.add_argument("--retry-failed", action="store_true",
                   help="measure again the files whose rows failed (default: keep them)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr (default: one)")
    p.add_argument("--plot", metavar="OUT.png", default=None,
                   help="also draw the invariant-distance matrix (default: no figure)")
    _list_formats(p)

    p = add_command(sub, "search", _search, "nearest objects of a batch table by invariant distance",
                    reads_volumes=True)
    p.add_argument("query", metavar="QUERY_FILE", help="the object to look up (any format 'invpose batch' reads)")
    p.add_argument("--index", required=True, metavar="RESULTS.csv|.parquet", help="a table made by 'invpose batch'")
    p.add_argument("-k", type=bounded_int(1), default=5, metavar="K", help="how many results")
    p.add_argument("--mode", choices=("auto", "solid", "surface", "points"), default=None,
                   help="mesh density of the query (default: the index's; a point-set file is its points)")
    p.add_argument("--metric", choices=("robust", "euclidean", "norms"), default="robust",
                   help="robust: noise-weighted invariants (default); euclidean: plain distance of the "
                        "complete invariants (the old default); norms: plain distance of the classical norms")
    p.add_argument("--terms", choices=("norms", "complete", "both"), default="norms",
                   help="robust metric: classical norms |F_nl| (default), complete invariants, or both")
    p.add_argument("--orders", default=None, metavar="N,N,..",
                   help="robust metric: the moment orders compared (default: all of the index's)")
    _list_formats(p)


def _list_formats(p: argparse.ArgumentParser) -> None:
    """End ``p``'s help with the object formats of :data:`invpose.io.READERS`, one per line; the table is
    imported when the help is shown, not when the CLI starts."""
    plain = p.format_help

    def format_help() -> str:
        from ..io import supported_formats

        return f"{plain()}\nobject files (invpose.io.READERS):\n{supported_formats()}\n"

    p.format_help = format_help  # type: ignore[method-assign]


def _batch(args: argparse.Namespace) -> CommandResult:
    from ..retrieval.batch import BatchOptions, run_batch

    out = Path(args.out)
    if args.plot and Path(args.plot).resolve() == out.resolve():
        raise InputError("--plot and --out must be different files")
    opts = BatchOptions(invariants=args.invariants, pose=args.pose, mode=args.mode, exact=args.exact)
    s = run_batch(args.inputs, out, opts, scheduler=args.scheduler, workers=args.workers,
                  progress=not args.no_progress, retry_failed=args.retry_failed)
    payload: dict[str, Any] = {
        "out": s.out, "total": s.total, "processed": s.processed, "skipped": s.skipped, "failed": s.failed,
        "degenerate": s.degenerate, "seconds": s.seconds,
        "errors": [{"file": f, "error": e} for f, e in s.errors], "warnings": [],
    }
    if s.failed:  # the table was written (exit 0): the failures are rows, counted here and on stderr
        payload["warnings"].append(f"{s.failed} of {s.processed} files failed (rows with ok = False in {s.out})")
    lines = [f"{s.processed} measured, {s.skipped} already in {s.out}, {s.failed} failed, "
             f"{s.degenerate} degenerate ({s.seconds:.1f} s)"]
    lines += [f"  {Path(f).name}: {e}" for f, e in s.errors]
    if args.plot:
        from ..plot import plot_distance_matrix

        try:
            payload["plot"] = str(plot_distance_matrix(out, args.plot))
            lines.append(f"distance matrix: {payload['plot']}")
        except InputError as exc:  # e.g. no invariants in the table: the batch itself still succeeded
            payload["warnings"].append(f"no plot: {exc}")
    return CommandResult(jsonable(payload), "\n".join(lines))


def _orders(text: str | None) -> tuple[int, ...] | None:
    if text is None:
        return None
    try:
        return tuple(int(t) for t in text.split(",") if t.strip())
    except ValueError:
        raise InputError(f"--orders must be comma-separated integers, got {text!r}") from None


def _search(args: argparse.Namespace) -> CommandResult:
    from ..retrieval.search import Metric, search

    res = search(args.query, args.index, k=args.k, mode=args.mode,
                 metric=Metric(args.metric, args.terms, _orders(args.orders)))
    payload = {
        "query": res.query, "results": [{"file": h.file, "distance": h.distance} for h in res.hits],
        "order": res.order, "group": "O(3)", "scale_invariant": True,
        "metric": args.metric, "terms": args.terms if args.metric == "robust" else None,
        "degenerate": res.degenerate, "reason": res.reason,
    }
    lines = [f"nearest to {res.query} (scale-invariant O(3) invariants, order {res.order}):"]
    if res.degenerate:
        lines.insert(0, f"DEGENERATE query ({res.reason}): compared by the classical norms |F_nl| only")
    lines += [f"{i + 1:3d}. {h.distance:12.6g}  {h.file}" for i, h in enumerate(res.hits)]
    return CommandResult(jsonable(payload), "\n".join(lines), degenerate_exit(res.degenerate))
