# Google Benchmark binaries (not run by ctest): build with the tests, run by hand, e.g.
#   build/tests/bench/nn_bench --benchmark_counters_tabular=true

add_executable(gemm_bench gemm_bench.cc)
target_link_libraries(gemm_bench PRIVATE dfc_common benchmark::benchmark)
dfc_target_defaults(gemm_bench)

add_executable(nn_bench nn_bench.cc)
target_link_libraries(nn_bench PRIVATE dfc_common benchmark::benchmark)
dfc_target_defaults(nn_bench)

add_executable(ode_precision_bench ode_precision_bench.cc)
target_link_libraries(ode_precision_bench PRIVATE dfc_common)
dfc_target_defaults(ode_precision_bench)
