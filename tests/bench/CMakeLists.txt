# Google Benchmark binaries (not run by ctest): build with the tests, run by hand, e.g.
#   build/tests/bench/nn_bench --benchmark_counters_tabular=true
