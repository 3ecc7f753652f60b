"""bds-energy service: REST API, job coordinator, dashboard pages and CLI."""
