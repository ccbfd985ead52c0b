# tendril_replay: lockstep replay of a recorded grasp (no DDS participant):
# the recorded CDR payloads decoded with the generated types, perception
# through the perception service's FrameFeed and the planner through the
# planner service's PlanSession. tendril-cli replay is its front end.
add_library(tendril_replay src/recorded_run.cc src/lockstep_replay.cc
            src/recorded_scene_view.cc)
target_include_directories(tendril_replay PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_replay PUBLIC tendril_msgs tendril_codec
                      tendril_planner tendril_mcap tendril_scene_view
                      nlohmann_json::nlohmann_json
                      PRIVATE tendril_plan_session
                      tendril_perception_feed tendril_perception
                      tendril_options)
if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_replay ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
