"""One row of the summary table that ``run_all.py`` puts at the top of ``docs/performance.md``.

A benchmark prints ``SUMMARY | work | ours | anchor | ratio | goal | status`` for each figure that an
issue sets a goal for (or that a peer is compared on); ``run_all.py`` collects these lines from every
benchmark it runs, in order, into one markdown table.
"""

from __future__ import annotations

PREFIX = "SUMMARY | "


def summary(work: str, ours: str, anchor: str, ratio: str, goal: str = "-", status: str = "-") -> None:
    """Print one summary row (the cells may not contain ``|``)."""
    cells = [work, ours, anchor, ratio, goal, status]
    print(PREFIX + " | ".join(c.replace("|", "/") for c in cells), flush=True)


def met(ok: bool) -> str:
    """The status cell of a goal."""
    return "met" if ok else "NOT met"
