"""Prefect flows: thin wiring over the pure functions in ``pipeline``."""
