add_executable(tendril-cli tendril_cli_main.cc)
target_link_libraries(tendril-cli PRIVATE tendril_service_common tendril_codec
                      nlohmann_json::nlohmann_json tendril_options)
