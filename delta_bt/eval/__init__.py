"""Evaluation: benchmarks, task episodes and reports."""
