"""bds-energy service: REST API, job coordinator, dashboard pages and CLI.

Every service process runs BLAS on one thread (:func:`app.jobs.tasks.one_blas_thread`, called
where each process starts).
"""
