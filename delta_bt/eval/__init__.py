"""Evaluation: benchmarks, scripted reference runs, task episodes and reports."""
