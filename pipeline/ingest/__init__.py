"""Ingest: read raw recordings (one adapter per source format), validate, keep a ledger.

Modules: ``sources`` (discover / load / ingest, the entry points), ``canonical``,
``kinder_gator``, ``utkinect``, ``irds`` (readers), ``kinect_v1`` (v1 → v2 joints),
``rawfile`` / ``tables`` (file- and table-level checks), ``validate`` (plausibility
rules), ``ledger`` (``recordings.parquet``), ``label_sets`` (``kg10``). See docs/INGEST.md.
"""
