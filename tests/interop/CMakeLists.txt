# Cyclone DDS interop: cyclone_listener, a Cyclone DDS (C API) subscriber of
# the knots and planner status that tendril-planner publishes with Fast DDS,
# and the ctest that runs it against the services. Optional: without Cyclone
# DDS (cyclonedds-dev) and its idlc (cyclonedds-tools) nothing is built here.
if(NOT TENDRIL_BUILD_TESTS)
  return()
endif()

find_package(CycloneDDS CONFIG QUIET)
# idlc_generate stops the configure when idlc is missing: look for it first.
find_program(TENDRIL_CYCLONE_IDLC idlc)
if(NOT CycloneDDS_FOUND OR NOT TENDRIL_CYCLONE_IDLC
   OR NOT COMMAND idlc_generate)
  message(STATUS "Tendril: Cyclone DDS interop test off (needs cyclonedds-dev "
                 "and the idlc of cyclonedds-tools)")
  return()
endif()
message(STATUS "Tendril: Cyclone DDS ${CycloneDDS_VERSION} interop test on")

# The project is C++ only; Cyclone's generated type code is C.
enable_language(C)
if(TENDRIL_CCACHE AND NOT CMAKE_C_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${TENDRIL_CCACHE})
endif()

# The very IDL list that fastddsgen compiles (idl/CMakeLists.txt), so both
# sides always agree on the types. Generated code stays in the build tree.
get_directory_property(_idl_files DIRECTORY ${PROJECT_SOURCE_DIR}/idl
                       DEFINITION TENDRIL_IDL_FILES)
set(_cyclone_idl)
foreach(_idl ${_idl_files})
  list(APPEND _cyclone_idl ${PROJECT_SOURCE_DIR}/idl/${_idl})
endforeach()
idlc_generate(TARGET tendril_cyclone_msgs
              FILES ${_cyclone_idl}
              BASE_DIR ${PROJECT_SOURCE_DIR}/idl
              INCLUDES ${PROJECT_SOURCE_DIR}/idl
              DEFAULT_EXTENSIBILITY final)

add_executable(cyclone_listener cyclone_listener.c)
set_target_properties(cyclone_listener PROPERTIES C_STANDARD 11
                      C_STANDARD_REQUIRED ON)
target_link_libraries(cyclone_listener PRIVATE tendril_cyclone_msgs
                      CycloneDDS::ddsc)
# Warnings for our code only, not for idlc's output.
set_source_files_properties(cyclone_listener.c PROPERTIES
  COMPILE_OPTIONS "-Wall;-Wextra;-Wpedantic;-Wshadow")

# Malformed samples for the listener (stand-in types under the real names).
idlc_generate(TARGET tendril_cyclone_malformed
              FILES ${CMAKE_CURRENT_SOURCE_DIR}/malformed.idl
              DEFAULT_EXTENSIBILITY final)
add_executable(cyclone_garbage_writer cyclone_garbage_writer.c)
set_target_properties(cyclone_garbage_writer PROPERTIES C_STANDARD 11
                      C_STANDARD_REQUIRED ON)
target_link_libraries(cyclone_garbage_writer PRIVATE tendril_cyclone_malformed
                      CycloneDDS::ddsc)
set_source_files_properties(cyclone_garbage_writer.c PROPERTIES
  COMPILE_OPTIONS "-Wall;-Wextra;-Wpedantic;-Wshadow")

add_test(NAME cyclone_interop
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cyclone_interop_test.sh
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tendril-sim>
                 $<TARGET_FILE:tendril-executor>
                 $<TARGET_FILE:tendril-planner> $<TARGET_FILE:tendril-cli>
                 $<TARGET_FILE:cyclone_listener>
                 $<TARGET_FILE:cyclone_garbage_writer>)
set_tests_properties(cyclone_interop PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE
                     LABELS multiprocess)
