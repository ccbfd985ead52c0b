# ros2msg schemas of the idl/ types for the recorder, generated at build
# time so they always match the IDL.
add_executable(tendril_idl_to_ros2msg recorder/idl_to_ros2msg.cc)
target_link_libraries(tendril_idl_to_ros2msg PRIVATE tendril_options)
file(GLOB_RECURSE _idl_inputs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/*.idl)
set(_schemas_cc ${CMAKE_CURRENT_BINARY_DIR}/ros2msg_schemas.cc)
add_custom_command(
  OUTPUT ${_schemas_cc}
  COMMAND tendril_idl_to_ros2msg ${_schemas_cc} ${PROJECT_SOURCE_DIR}/idl
          ${_idl_inputs}
  DEPENDS tendril_idl_to_ros2msg ${_idl_inputs}
  COMMENT "ros2msg schemas from idl/")

# The player's DDS-free scheduling (remaps, start offset, rate).
add_library(tendril_playback_schedule STATIC recorder/playback_schedule.cc)
target_include_directories(tendril_playback_schedule PUBLIC
                           ${CMAKE_CURRENT_SOURCE_DIR}/recorder)
target_link_libraries(tendril_playback_schedule PRIVATE tendril_options)

add_executable(tendril-cli tendril_cli_main.cc mcap_commands.cc
               record_command.cc play_command.cc replay_command.cc
               recorder/mcap_recorder.cc
               recorder/mcap_player.cc recorder/dds_participant.cc ${_schemas_cc})
target_include_directories(tendril-cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                           ${CMAKE_CURRENT_SOURCE_DIR}/recorder)
target_link_libraries(tendril-cli PRIVATE tendril_service_common tendril_codec
                      tendril_mcap tendril_replay tendril_playback_schedule
                      nlohmann_json::nlohmann_json
                      tendril_options)
target_compile_definitions(tendril-cli PRIVATE
  TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(TENDRIL_BUILD_TESTS)
  tendril_add_tests(tendril_playback_schedule ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
