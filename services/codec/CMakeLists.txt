# tendril_codec: generated message types <-> the core libraries' types, with
# validation (bad messages become CodecError, never a crash).
add_library(tendril_codec src/codec.cc src/mesh_blocks.cc)
target_include_directories(tendril_codec PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_codec PUBLIC tendril_msgs tendril_planner
                      PRIVATE tendril_options)
if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_codec ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
