"""POSE.json holds JSON numbers: true/false, strings and null are refused (numpy would read true as 1.0)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from invpose.cli.calib import _read_pose
from invpose.errors import InputError


@pytest.mark.parametrize("t", [[True, False, True], ["1", 0, 0], [1, None, 0]])
def test_a_pose_with_other_than_numbers_is_refused(tmp_path, t):
    path = tmp_path / "pose.json"
    path.write_text(json.dumps({"R": np.eye(3).tolist(), "t": t}))
    with pytest.raises(InputError) as e:
        _read_pose(path)
    assert str(e.value).startswith(str(path)) and "\n" not in str(e.value)


def test_a_pose_of_numbers_reads_and_bools_in_r_are_refused(tmp_path):
    path = tmp_path / "pose.json"
    path.write_text(json.dumps({"R": np.eye(3).tolist(), "t": [1, 2.5, -3]}))
    R, t = _read_pose(path)
    assert np.array_equal(R, np.eye(3)) and t.tolist() == [1.0, 2.5, -3.0]
    path.write_text(json.dumps({"R": [[True, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 0]}))
    with pytest.raises(InputError, match="R must hold JSON numbers only"):
        _read_pose(path)
