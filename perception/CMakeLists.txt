# tendril_perception: what the arm's sensors tell about the target. Pure C++
# (no middleware); ray casting through Embree.
file(GLOB TENDRIL_PERCEPTION_SOURCES CONFIGURE_DEPENDS src/*.cc)
add_library(tendril_perception ${TENDRIL_PERCEPTION_SOURCES})
target_include_directories(tendril_perception PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_perception
  PUBLIC tendril_model
  PRIVATE tendril_options embree)

if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_perception ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
if(TENDRIL_BUILD_BENCHMARKS)
  tendril_add_benchmarks(tendril_perception ${CMAKE_CURRENT_SOURCE_DIR}/bench)
endif()
