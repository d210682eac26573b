# colav-bench: see the benchmark commit
