# tendril_perception: what the arm's sensors tell about the target. Pure C++
# (no middleware); ray casting through Embree.
file(GLOB TENDRIL_PERCEPTION_SOURCES CONFIGURE_DEPENDS src/*.cc)

# The `fusion` plugin (TSDF, incremental meshing, OctoMap) is optional: it is
# built when PCL, OctoMap and OpenCV are found.
# PCL looks for VTK (optional for the components used here); Debian's VTK
# config then fails on a missing MPI target, so keep VTK out.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
find_package(PCL 1.10 QUIET COMPONENTS common filters features search kdtree)
find_package(octomap QUIET)
find_package(OpenCV 4 QUIET COMPONENTS core imgproc)
if(PCL_FOUND AND octomap_FOUND AND OpenCV_FOUND)
  set(TENDRIL_HAVE_FUSION ON)
  message(STATUS "Tendril: fusion perception plugin ON (PCL ${PCL_VERSION}, "
                 "OctoMap ${octomap_VERSION}, OpenCV ${OpenCV_VERSION})")
  file(GLOB _fusion_sources CONFIGURE_DEPENDS src/fusion/*.cc)
  list(APPEND TENDRIL_PERCEPTION_SOURCES ${_fusion_sources})
else()
  set(TENDRIL_HAVE_FUSION OFF)
  message(STATUS "Tendril: fusion perception plugin OFF (needs libpcl-dev, "
                 "liboctomap-dev, libopencv-dev)")
endif()
set(TENDRIL_HAVE_FUSION ${TENDRIL_HAVE_FUSION} PARENT_SCOPE)

add_library(tendril_perception ${TENDRIL_PERCEPTION_SOURCES})
target_include_directories(tendril_perception PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_perception
  PUBLIC tendril_model
  PRIVATE tendril_geometry tendril_options embree)
if(TENDRIL_HAVE_FUSION)
  # PCL's headers stay in the .cc files; octomap's OcTree is forward declared
  # in the public header, so users link octomap to use tree().
  target_compile_definitions(tendril_perception PUBLIC TENDRIL_HAVE_FUSION=1)
  target_include_directories(tendril_perception SYSTEM PRIVATE
    ${PCL_INCLUDE_DIRS})
  target_include_directories(tendril_perception SYSTEM PUBLIC
    ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(tendril_perception
    PUBLIC ${OCTOMAP_LIBRARIES}
    PRIVATE ${PCL_LIBRARIES} ${OpenCV_LIBS})
endif()

if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_perception ${CMAKE_CURRENT_SOURCE_DIR}/test)
  if(TENDRIL_HAVE_FUSION)
    tendril_add_tests(tendril_perception ${CMAKE_CURRENT_SOURCE_DIR}/test/fusion)
  endif()
endif()
if(TENDRIL_BUILD_BENCHMARKS)
  tendril_add_benchmarks(tendril_perception ${CMAKE_CURRENT_SOURCE_DIR}/bench)
  if(TENDRIL_HAVE_FUSION)
    tendril_add_benchmarks(tendril_perception
                           ${CMAKE_CURRENT_SOURCE_DIR}/bench/fusion)
  endif()
endif()
