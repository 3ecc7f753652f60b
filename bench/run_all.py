"""Run every benchmark in turn (``make bench``); figures go to stdout for docs/performance.md."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent
SCRIPTS = (
    "bench_kernel.py", "bench_model.py", "bench_sweep.py", "bench_periodic.py",
    "bench_dask_channel.py", "bench_batch.py",
)  # fmt: skip

if __name__ == "__main__":
    extra = sys.argv[1:]
    for script in SCRIPTS:
        print(f"\n=== {script} ===", flush=True)
        subprocess.run([sys.executable, str(HERE / script), *extra], check=True)
