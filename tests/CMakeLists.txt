# Tests that cross services or check shared deployment files.
if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_executable(profiles_test profiles/profiles_test.cc)
  target_link_libraries(profiles_test PRIVATE fastrtps tendril_options
                        GTest::gtest GTest::gtest_main)
  target_compile_definitions(profiles_test PRIVATE
    TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(profiles_test DISCOVERY_TIMEOUT 60)
  add_executable(discovery_profiles_test profiles/discovery_profiles_test.cc)
  target_link_libraries(discovery_profiles_test PRIVATE fastrtps tendril_options
                        GTest::gtest GTest::gtest_main)
  target_compile_definitions(discovery_profiles_test PRIVATE
    TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(discovery_profiles_test DISCOVERY_TIMEOUT 60)
endif()

if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_executable(check_setpoints multiprocess/check_setpoints.cc)
  target_link_libraries(check_setpoints PRIVATE tendril_test_support
                        tendril_planner
                        nlohmann_json::nlohmann_json tendril_options)
  add_test(NAME distributed_grasp
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/grasp_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                   $<TARGET_FILE:tendril-executor> $<TARGET_FILE:tendril-planner>
                   $<TARGET_FILE:tendril-cli> $<TARGET_FILE:check_setpoints>
                   $<TARGET_FILE:tendril-perception>)
  set_tests_properties(distributed_grasp PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
                     LABELS multiprocess)
endif()

if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_test(NAME distributed_faults
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/fault_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                   $<TARGET_FILE:tendril-executor> $<TARGET_FILE:tendril-planner>
                   $<TARGET_FILE:tendril-cli>)
  set_tests_properties(distributed_faults PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE
                     LABELS multiprocess)
endif()
add_subdirectory(interop)

if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS AND TENDRIL_HAVE_FUSION)
  # The grasp of teapot_u's task scene over DDS, perception fusing the
  # simulated camera of its world scene (multiprocess/fusion_grasp_test.sh).
  add_executable(check_fused_accuracy multiprocess/check_fused_accuracy.cc)
  target_link_libraries(check_fused_accuracy PRIVATE tendril_perception
                        tendril_model tendril_options)
  add_test(NAME distributed_fusion_grasp
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/fusion_grasp_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                   $<TARGET_FILE:tendril-executor> $<TARGET_FILE:tendril-planner>
                   $<TARGET_FILE:tendril-cli> $<TARGET_FILE:check_setpoints>
                   $<TARGET_FILE:tendril-perception>
                   $<TARGET_FILE:check_fused_accuracy>)
  set_tests_properties(distributed_fusion_grasp PROPERTIES TIMEOUT 1200
                       RUN_SERIAL TRUE LABELS multiprocess)
endif()

if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_test(NAME distributed_perception_fault
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/perception_fault_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                   $<TARGET_FILE:tendril-executor> $<TARGET_FILE:tendril-planner>
                   $<TARGET_FILE:tendril-cli> $<TARGET_FILE:tendril-perception>)
  set_tests_properties(distributed_perception_fault PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
                     LABELS multiprocess)
endif()

if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_subdirectory(garbage)
  add_test(NAME distributed_garbage
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/garbage_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                   $<TARGET_FILE:tendril-executor> $<TARGET_FILE:tendril-planner>
                   $<TARGET_FILE:tendril-cli> $<TARGET_FILE:tendril-perception>
                   $<TARGET_FILE:tendril-inject-garbage>)
  set_tests_properties(distributed_garbage PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
                     LABELS multiprocess)
endif()
add_subdirectory(monitor)

if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_subdirectory(intruder)
  add_test(NAME distributed_security
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/security_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                   $<TARGET_FILE:tendril-executor> $<TARGET_FILE:tendril-planner>
                   $<TARGET_FILE:tendril-cli> $<TARGET_FILE:tendril-perception>
                   $<TARGET_FILE:tendril-intruder>)
  set_tests_properties(distributed_security PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
                     LABELS multiprocess)
endif()

if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_test(NAME systemd_units
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/systemd/units_test.sh
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(systemd_units PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()

if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_test(NAME distributed_hosts
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/hosts_test.sh
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(distributed_hosts PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE
                     SKIP_RETURN_CODE 77 LABELS multiprocess)
endif()

if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_test(NAME distributed_discovery_server
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/discovery_server_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                   $<TARGET_FILE:tendril-cli>)
  set_tests_properties(distributed_discovery_server PROPERTIES TIMEOUT 180
                     RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS multiprocess)
endif()
add_subdirectory(mcap)

if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_test(NAME replay_live_grasp
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay/live_replay_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                   $<TARGET_FILE:tendril-executor> $<TARGET_FILE:tendril-planner>
                   $<TARGET_FILE:tendril-cli> $<TARGET_FILE:tendril-perception>)
  set_tests_properties(replay_live_grasp PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE
                       LABELS multiprocess)
endif()

# A live grasp of teapot_u's task scene (perception fusing the simulated
# camera), recorded and replayed in lockstep with the fusion plugin.
if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS AND TENDRIL_HAVE_FUSION)
  add_test(NAME replay_fusion_grasp
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay/fusion_replay_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                   $<TARGET_FILE:tendril-executor> $<TARGET_FILE:tendril-planner>
                   $<TARGET_FILE:tendril-cli> $<TARGET_FILE:tendril-perception>)
  set_tests_properties(replay_fusion_grasp PROPERTIES TIMEOUT 1500
                       RUN_SERIAL TRUE LABELS multiprocess)
endif()

# The committed recording, replayed on every run (one process, no DDS).
if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_test(NAME replay_recorded
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay/recorded_replay_test.sh
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-cli>)
  set_tests_properties(replay_recorded PROPERTIES TIMEOUT 120)
endif()

# Network faults, startup time (issue 11): deploy/hosts.sh's three computers
# with nftables faults, the discovery servers restarted mid-grasp.
if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  foreach(fault loss partition ds-restart)
    string(REPLACE "-" "_" fault_name ${fault})
    add_test(NAME distributed_net_${fault_name}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/net_fault_test.sh
                     ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${fault})
    set_tests_properties(distributed_net_${fault_name} PROPERTIES TIMEOUT 240
                         RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS multiprocess)
  endforeach()
  add_test(NAME distributed_network_wait
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/network_wait_test.sh
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(distributed_network_wait PROPERTIES TIMEOUT 300
                       RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS multiprocess)
  add_test(NAME distributed_startup
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/startup_test.sh
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(distributed_startup PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE
                       SKIP_RETURN_CODE 77 LABELS multiprocess)
endif()
