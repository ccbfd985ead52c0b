# tendril_planner: the arm model, kinematics, scenes, cross-sections and the
# feasibility engine. Pure C++ with no middleware.
file(GLOB TENDRIL_PLANNER_SOURCES CONFIGURE_DEPENDS src/*.cc)
add_library(tendril_planner ${TENDRIL_PLANNER_SOURCES})
target_include_directories(tendril_planner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_planner
  PUBLIC Eigen3::Eigen fcl
  PRIVATE tendril_options assimp::assimp yaml-cpp Qhull::qhull_r
          nlohmann_json::nlohmann_json)
target_compile_definitions(tendril_planner PRIVATE
  TENDRIL_DEFAULT_DATA_PATH="/usr/share/assimp/models")

if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_planner ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
if(TENDRIL_BUILD_BENCHMARKS)
  tendril_add_benchmarks(tendril_planner ${CMAKE_CURRENT_SOURCE_DIR}/bench)
endif()
