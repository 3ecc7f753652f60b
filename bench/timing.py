"""CPU-time measurement shared by the benchmark scripts (not a test)."""

from __future__ import annotations

import statistics
import time


def cpu_times(run, repeats):
    """CPU seconds of ``repeats`` calls of ``run`` after one warm-up call; (min, median, out)."""
    out = run()
    times = []
    for _ in range(repeats):
        start = time.process_time()
        out = run()
        times.append(time.process_time() - start)
    return min(times), statistics.median(times), out
