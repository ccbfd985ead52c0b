# Benchmarks across processes (run by hand; never by ctest).
add_executable(knot_latency_bench knot_latency_bench.cc)
target_link_libraries(knot_latency_bench PRIVATE tendril_service_common
                      tendril_codec tendril_options)
