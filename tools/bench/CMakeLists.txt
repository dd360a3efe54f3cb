# Benchmarks (not timed tests): see docs/PERFORMANCE.md for how to run them and the figures.
