# Google Benchmark programs (not run by the tests). See README "Benchmarks".
add_executable(monocap_bench lift_benchmark.cc decode_benchmark.cc tracking_benchmark.cc)
target_link_libraries(monocap_bench PRIVATE monocap benchmark::benchmark benchmark::benchmark_main)
