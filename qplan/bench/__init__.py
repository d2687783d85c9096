"""Benchmarking: the runner (parallel, resumable JSONL), metrics, report tables and plots."""
