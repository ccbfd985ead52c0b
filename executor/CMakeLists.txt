# tendril_executor: turns knot configurations into a stream of arm setpoints.
# Pure C++ (no middleware); the executor service wraps it.
file(GLOB TENDRIL_EXECUTOR_SOURCES CONFIGURE_DEPENDS src/*.cc)
add_library(tendril_executor ${TENDRIL_EXECUTOR_SOURCES})
target_include_directories(tendril_executor PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_executor PUBLIC tendril_model
                      PRIVATE tendril_options)
if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_executor ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
