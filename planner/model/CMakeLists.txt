# tendril_model: the arm model, configurations, kinematics, section IK,
# triangle meshes and scene types; scene, mesh and world I/O (io/).
file(GLOB TENDRIL_MODEL_SOURCES CONFIGURE_DEPENDS src/*.cc src/io/*.cc)
add_library(tendril_model ${TENDRIL_MODEL_SOURCES})
target_include_directories(tendril_model PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_model
  PUBLIC Eigen3::Eigen
  PRIVATE tendril_options assimp::assimp yaml-cpp)
target_compile_definitions(tendril_model PRIVATE
  TENDRIL_DEFAULT_DATA_PATH="/usr/share/assimp/models")

if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_model ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
