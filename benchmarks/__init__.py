"""Side-by-side benchmarks, each runnable as ``python -m benchmarks.<name>``."""
