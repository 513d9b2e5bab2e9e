"""Shared test setup: config files read once a process, headless pygame, the fixtures
folder."""

import os
from pathlib import Path

import pytest

from tests import hydra_cache

hydra_cache.install()  # each config file read once per test process

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return DATA
