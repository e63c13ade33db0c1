"""One app for the service tests, loaded once: the shipped checkpoint, or GESTO_TEST_MODEL."""

import os
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from gesto.generative.checkpoint import DEFAULT_CHECKPOINT
from gesto.service.app import create_app
from gesto.service.settings import Settings


@pytest.fixture(scope="session")
def model_path() -> Path:
    override = os.environ.get("GESTO_TEST_MODEL")
    path = Path(override) if override else DEFAULT_CHECKPOINT
    if not path.is_file():
        pytest.skip(f"no trained checkpoint at {path}")
    return path


@pytest.fixture(scope="session")
def settings(model_path) -> Settings:
    return Settings(model_path=model_path, max_body_bytes=200_000)


@pytest.fixture(scope="session")
def client(settings):
    with TestClient(create_app(settings, wait=True), raise_server_exceptions=False) as c:
        yield c
