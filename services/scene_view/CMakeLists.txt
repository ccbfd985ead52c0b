# tendril_scene_view: the 3D view of a plan as foxglove.SceneUpdate (JSON)
# messages and an MCAP file of them. No DDS inside, so tendril-plan (tools/)
# links it as well as tendril-cli's replay and record.
add_library(tendril_scene_view src/foxglove_scene.cc)
target_include_directories(tendril_scene_view PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_scene_view PUBLIC tendril_planner tendril_mcap
                      PRIVATE nlohmann_json::nlohmann_json tendril_options)
if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_scene_view ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_link_libraries(foxglove_scene_test PRIVATE
                        nlohmann_json::nlohmann_json)
endif()
