"""Batch throughput of the service (not a test).

    .venv/bin/python bench/bench_batch.py                          # 10 and 100 wells, 3 runs
    .venv/bin/python bench/bench_batch.py --wells 10 100 1000 --runs 5
    .venv/bin/python bench/bench_batch.py --executor dask --wells 100

Starts ``bds serve`` as ``make run`` does (its default layout, or ``--layout``) on 127.0.0.1
with a fresh data directory and ``--workers`` process workers, adds the largest ``--wells``
count of renamed copies of the example wells (card loads), runs one warm-up batch of 4 wells,
then times batches of full reports of the first N wells, from the POST to the batch's end
(polled once a second), ``--runs`` times per N. Also reported: the CPU time of the whole
process tree (web, coordinator, workers) per well, which other work on the machine affects far
less than wall time.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import psutil
import service


def tree_cpu(pid: int) -> float:
    """User + system CPU time of a process and all its descendants [s]."""
    root = psutil.Process(pid)
    total = 0.0
    for process in [root, *root.children(recursive=True)]:
        try:
            times = process.cpu_times()
        except psutil.NoSuchProcess:
            continue
        total += times.user + times.system
    return total


def timed_batch(base: str, pid: int, wells: list[int]) -> tuple[float, float, dict]:
    """Wall time [s], process-tree CPU time [s] and final counts of one batch."""
    cpu = tree_cpu(pid)
    started = time.perf_counter()
    batch = service.post_batch(base, wells)
    status = service.wait_batch(base, batch)
    return time.perf_counter() - started, tree_cpu(pid) - cpu, status["counts"]


def run(args) -> None:
    env = {}
    if args.executor == "dask":
        import distributed

        cluster = distributed.LocalCluster(
            n_workers=args.workers, threads_per_worker=1, processes=True,
            dashboard_address=None, host=service.HOST,
        )  # fmt: skip
        env = {"BDS_EXECUTOR": "dask", "BDS_DASK_SCHEDULER": cluster.scheduler_address}
    with tempfile.TemporaryDirectory(prefix="bds-batch-") as tmp:
        with service.running_server(Path(tmp), workers=args.workers, layout=args.layout,
                                    **env) as (base, server):  # fmt: skip
            wells = service.add_wells(base, max(args.wells))
            timed_batch(base, server.pid, wells[:4])  # workers started and warm
            print(f"# Batches of full reports, {args.executor} executor, {args.workers} workers, "
                  f"layout {args.layout or 'default'}\n")  # fmt: skip
            print(
                "| wells | runs | wall min [s] | wall median [s] | wells/min (best, median) "
                "| s/well (best, median) | CPU s/well (min, median) | succeeded |"
            )
            print("|---|---|---|---|---|---|---|---|")
            for n in args.wells:
                runs = [timed_batch(base, server.pid, wells[:n]) for _ in range(args.runs)]
                walls = [wall for wall, _, _ in runs]
                cpus = [cpu / n for _, cpu, _ in runs]
                done = min(counts.get("succeeded", 0) for _, _, counts in runs)
                best, median = min(walls), statistics.median(walls)
                print(f"| {n} | {args.runs} | {best:.1f} | {median:.1f} | "
                      f"{60 * n / best:.0f}, {60 * n / median:.0f} | "
                      f"{best / n:.3f}, {median / n:.3f} | "
                      f"{min(cpus):.3f}, {statistics.median(cpus):.3f} | {done}/{n} |",
                      flush=True)  # fmt: skip
    if args.executor == "dask":
        cluster.close()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--wells", type=int, nargs="+", default=[10, 100])
    parser.add_argument("--runs", type=int, default=3, help="batches per well count")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--executor", choices=("process", "dask"), default="process")
    parser.add_argument("--layout", choices=sorted(service.LAYOUTS), help="default: bds serve's")
    parser.add_argument("--quick", action="store_true", help="10 wells, 1 run")
    args = parser.parse_args()
    if args.quick:
        args.wells, args.runs = [10], 1
    run(args)


if __name__ == "__main__":
    main()
