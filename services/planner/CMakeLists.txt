add_executable(tendril-planner tendril_planner_main.cc)
target_link_libraries(tendril-planner PRIVATE tendril_service_common
                      tendril_codec tendril_planner tendril_viz
                      tendril_options)
