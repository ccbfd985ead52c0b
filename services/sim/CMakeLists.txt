# tendril_sim_core: the simulated arm (insertion stage, rate-limited motion,
# observed contacts) with no DDS; tendril-sim is its DDS adapter.
add_library(tendril_sim_core src/sim_core.cc)
target_include_directories(tendril_sim_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_sim_core PUBLIC tendril_executor tendril_geometry
                      tendril_perception
                      PRIVATE tendril_options)
if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_sim_core ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()

add_executable(tendril-sim tendril_sim_main.cc)
target_link_libraries(tendril-sim PRIVATE tendril_service_common tendril_codec
                      tendril_sim_core tendril_perception tendril_options)
