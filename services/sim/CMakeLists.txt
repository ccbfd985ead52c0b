add_executable(tendril-sim tendril_sim_main.cc)
target_link_libraries(tendril-sim PRIVATE tendril_service_common tendril_codec
                      tendril_executor tendril_perception tendril_options)
