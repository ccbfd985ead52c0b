add_executable(tendril-perception tendril_perception_main.cc)
target_link_libraries(tendril-perception PRIVATE tendril_service_common
                      tendril_codec tendril_perception tendril_options)
