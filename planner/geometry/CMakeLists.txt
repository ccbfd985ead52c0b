# tendril_geometry: segment distances, cross-sections, surface normals, the
# vertex welder and the feasibility engine (FCL). ArcCover and MeshBvh are
# private (src/).
file(GLOB TENDRIL_GEOMETRY_SOURCES CONFIGURE_DEPENDS src/*.cc)
add_library(tendril_geometry ${TENDRIL_GEOMETRY_SOURCES})
target_include_directories(tendril_geometry PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_geometry
  PUBLIC tendril_model fcl
  PRIVATE tendril_options)

if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_geometry ${CMAKE_CURRENT_SOURCE_DIR}/test)
  # ArcCover has its own unit test, through the private header.
  target_include_directories(arc_cover_test PRIVATE
                             ${CMAKE_CURRENT_SOURCE_DIR}/src)
  # So does MeshBvh (its bounded contact search against the exhaustive one).
  target_include_directories(mesh_bvh_test PRIVATE
                             ${CMAKE_CURRENT_SOURCE_DIR}/src)
endif()
if(TENDRIL_BUILD_BENCHMARKS)
  tendril_add_benchmarks(tendril_geometry ${CMAKE_CURRENT_SOURCE_DIR}/bench)
  # The FCL baselines traverse a MeshBvh's model directly.
  target_include_directories(feasibility_bench PRIVATE
                             ${CMAKE_CURRENT_SOURCE_DIR}/src)
  # The hierarchy's build alone, against FCL's.
  target_include_directories(mesh_bvh_build_bench PRIVATE
                             ${CMAKE_CURRENT_SOURCE_DIR}/src)
endif()
