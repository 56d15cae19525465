# Benchmarks print tables; they are not timed tests.
