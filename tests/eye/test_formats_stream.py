"""Orientation tables are streamed (numpy's C reader for all-numeric tables, row by row otherwise) and
every row must have the header's number of fields: a row of 6 fields under w,x,y,z is a damaged file."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from invpose.cli import main
from invpose.errors import InputError
from invpose.eye import read_orientation_table
from invpose.eye import formats


def _table(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    q = Rotation.random(n, random_state=seed).as_quat(scalar_first=True)
    q[q[:, 0] < 0] *= -1
    return q, np.arange(n) * 0.004


@pytest.mark.parametrize("extra", ["1,0,0,0,5,6", "1,0,0", "0.1,1,0,0,0,7"])
def test_a_row_with_other_than_the_headers_fields_is_refused(tmp_path, capfd, extra):
    path = tmp_path / "eye.csv"
    header = "w,x,y,z" if extra.count(",") != 5 else "time,w,x,y,z"
    path.write_text(f"{header}\n1,0,0,0\n{extra}\n" if header == "w,x,y,z" else f"{header}\n0,1,0,0,0\n{extra}\n")
    n = extra.count(",") + 1
    with pytest.raises(InputError, match=f"line 3: {n} fields, the header has {header.count(',') + 1}"):
        read_orientation_table(path)
    capfd.readouterr()
    assert main(["listing", "fit", str(path), "--json"]) == 2
    out, err = capfd.readouterr()
    assert out == "" and err.count("\n") == 1 and str(path) in err and "fields" in err


def test_bare_rows_of_another_width_are_refused(tmp_path):
    path = tmp_path / "bare.csv"
    path.write_text("1,0,0,0\n1,0,0,0,0,0\n")
    with pytest.raises(InputError, match="line 2: 6 fields, the first row has 4"):
        read_orientation_table(path)


@settings(max_examples=20, deadline=None)
@given(n=st.integers(1, 40), seed=st.integers(0, 1000), blank=st.booleans(), quote=st.booleans(),
       gap=st.booleans(), label=st.booleans())
def test_the_fast_and_the_row_by_row_readers_agree(tmp_path_factory, n, seed, blank, quote, gap, label):
    """Blank lines, quoted numbers, an empty (missing) field, a text column: the same table either way."""
    q, t = _table(n, seed)
    lines = ["time,w,x,y,z" + (",label" if label else "")]
    for i in range(n):
        cells = [repr(float(t[i]))] + [repr(float(v)) for v in q[i]] + (['"a, b"'] if label else [])
        if quote:
            cells[1] = f'"{cells[1]}"'
        if gap and i == n - 1:
            cells[2] = ""
        lines.append(",".join(cells))
        if blank and i == 0:
            lines.append("")
    path = tmp_path_factory.mktemp("t") / "eye.csv"
    path.write_text("\n".join(lines) + "\n")
    fast = read_orientation_table(path, allow_missing=True)
    ok = np.all(np.isfinite(fast.quaternions), axis=1)
    assert ok.sum() == n - int(gap)
    np.testing.assert_allclose(np.abs(np.sum(fast.quaternions[ok] * q[ok], axis=1)), 1.0, atol=1e-12)
    np.testing.assert_array_equal(fast.time, t)
    slow = formats._fast_numbers
    try:
        formats._fast_numbers = lambda *a: None  # the row-by-row reader alone
        rows = read_orientation_table(path, allow_missing=True)
    finally:
        formats._fast_numbers = slow
    np.testing.assert_array_equal(rows.quaternions, fast.quaternions)
    np.testing.assert_array_equal(rows.time, fast.time)
