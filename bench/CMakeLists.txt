# Google Benchmark targets (never timed assertions in tests).
