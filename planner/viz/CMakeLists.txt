# tendril_viz: draws a plan as a PNG (OpenCV). The tools and the planner
# service link it.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(tendril_viz src/plan_image.cc)
target_include_directories(tendril_viz PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_viz
  PUBLIC tendril_planner
  PRIVATE tendril_options ${OpenCV_LIBS})
if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_viz ${CMAKE_CURRENT_SOURCE_DIR}/test)
  # The test reads the PNGs back.
  target_include_directories(plan_image_test PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(plan_image_test PRIVATE ${OpenCV_LIBS})
endif()
