"""Ingest: read raw recordings (one adapter per source format), validate, keep a ledger."""
