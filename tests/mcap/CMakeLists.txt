# MCAP conformance: our files read by the MCAP project's own JS reader, and
# files its JS writer made read by ours. npm installs the pinned packages
# (package-lock.json) into the build tree on first run; without node/npm
# the test is skipped. mcap_dump is built in services/mcap (tools' tests use
# it too).
add_executable(mcap_conformance_writer mcap_conformance_writer.cc)
target_link_libraries(mcap_conformance_writer PRIVATE tendril_mcap tendril_options)

if(TENDRIL_BUILD_TESTS)
  add_test(NAME mcap_conformance
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/conformance_test.sh
                   ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE:tendril-cli> $<TARGET_FILE:mcap_dump>)
  set_tests_properties(mcap_conformance PROPERTIES SKIP_RETURN_CODE 77
                       TIMEOUT 300 LABELS "conformance")
endif()

add_executable(mcap_record_check mcap_record_check.cc)
target_link_libraries(mcap_record_check PRIVATE tendril_mcap tendril_options)
if(TENDRIL_BUILD_TESTS)
  add_test(NAME mcap_record
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/record_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                   $<TARGET_FILE:tendril-executor> $<TARGET_FILE:tendril-cli>
                   $<TARGET_FILE:mcap_record_check> $<TARGET_FILE:mcap_dump>
                   ${CMAKE_CURRENT_BINARY_DIR}/js)
  set_tests_properties(mcap_record PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE
                       LABELS multiprocess)
endif()

if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_test(NAME mcap_play_options
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/play_options_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-cli>
                   $<TARGET_FILE:mcap_dump>)
  set_tests_properties(mcap_play_options PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
                       LABELS multiprocess)
endif()

# record --max-duration / --max-size: split files, each self-contained.
if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_test(NAME mcap_record_split
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/split_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                   $<TARGET_FILE:tendril-planner> $<TARGET_FILE:tendril-cli>
                   $<TARGET_FILE:mcap_dump> ${CMAKE_CURRENT_BINARY_DIR}/js)
  set_tests_properties(mcap_record_split PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
                       LABELS multiprocess)
endif()

# The 3D view inside a recording: tendril-cli record writes /tendril/scene
# from the grasp topics the committed recording plays into it.
if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_test(NAME mcap_record_scene
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/record_scene_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-cli>
                   $<TARGET_FILE:mcap_record_check> $<TARGET_FILE:mcap_dump>
                   ${CMAKE_CURRENT_BINARY_DIR}/js)
  set_tests_properties(mcap_record_scene PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE
                       LABELS multiprocess)
endif()

# The recorder under load (200 Hz arm state, 30 Hz 640x480 rgb8 and 32FC1,
# reliable keep-all): 5 s here, 60 s in services/bench/record_load_bench.sh.
if(TENDRIL_BUILD_DDS)
  add_executable(record_load_pub record_load_pub.cc)
  target_link_libraries(record_load_pub PRIVATE tendril_service_common
                        tendril_codec tendril_options)
endif()
if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_test(NAME mcap_record_load
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/record_load_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-cli>
                   $<TARGET_FILE:record_load_pub>
                   $<TARGET_FILE:mcap_record_check> $<TARGET_FILE:mcap_dump> 5)
  set_tests_properties(mcap_record_load PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE
                       LABELS multiprocess)
endif()
