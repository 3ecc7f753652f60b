"""Load test of a local ``bds serve``: concurrent readers and job submitters while a batch runs.

    .venv/bin/python bench/load_test.py                 # 20 and 100 clients
    .venv/bin/python bench/load_test.py --clients 20 --reads 5

Starts ``bds serve`` on 127.0.0.1 (a free port, a temporary data directory, the process
executor) and never talks to anything else. For each client count, every client does
``--reads`` reads (well list, job list, the batch, a well, the fleet page) and one job
submission, all at once with ``httpx.AsyncClient``; a batch of the example wells runs
meanwhile. Then it waits for every submitted job and checks that each one finished exactly
once. Bounded: ``--timeout`` seconds per phase.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import socket
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import httpx

HOST = "127.0.0.1"  # loopback only
ROOT = Path(__file__).resolve().parents[1]
JOB_OPTIONS = {"periods": 1.0, "n_out": 50}  # the cheapest simulation with an energy balance
BATCH_OPTIONS = {"simulate": {"periods": 20.0, "n_out": 100}}
TERMINAL = {"succeeded", "failed", "cancelled"}


@dataclass
class Phase:
    clients: int
    read_ms: list[float] = field(default_factory=list)
    submit_ms: list[float] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    job_ids: list[str] = field(default_factory=list)
    wall_s: float = 0.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind((HOST, 0))
        return s.getsockname()[1]


def _start_server(data_dir: Path, port: int, workers: int, log) -> subprocess.Popen:
    env = {**os.environ, "BDS_DATA_DIR": str(data_dir), "BDS_HOST": HOST, "BDS_PORT": str(port),
           "BDS_EXECUTOR": "process", "BDS_WORKERS": str(workers)}  # fmt: skip
    env.pop("BDS_API_TOKEN", None)
    return subprocess.Popen([sys.executable, "-m", "app.cli", "serve"], cwd=ROOT, env=env,
                            stdout=log, stderr=subprocess.STDOUT)  # fmt: skip


def _wait_ready(base: str, server: subprocess.Popen, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if server.poll() is not None:
            raise RuntimeError("bds serve exited; see its log")
        try:
            if httpx.get(f"{base}/readyz", timeout=2).status_code == 200:
                return
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    raise TimeoutError("bds serve never became ready")


def percentile(values: list[float], q: float) -> float:
    """The ``q`` quantile (0-1) of ``values`` by linear interpolation [same unit]."""
    if not values:
        return float("nan")
    return statistics.quantiles(values, n=1000, method="inclusive")[round(q * 1000) - 1]


async def _timed(phase: Phase, bucket: list[float], call) -> httpx.Response | None:
    started = time.perf_counter()
    try:
        response = await call()
    except httpx.HTTPError as exc:
        phase.errors.append(f"{type(exc).__name__}: {exc}")
        return None
    bucket.append(1000 * (time.perf_counter() - started))
    if response.status_code >= 400:
        phase.errors.append(f"{response.request.method} {response.request.url.path}: "
                            f"{response.status_code}")  # fmt: skip
    return response


async def _client(api: httpx.AsyncClient, browser: httpx.AsyncClient, phase: Phase, n: int,
                  reads: int, wells, batch):  # fmt: skip
    """One client: ``reads`` reads, then one submission. The page goes through ``browser``:
    it sets the CSRF cookie, which would (rightly) make the API client's POSTs need it."""
    well_id = wells[n % len(wells)]
    paths = ["/api/v1/wells", "/api/v1/jobs?page_size=20", f"/api/v1/batches/{batch}",
             f"/api/v1/wells/{well_id}", "/"]  # fmt: skip
    for i in range(reads):
        path = paths[(n + i) % len(paths)]
        http = browser if path == "/" else api
        await _timed(phase, phase.read_ms, lambda p=path, h=http: h.get(p))
    url = f"/api/v1/wells/{well_id}/analyses"
    body = {"kind": "simulate", "options": JOB_OPTIONS}
    response = await _timed(phase, phase.submit_ms, lambda: api.post(url, json=body))
    if response is not None and response.status_code == 202:
        phase.job_ids.append(response.json()["id"])


async def run_phase(base: str, clients: int, reads: int, wells, batch, timeout: float) -> Phase:
    phase = Phase(clients)
    limits = httpx.Limits(max_connections=clients, max_keepalive_connections=clients)
    options = dict(base_url=base, timeout=timeout, limits=limits)
    async with httpx.AsyncClient(**options) as api, httpx.AsyncClient(**options) as browser:
        started = time.perf_counter()
        work = (_client(api, browser, phase, n, reads, wells, batch) for n in range(clients))
        await asyncio.wait_for(asyncio.gather(*work), timeout)
        phase.wall_s = time.perf_counter() - started
    return phase


def wait_for_jobs(base: str, job_ids: list[str], timeout: float) -> dict[str, str]:
    """Status of every job once all are terminal (or at the timeout)."""
    deadline = time.monotonic() + timeout
    with httpx.Client(base_url=base, timeout=30) as http:
        while True:
            states = {j: http.get(f"/api/v1/jobs/{j}").json().get("status") for j in job_ids}
            if set(states.values()) <= TERMINAL or time.monotonic() > deadline:
                return states
            time.sleep(1.0)


def results_per_job(db: Path, job_ids: list[str]) -> dict[str, int]:
    with sqlite3.connect(db) as connection:
        counts = dict(connection.execute("SELECT job_id, COUNT(*) FROM results GROUP BY job_id"))
    return {j: counts.get(j, 0) for j in job_ids}


def report(phase: Phase, states: dict[str, str], results: dict[str, int]) -> str:
    succeeded = sum(s == "succeeded" for s in states.values())
    # Lost: accepted (202) but never finished, or succeeded without its result row.
    lost = sum(
        1
        for j in phase.job_ids
        if states.get(j) not in TERMINAL or (states[j] == "succeeded" and results[j] == 0)
    )
    duplicated = sum(1 for n in results.values() if n > 1)
    requests = len(phase.read_ms) + len(phase.submit_ms)
    return (
        f"| {phase.clients} | {requests} | {len(phase.errors)} | "
        f"{percentile(phase.read_ms, 0.5):.0f} | {percentile(phase.read_ms, 0.99):.0f} | "
        f"{percentile(phase.submit_ms, 0.5):.0f} | {percentile(phase.submit_ms, 0.99):.0f} | "
        f"{requests / phase.wall_s:.0f} | {len(phase.job_ids)} | {succeeded} | {lost} | "
        f"{duplicated} |"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, nargs="+", default=[20, 100])
    parser.add_argument("--reads", type=int, default=10, help="reads per client")
    parser.add_argument("--workers", type=int, default=2, help="BDS_WORKERS of the server")
    parser.add_argument("--timeout", type=float, default=300.0, help="per phase [s]")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bds-load-") as tmp:
        data_dir, port = Path(tmp), _free_port()
        base = f"http://{HOST}:{port}"
        with open(data_dir / "serve.log", "wb") as log:
            server = _start_server(data_dir, port, args.workers, log)
            try:
                _wait_ready(base, server, timeout=120)
                return _run(base, data_dir / "bds.sqlite", args)
            finally:
                server.terminate()
                server.wait(timeout=60)


def _run(base: str, db: Path, args) -> int:
    wells = [w["id"] for w in httpx.get(f"{base}/api/v1/wells").json()["items"]]
    body = {"well_ids": wells, "analyses": ["simulate"], "options": BATCH_OPTIONS}
    print(f"server {base}, {len(wells)} wells, workers {args.workers}")
    print("| clients | requests | errors | read p50 [ms] | read p99 [ms] | submit p50 [ms] | "
          "submit p99 [ms] | throughput [req/s] | jobs submitted | succeeded | lost | "
          "duplicated |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    failed = False
    for clients in args.clients:
        batch = httpx.post(f"{base}/api/v1/batches", json=body).json()["id"]
        phase = asyncio.run(run_phase(base, clients, args.reads, wells, batch, args.timeout))
        during = httpx.get(f"{base}/api/v1/batches/{batch}").json()
        print(f"    batch at the end of the requests: {during['status']} {during['counts']}")
        states = wait_for_jobs(base, phase.job_ids, args.timeout)
        results = results_per_job(db, phase.job_ids)
        print(report(phase, states, results), flush=True)
        failed |= bool(phase.errors) or any(n != 1 for n in results.values())
        for job_id, state in states.items():
            if state != "succeeded":
                print(f"    job {job_id}: {state}")
        for error in sorted(set(phase.errors))[:10]:
            print(f"    {error}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
