# tendril_planner: Algorithms 1-3 (grasp planner, knot generator, repair),
# vertex strategies, force closure and the plan-result JSON.
file(GLOB TENDRIL_PLANNER_SOURCES CONFIGURE_DEPENDS src/*.cc)
add_library(tendril_planner ${TENDRIL_PLANNER_SOURCES})
target_include_directories(tendril_planner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(Threads REQUIRED)  # PrepareScene's parallel build.
target_link_libraries(tendril_planner
  PUBLIC tendril_geometry tendril_model
  PRIVATE tendril_options Qhull::qhull_r nlohmann_json::nlohmann_json
          Threads::Threads)

if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_planner ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
if(TENDRIL_BUILD_BENCHMARKS)
  tendril_add_benchmarks(tendril_planner ${CMAKE_CURRENT_SOURCE_DIR}/bench)
endif()
