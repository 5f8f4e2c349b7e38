"""Ground-floor figure helpers shared by :mod:`invpose.plot` and :mod:`invpose.eye.plot` (private).

matplotlib is the optional ``[plot]`` extra: it is imported here, lazily, and drawn on an Agg canvas
without pyplot (no global state, no display needed).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ._files import atomic_write
from .errors import InputError


def new_figure(width: float, height: float, *, three_d: bool = False, layout: str | None = "constrained") -> Any:
    """A matplotlib Figure of ``width`` x ``height`` inches on an Agg canvas."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        if three_d:
            import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3-D projection)
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise InputError("drawing needs matplotlib: pip install 'invpose[plot]'") from exc
    fig = Figure(figsize=(width, height), dpi=100, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Any, out: str | os.PathLike[str]) -> Path:
    """Write ``fig`` to ``out`` (must end in .png; parent folders are made), atomically."""
    out = Path(out)
    if out.suffix.lower() != ".png":
        raise InputError(f"figures are written as PNG, got {out.name!r}")
    out.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(out, lambda tmp: fig.savefig(tmp, format="png"))  # an existing figure is replaced whole
