# tendril_service_util: what every service program shares that needs no DDS
# (argument parsing, logging, a rate loop, stop signals, clocks, scene
# loading, the DDS Security file checks with OpenSSL), unit-tested without
# middleware.
find_package(OpenSSL REQUIRED)
add_library(tendril_service_util src/arg_parser.cc src/log.cc src/rate_loop.cc
            src/stop_signal.cc src/clock.cc src/scene_file.cc
            src/shm_participant_id.cc src/security_files.cc
            src/supervision.cc src/network_interfaces.cc)
# systemd supervision (sd_notify READY and WATCHDOG) when libsystemd is
# there; without it the notify calls do nothing.
option(TENDRIL_WITH_SYSTEMD "Notify systemd (libsystemd) when found" ON)
if(TENDRIL_WITH_SYSTEMD)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(TENDRIL_SYSTEMD QUIET IMPORTED_TARGET libsystemd)
  endif()
endif()
if(TENDRIL_SYSTEMD_FOUND)
  target_link_libraries(tendril_service_util PRIVATE PkgConfig::TENDRIL_SYSTEMD)
  target_compile_definitions(tendril_service_util PRIVATE TENDRIL_HAVE_SYSTEMD)
  message(STATUS "Tendril: systemd supervision with libsystemd ${TENDRIL_SYSTEMD_VERSION}")
else()
  message(STATUS "Tendril: no libsystemd, services do not notify systemd")
endif()
target_include_directories(tendril_service_util PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_service_util PUBLIC tendril_model
                      PRIVATE tendril_options OpenSSL::Crypto)

# tendril_service_common: the narrow DDS layer every service uses (a Node
# with typed readers and writers, QoS from the XML profiles).
add_library(tendril_service_common src/node.cc)
target_include_directories(tendril_service_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tendril_service_common PUBLIC tendril_msgs fastrtps
                      tendril_service_util PRIVATE tendril_options)
target_compile_definitions(tendril_service_common PRIVATE
  TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(TENDRIL_BUILD_TESTS)
  # security_files_test makes two PKIs with deploy/pki.sh once per process.
  set(TENDRIL_ONE_PROCESS_TESTS security_files_test)
  tendril_add_tests(tendril_service_util ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
