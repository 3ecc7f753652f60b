"""Fixtures of the service tests: per-test SQLite file, settings, app and httpx client."""

from __future__ import annotations

import time

import pytest
from fastapi.testclient import TestClient

from app.config import Settings
from app.db import make_engine, migrate
from app.main import create_app


def service_settings(tmp_path, **overrides) -> Settings:
    values = dict(
        data_dir=tmp_path,
        executor="inline",
        workers=2,
        poll_interval=0.02,
        lease_seconds=5.0,
        load_examples=False,
    )
    return Settings(**{**values, **overrides})


@pytest.fixture
def settings(tmp_path) -> Settings:
    settings = service_settings(tmp_path)
    migrate(settings.resolved_database_url)
    return settings


@pytest.fixture
def engine(settings):
    engine = make_engine(settings.resolved_database_url)
    yield engine
    engine.dispose()


@pytest.fixture
def client(settings):
    """A client of an app whose coordinator runs in the background (inline executor)."""
    with TestClient(create_app(settings)) as client:
        yield client


@pytest.fixture
def api_only(settings):
    """A client of an app without a coordinator: jobs stay queued."""
    with TestClient(create_app(settings, run_coordinator=False)) as client:
        yield client


def well_body(name: str = "W-1", **overrides) -> dict:
    """A valid well body: the first example well renamed; ``overrides`` replace sections."""
    from app.schemas import example_wells

    body = example_wells()[0].model_dump(mode="json")
    return {**body, "name": name, "field": "North", "tags": ["test"], **overrides}


def wait_finished(client, url: str, timeout: float = 120.0) -> dict:
    """The job or batch at ``url`` once it is terminal (polled every 0.1 s)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        state = client.get(url).json()
        if state["status"] in ("succeeded", "failed", "cancelled"):
            return state
        time.sleep(0.1)
    raise AssertionError(f"{url} still {state['status']} after {timeout} s")
