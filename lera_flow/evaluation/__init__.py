"""Evaluation: benchmark runs over scenarios, their records, metrics and reports.

``harness.execute_run`` runs pipelines x models x scenarios in a process pool
(``pool``) with durable, resumable results (``store``, ``config``); ``metrics``
computes SR/GCR/SRep; ``summary``/``writers``/``report`` turn records into
Table-I summaries and a self-contained HTML report.
"""
