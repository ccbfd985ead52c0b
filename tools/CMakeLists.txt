# Command-line tools over the pure libraries (no middleware). The tip camera
# observer lives here: it joins perception to the planner's KnotObserver.
add_library(tendril_plan_tool STATIC tendril_plan/plan_runner.cc
  tendril_plan/tip_camera_observer.cc)
target_include_directories(tendril_plan_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tendril_plan_tool
  PUBLIC tendril_planner tendril_perception
  PRIVATE tendril_options)

add_executable(tendril-plan tendril_plan/tendril_plan_main.cc)
target_link_libraries(tendril-plan PRIVATE tendril_plan_tool tendril_viz
                      tendril_options)

add_executable(tendril-table tendril_plan/tendril_table_main.cc)
target_link_libraries(tendril-table PRIVATE tendril_plan_tool tendril_options)

if(TENDRIL_BUILD_TESTS)
  add_test(NAME tendril_plan_cli
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tendril_plan/test/cli_test.sh
                   $<TARGET_FILE:tendril-plan> ${PROJECT_SOURCE_DIR})
  tendril_add_tests(tendril_plan_tool ${CMAKE_CURRENT_SOURCE_DIR}/tendril_plan/test)
  target_link_libraries(plan_result_json_test PRIVATE nlohmann_json::nlohmann_json)
endif()
