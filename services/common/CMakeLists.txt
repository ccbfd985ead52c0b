# tendril_service_common: the narrow DDS layer every service uses (a Node
# with typed readers and writers, QoS from the XML profiles, stop signals).
add_library(tendril_service_common src/node.cc)
target_include_directories(tendril_service_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_service_common PUBLIC tendril_msgs fastrtps
                      PRIVATE tendril_options)
target_compile_definitions(tendril_service_common PRIVATE
  TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
