# tendril_plan_session: the planner service's pacing of a plan (publish a
# knot, wait for the executor and a fresh view, hand over the newest partial
# mesh, pause without perception) with no DDS; tendril-planner is its DDS
# adapter.
add_library(tendril_plan_session src/plan_session.cc)
target_include_directories(tendril_plan_session PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_plan_session PUBLIC tendril_planner tendril_perception
                      PRIVATE tendril_options)
if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_plan_session ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()

add_executable(tendril-planner tendril_planner_main.cc)
target_link_libraries(tendril-planner PRIVATE tendril_service_common
                      tendril_codec tendril_plan_session tendril_planner
                      tendril_viz tendril_options)
