"""The coordinator against the job table: success, failure, crash + retry, cancel, leases."""

from __future__ import annotations

import time
from datetime import timedelta

import fake_tasks
import pytest
from sqlalchemy.exc import IntegrityError
from sqlmodel import Session, select

from app.jobs import queue
from app.jobs.coordinator import Coordinator
from app.models import Job, Result, ResultPayload, Well, utcnow
from app.results import load_payload
from app.schemas import example_wells

CONFIG = example_wells()[0].model_dump(mode="json")


def _enqueue(engine, kind: str, options: dict | None = None, **job_fields) -> str:
    with Session(engine) as session:
        well = Well(name="W", config=CONFIG)
        session.add(well)
        session.flush()
        job = queue.enqueue(
            session, kind, queue.snapshot_of(session, well), options or {}, max_attempts=3
        )
        for key, value in job_fields.items():
            setattr(job, key, value)
        session.commit()
        return job.id


def _job(engine, job_id: str) -> Job:
    with Session(engine) as session:
        return session.get(Job, job_id)


def _results(engine, job_id: str) -> list[Result]:
    with Session(engine) as session:
        return list(session.exec(select(Result).where(Result.job_id == job_id)))


@pytest.fixture
def coordinator(engine, settings):
    coordinator = Coordinator(engine, settings, tasks=fake_tasks.FAKES)
    coordinator.start(background=False)
    yield coordinator
    coordinator.stop(grace=0)


def test_a_job_succeeds_with_its_payload_and_one_result(engine, coordinator):
    job_id = _enqueue(engine, "sum_of_squares", {"n": 1000, "steps": 4})
    coordinator.run_until_idle(timeout=20)
    job = _job(engine, job_id)
    assert (job.status, job.progress, job.attempts) == ("succeeded", 1.0, 1)
    assert len(_results(engine, job_id)) == 1
    with Session(engine) as session:
        payload = load_payload(session, job_id)
        assert len(session.exec(select(ResultPayload)).all()) == 1
    # Σ_{k<n} k² = (n-1) n (2n-1) / 6, exactly (integer arithmetic).
    assert payload["total"] == 999 * 1000 * 1999 // 6


def test_an_exception_fails_the_job_with_a_readable_error_and_no_retry(engine, coordinator):
    job_id = _enqueue(engine, "failing")
    coordinator.run_until_idle(timeout=20)
    job = _job(engine, job_id)
    assert job.status == "failed" and job.attempts == 1
    assert job.error == "ValueError: drive.motor_sheave_diameter = 0.3048 m is not a catalogue size"
    assert _results(engine, job_id) == []


def test_unknown_kind_fails_instead_of_hanging(engine, coordinator):
    job_id = _enqueue(engine, "no_such_kind")
    coordinator.run_until_idle(timeout=20)
    assert _job(engine, job_id).error == "no task for kind 'no_such_kind'"


def test_cancelling_a_running_job_stops_it_between_steps(engine, coordinator):
    job_id = _enqueue(engine, "slow", {"seconds": 30})
    deadline = time.monotonic() + 10
    while _job(engine, job_id).status != "running" and time.monotonic() < deadline:
        coordinator.step()
    with Session(engine) as session:
        queue.request_cancel(session, session.get(Job, job_id))
    started = time.monotonic()
    coordinator.run_until_idle(timeout=10)
    assert _job(engine, job_id).status == "cancelled"
    assert time.monotonic() - started < 5  # far below the task's 30 s: it honoured the flag


def test_cancelling_a_queued_job_is_immediate(engine, settings):
    job_id = _enqueue(engine, "slow")
    with Session(engine) as session:
        queue.request_cancel(session, session.get(Job, job_id))
    job = _job(engine, job_id)
    assert job.status == "cancelled" and job.attempts == 0


def test_expired_lease_is_requeued_at_start_and_run_once(engine, settings):
    stale = utcnow() - timedelta(seconds=60)
    job_id = _enqueue(
        engine, "sum_of_squares", status="running", attempts=1, lease_owner="dead-host",
        lease_expires_at=stale,
    )  # fmt: skip
    coordinator = Coordinator(engine, settings, tasks=fake_tasks.FAKES)
    coordinator.start(background=False)
    assert _job(engine, job_id).status == "queued"
    coordinator.run_until_idle(timeout=20)
    coordinator.stop(grace=0)
    job = _job(engine, job_id)
    assert (job.status, job.attempts) == ("succeeded", 2)
    assert len(_results(engine, job_id)) == 1


def test_a_coordinator_that_lost_its_lease_does_not_record_a_result(engine, settings):
    job_id = _enqueue(engine, "sum_of_squares")
    coordinator = Coordinator(engine, settings, tasks=fake_tasks.FAKES)
    coordinator.start(background=False)
    with Session(engine) as session:
        queue.claim(session, coordinator.owner, 5.0, 1)
    # Another coordinator took the job over (as after an expired lease).
    with Session(engine) as session:
        job = session.get(Job, job_id)
        job.lease_owner = "other-host"
        session.add(job)
        session.commit()
    coordinator._succeed(Session(engine), job_id, {"summary": {}})
    coordinator.stop(grace=0)
    assert _results(engine, job_id) == []
    assert _job(engine, job_id).lease_owner == "other-host"


def test_results_job_id_is_unique(engine):
    job_id = _enqueue(engine, "sum_of_squares")
    with Session(engine) as session:
        session.add(Result(job_id=job_id, kind="x"))
        session.add(Result(job_id=job_id, kind="x"))
        with pytest.raises(IntegrityError):
            session.commit()


def test_expired_lease_after_the_last_attempt_fails_the_job(engine, settings):
    stale = utcnow() - timedelta(seconds=60)
    job_id = _enqueue(
        engine, "sum_of_squares", status="running", attempts=3, lease_owner="dead-host",
        lease_expires_at=stale,
    )  # fmt: skip
    with Session(engine) as session:
        queue.requeue_expired(session)
    job = _job(engine, job_id)
    assert job.status == "failed" and "lease expired" in job.error


def test_a_job_over_its_time_budget_is_stopped_and_failed(engine, settings):
    strict = settings.model_copy(update={"job_time_budget": 0.3})
    coordinator = Coordinator(engine, strict, tasks=fake_tasks.FAKES)
    coordinator.start(background=False)
    job_id = _enqueue(engine, "slow", {"seconds": 30})
    started = time.monotonic()
    coordinator.run_until_idle(timeout=10)
    coordinator.stop(grace=0)
    job = _job(engine, job_id)
    assert (job.status, job.error) == ("failed", "over the 0.3 s budget")
    assert time.monotonic() - started < 5  # stopped long before the task's own 30 s


def test_a_finished_job_wakes_the_loop_instead_of_waiting_out_the_poll(engine, settings):
    coordinator = Coordinator(engine, settings, tasks=fake_tasks.FAKES)
    coordinator.start(background=False)
    _enqueue(engine, "slow", {"seconds": 0.5})
    coordinator.step()  # claims and submits the job
    [entry] = coordinator._in_flight.values()
    assert not coordinator._wake.is_set()
    entry.future.result(timeout=20)
    assert coordinator._wake.wait(timeout=5)  # the next step runs now, not a poll later
    coordinator.stop(grace=0)
