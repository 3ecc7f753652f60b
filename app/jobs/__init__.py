"""Durable jobs: the coordinator, its executors and the task functions workers run."""
