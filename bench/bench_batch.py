"""Batch throughput of the service (not a test).

    .venv/bin/python bench/bench_batch.py [--wells 100] [--quick]

Loads N copies of the example wells (renamed) into a fresh SQLite file, posts one batch of full
reports and measures wall time and wells per minute for the process executor with 1 and 2
workers and for a Dask LocalCluster (scheduler + 2 worker processes). Everything runs on
127.0.0.1.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from fastapi.testclient import TestClient

from app.config import Settings
from app.db import migrate
from app.main import create_app
from app.schemas import example_wells


def fleet(n: int) -> list[dict]:
    bodies = [w.model_dump(mode="json") for w in example_wells()]
    return [{**bodies[i % len(bodies)], "name": f"bench-{i:03d}"} for i in range(n)]


def run_batch(executor: str, workers: int, n_wells: int) -> tuple[float, int]:
    if executor == "dask":
        # the production topology: a scheduler and worker processes on loopback
        import distributed

        with distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
            host="127.0.0.1",
        ) as cluster:  # fmt: skip
            return _timed_batch(executor, workers, n_wells, cluster.scheduler_address)
    return _timed_batch(executor, workers, n_wells, None)


def _timed_batch(executor, workers, n_wells, scheduler) -> tuple[float, int]:
    with tempfile.TemporaryDirectory() as tmp:
        settings = Settings(
            data_dir=Path(tmp),
            executor=executor,
            workers=workers,
            dask_scheduler=scheduler,
            load_examples=False,
            poll_interval=0.05,
        )
        migrate(settings.resolved_database_url)
        with TestClient(create_app(settings)) as client:
            ids = [client.post("/api/v1/wells", json=body).json()["id"] for body in fleet(n_wells)]
            time.sleep(2.0)  # let the workers start and warm up before the clock starts
            start = time.perf_counter()
            response = client.post(
                "/api/v1/batches", json={"well_ids": ids, "analyses": ["full_report"]}
            )
            batch_url = response.headers["location"]
            while True:
                status = client.get(batch_url).json()
                if status["status"] in ("succeeded", "failed", "cancelled"):
                    break
                time.sleep(0.25)
            elapsed = time.perf_counter() - start
            done = status["counts"].get("succeeded", 0)
            return elapsed, done


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--wells", type=int, default=100)
    parser.add_argument("--quick", action="store_true", help="20 wells, process executor only")
    parser.add_argument("--executor", choices=("process", "dask"), help="only this executor")
    args = parser.parse_args()
    n = 20 if args.quick else args.wells
    configs = [("process", 1), ("process", 2)] + ([] if args.quick else [("dask", 2)])
    if args.executor:
        configs = [c for c in configs if c[0] == args.executor]
    print(f"# Batch of {n} full reports (example wells)\n")
    print("| executor | workers | wall time [s] | wells/min | succeeded |")
    print("|---|---|---|---|---|")
    for executor, workers in configs:
        elapsed, done = run_batch(executor, workers, n)
        print(f"| {executor} | {workers} | {elapsed:.1f} | {60 * n / elapsed:.0f} | {done}/{n} |")


if __name__ == "__main__":
    main()
