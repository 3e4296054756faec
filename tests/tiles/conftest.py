"""The 2-worker local Dask cluster the tiled builds run on (one for the package)."""
from __future__ import annotations

import pytest

from sketch2scene.tiles import schedule


@pytest.fixture(scope="package")
def two_workers():
    cluster = schedule.connect(workers=2)
    yield cluster
    cluster.close()
