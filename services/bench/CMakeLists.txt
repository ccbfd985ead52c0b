# Benchmarks across processes (run by hand; never by ctest).
add_executable(knot_latency_bench knot_latency_bench.cc)
target_link_libraries(knot_latency_bench PRIVATE tendril_service_common
                      tendril_codec tendril_options)

# The same measurement with plain Fast DDS: the wrapper's same-run baseline.
add_executable(raw_knot_latency_bench raw_knot_latency_bench.cc)
target_link_libraries(raw_knot_latency_bench PRIVATE tendril_msgs fastrtps
                      tendril_codec tendril_options)

# The operating system's wake-up floor between two processes, without DDS.
add_executable(wake_latency_bench wake_latency_bench.cc)
target_link_libraries(wake_latency_bench PRIVATE tendril_options)

# Executor command period jitter as a subscriber in another process sees it.
add_executable(executor_jitter_bench executor_jitter_bench.cc)
target_link_libraries(executor_jitter_bench PRIVATE tendril_service_common
                      tendril_codec tendril_planner tendril_options)
target_compile_definitions(executor_jitter_bench PRIVATE
  TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A 640x480 image stream across processes (DDS Security's cost on images).
add_executable(image_stream_bench image_stream_bench.cc)
target_link_libraries(image_stream_bench PRIVATE tendril_service_common
                      tendril_codec tendril_options)
