"""Shared test setup: config files read once a process, tmp_path folders in RAM when there
is room, headless pygame, the fixtures folder."""

import os
from pathlib import Path

import pytest

from tests import hydra_cache, temp_root

hydra_cache.install()  # each config file read once per test process
temp_root.install()  # before pytest makes its first base folder

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return DATA
