import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture
def examples():
    return ROOT / "examples"


@pytest.fixture
def cli():
    path = os.environ.get("LSPBD_CLI")
    if not path:
        pytest.skip("LSPBD_CLI (the lspbd executable) not set; run through ctest")
    return path
