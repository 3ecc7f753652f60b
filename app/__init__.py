"""bds-energy service: REST API, job coordinator, dashboard pages and CLI."""

import os

# The service fits small least-squares problems (card Fourier series) inside requests. OpenBLAS
# threads gain nothing there and spin-wait on a busy machine: one well check took 110 ms median
# with two threads and 8 ms with one (2 cores, load average 11). Set before numpy loads; an
# explicit OPENBLAS_NUM_THREADS wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
