"""``import invpose`` stays light, and a missing optional dependency is one clear error naming its extra.

The first tests run a fresh interpreter and list the heavy libraries it imported (not a timing: a list
that must be empty; ``benchmarks/bench_import.py`` has the times). The others hide a module the way a
missing install does (``sys.modules[name] = None`` makes ``import name`` fail) and check the message.
"""

from __future__ import annotations

import importlib
import json
import subprocess
import sys

import pytest

import invpose
from invpose import cli
from invpose.errors import InputError, MissingExtraError

#: Libraries (or scipy subpackages) that take tens to hundreds of ms to import, or are optional extras.
HEAVY = (
    "scipy.spatial", "scipy.optimize", "scipy.ndimage", "scipy.sparse", "scipy.stats",
    "trimesh", "nibabel", "kingdon", "sympy", "IPython", "anywidget", "rich", "SimpleITK", "pydicom",
    "matplotlib", "dask", "distributed", "pyarrow", "cv2", "numba", "skimage",
)

_PROBE = """
import json
import sys
{code}
heavy = {heavy!r}
print(json.dumps(sorted(m for m in sys.modules if any(m == h or m.startswith(h + ".") for h in heavy))))
"""


def _heavy_after(code: str) -> list[str]:
    """The heavy modules a fresh interpreter holds after running ``code``."""
    out = subprocess.run([sys.executable, "-c", _PROBE.format(code=code, heavy=HEAVY)],
                         capture_output=True, text=True, timeout=120, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_import_invpose_imports_nothing_heavy():
    assert _heavy_after("import invpose") == []


def test_cli_help_imports_nothing_heavy():
    code = "from invpose.cli import main\ntry:\n    main(['align', '--help'])\nexcept SystemExit:\n    pass"
    assert _heavy_after(code) == []


def test_public_names_still_resolve():
    # the lazy scipy import must not change what the package offers
    from invpose import rotations

    assert callable(invpose.align) and callable(invpose.pose)
    assert rotations.matrix_from_euler([0.0, 0.0, 0.0]).shape == (3, 3)


def _hide(monkeypatch: pytest.MonkeyPatch, *roots: str) -> None:
    """Make ``import root`` (and every ``root.x``) fail as if the package were not installed."""
    for name in [m for m in sys.modules if m.split(".")[0] in roots] + list(roots):
        monkeypatch.setitem(sys.modules, name, None)


def _forget(monkeypatch: pytest.MonkeyPatch, *modules: str) -> None:
    """Drop already imported invpose modules (restored after the test) so that they import again."""
    for name in modules:
        monkeypatch.delitem(sys.modules, name, raising=False)
        parent, _, child = name.rpartition(".")
        if child in vars(sys.modules.get(parent) or object):  # not hasattr: ga's __getattr__ would import it
            monkeypatch.delattr(sys.modules[parent], child)


_GA_KINGDON = tuple(f"invpose.ga.{m}" for m in ("_kingdon", "_blades3", "g3", "pga", "projective3"))
_KINGDON_MSG = "invpose.ga needs kingdon: pip install 'invpose[ga]'"


@pytest.mark.parametrize("module", ["invpose.ga.g3", "invpose.ga.pga", "invpose.ga.projective3"])
def test_missing_kingdon_names_the_ga_extra(monkeypatch, module):
    _hide(monkeypatch, "kingdon")
    _forget(monkeypatch, *_GA_KINGDON)
    with pytest.raises(MissingExtraError) as err:
        importlib.import_module(module)
    assert str(err.value) == _KINGDON_MSG
    assert isinstance(err.value, ImportError) and isinstance(err.value, InputError)


def test_projective_plane_needs_no_kingdon(monkeypatch):
    _hide(monkeypatch, "kingdon")
    _forget(monkeypatch, *_GA_KINGDON, "invpose.ga", "invpose.ga.projective")
    ga = importlib.import_module("invpose.ga")
    assert ga.projective.bracket([1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]) == pytest.approx(1.0)


def test_curved_listing_plane_without_kingdon_is_one_error(monkeypatch):
    _hide(monkeypatch, "kingdon")
    _forget(monkeypatch, *_GA_KINGDON)
    from invpose.eye import bend_plane

    with pytest.raises(MissingExtraError, match=r"pip install 'invpose\[ga\]'"):
        bend_plane([1.0, 0, 0], 1.0, [0, 0, 0], [0, 0, 1.0], 0.1)


def test_missing_matplotlib_names_the_plot_extra(monkeypatch, tmp_path):
    _hide(monkeypatch, "matplotlib", "mpl_toolkits")
    from invpose.eye.plot import plot_displacement_planes

    out = tmp_path / "planes.png"
    with pytest.raises(InputError, match=r"needs matplotlib: pip install 'invpose\[plot\]'"):
        plot_displacement_planes(out)
    assert not out.exists()


def test_cli_without_matplotlib_is_exit_2_naming_the_extra(monkeypatch, tmp_path, capsys):
    _hide(monkeypatch, "matplotlib", "mpl_toolkits")
    assert cli.main(["listing", "figure", "--out", str(tmp_path / "figs")]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and "pip install 'invpose[plot]'" in captured.err


def test_cli_without_kingdon_is_exit_2_naming_the_extra(monkeypatch, tmp_path, capsys):
    # `invpose listing figure` draws the curved Listing plane with the motor algebra: it needs [ga]
    _hide(monkeypatch, "kingdon")
    _forget(monkeypatch, *_GA_KINGDON)
    assert cli.main(["listing", "figure", "--out", str(tmp_path / "figs")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and _KINGDON_MSG in err


def test_parquet_without_pyarrow_names_the_extra(tmp_path, monkeypatch):
    """A batch to .parquet without pyarrow fails before measuring anything, naming the extra."""
    import numpy as np

    from invpose.retrieval.batch import BatchOptions, run_batch

    np.save(tmp_path / "a.npy", np.ones((4, 4, 4), dtype=np.float32))
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    with pytest.raises(MissingExtraError, match=r"invpose\[scale\]"):
        run_batch([str(tmp_path / "a.npy")], tmp_path / "t.parquet", BatchOptions(), progress=False)
    assert not (tmp_path / "t.parquet").exists()
