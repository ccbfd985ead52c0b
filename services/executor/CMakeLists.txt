add_executable(tendril-executor tendril_executor_main.cc)
target_link_libraries(tendril-executor PRIVATE tendril_service_common
                      tendril_codec tendril_executor tendril_options)
