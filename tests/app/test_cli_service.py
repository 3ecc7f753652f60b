"""`bds migrate` and `bds worker` (the coordinator alone, in its own process)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

from sqlmodel import Session

from app.cli import main
from app.db import is_migrated, make_engine
from app.jobs import queue
from app.models import Job, Well
from app.schemas import example_wells


def test_migrate_command_brings_an_empty_data_dir_to_head(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("BDS_DATA_DIR", str(tmp_path))
    assert main(["migrate"]) == 0
    assert "database at head" in capsys.readouterr().out
    engine = make_engine(f"sqlite:///{tmp_path / 'bds.sqlite'}")
    assert is_migrated(engine)
    engine.dispose()


def test_worker_command_runs_queued_jobs_and_stops_on_sigterm(tmp_path, monkeypatch):
    monkeypatch.setenv("BDS_DATA_DIR", str(tmp_path))
    main(["migrate"])
    engine = make_engine(f"sqlite:///{tmp_path / 'bds.sqlite'}")
    with Session(engine) as session:
        config = example_wells()[0].model_dump(mode="json")
        well = Well(name="worker", config=config)
        session.add(well)
        session.flush()
        snapshot = queue.snapshot_of(session, well)
        job = queue.enqueue(session, "simulate", snapshot, {"periods": 1}, max_attempts=3)
        session.commit()
        job_id = job.id
    env = {**os.environ, "BDS_EXECUTOR": "inline", "BDS_POLL_INTERVAL": "0.05"}
    worker = subprocess.Popen([sys.executable, "-m", "app.cli", "worker"], env=env)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            with Session(engine) as session:
                status = session.get(Job, job_id).status
            if status == "succeeded":
                break
            time.sleep(0.1)
        assert status == "succeeded"
    finally:
        worker.send_signal(signal.SIGTERM)
        assert worker.wait(timeout=30) == 0  # graceful exit
        engine.dispose()
