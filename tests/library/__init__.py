"""Tests of pipeline.library (motion library)."""
