"""Fixtures of the robot tests."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from gesto import robots

EXAMPLE = Path(__file__).parent / "specs" / "ur5.yaml"


@pytest.fixture
def user_dir(tmp_path, monkeypatch):
    """A user's spec folder (GESTO_ROBOTS_DIR) holding the README's UR5 example."""
    folder = tmp_path / "my_robots"
    folder.mkdir()
    shutil.copy(EXAMPLE, folder / "ur5.yaml")
    monkeypatch.setenv(robots.ROBOTS_DIR_ENV, str(folder))
    return folder
