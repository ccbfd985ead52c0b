# tendril-inject-garbage: the test tool that publishes malformed samples on
# every input topic (distributed_garbage runs it).
add_executable(tendril-inject-garbage tendril_inject_garbage.cc)
target_link_libraries(tendril-inject-garbage PRIVATE tendril_service_common
                      tendril_service_util tendril_options)
