"""Shared fixtures: fixed seeds and the path to the shared test data."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

# Fixed seeds everywhere: hypothesis draws the same examples on every run (set
# INVPOSE_HYPOTHESIS=random to explore new ones locally).
settings.register_profile("fixed", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("random", deadline=None, print_blob=True)
settings.load_profile(os.environ.get("INVPOSE_HYPOTHESIS", "fixed"))

#: ``../shared/data`` beside the checkout (CI lays it there); override with INVPOSE_DATA.
DATA_DIR = Path(os.environ.get("INVPOSE_DATA", Path(__file__).resolve().parents[2] / "shared" / "data"))
MESH_DIR = DATA_DIR / "meshes"


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261214)


@pytest.fixture(scope="session")
def data_dir() -> Path:
    if not DATA_DIR.is_dir():
        pytest.skip(f"shared test data not found at {DATA_DIR} (set INVPOSE_DATA to the data folder)")
    return DATA_DIR


@pytest.fixture(scope="session")
def mesh_dir(data_dir: Path) -> Path:
    return data_dir / "meshes"
