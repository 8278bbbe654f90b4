"""Benchmarks: settled beds and the sweep runner."""
