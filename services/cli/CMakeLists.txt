add_executable(tendril-cli tendril_cli_main.cc mcap_commands.cc)
target_link_libraries(tendril-cli PRIVATE tendril_service_common tendril_codec
                      tendril_mcap nlohmann_json::nlohmann_json tendril_options)
