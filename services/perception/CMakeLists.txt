# tendril_perception_feed: the perception service's inputs (arm state,
# camera info, depth images as messages) assembled into frames and folded
# into a plugin, with no DDS participant; shared by tendril-perception and
# lockstep replay.
add_library(tendril_perception_feed src/frame_feed.cc)
if(TENDRIL_HAVE_FUSION)
  # The fusion plugin's mesh per block (FusedBlock, FusedDelta).
  target_sources(tendril_perception_feed PRIVATE src/fused_blocks.cc)
endif()
target_include_directories(tendril_perception_feed PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_perception_feed PUBLIC tendril_codec
                      tendril_perception PRIVATE tendril_options)
if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_perception_feed ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()

add_executable(tendril-perception tendril_perception_main.cc)
target_link_libraries(tendril-perception PRIVATE tendril_service_common
                      tendril_codec tendril_perception_feed tendril_perception
                      tendril_options)
