# Project-wide compiler settings: the C++ standard, warnings, and sanitizers.
# Every Tendril target links tendril_options to inherit them.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(TENDRIL_CCACHE ccache)
if(TENDRIL_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${TENDRIL_CCACHE})
endif()

set(TENDRIL_SANITIZE "" CACHE STRING
    "Sanitizers to enable, comma separated (e.g. address,undefined)")
option(TENDRIL_WERROR "Treat warnings as errors" OFF)

add_library(tendril_options INTERFACE)
target_compile_options(tendril_options INTERFACE -Wall -Wextra -Wpedantic
                       -Wshadow -Wnon-virtual-dtor -Wno-deprecated-copy)
if(TENDRIL_WERROR)
  target_compile_options(tendril_options INTERFACE -Werror)
endif()
if(TENDRIL_SANITIZE)
  target_compile_options(tendril_options INTERFACE
                         -fsanitize=${TENDRIL_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(tendril_options INTERFACE -fsanitize=${TENDRIL_SANITIZE})
endif()

# tendril_add_tests(<lib> <dir>): one gtest executable per <dir>/*_test.cc,
# each registered with ctest through gtest_discover_tests (one ctest per
# program for the names in TENDRIL_ONE_PROCESS_TESTS). Every test links
# tendril_test_support (the shared oracles, scenes and meshes).
function(tendril_add_tests lib dir)
  file(GLOB _tests CONFIGURE_DEPENDS ${dir}/*_test.cc)
  foreach(_src ${_tests})
    get_filename_component(_name ${_src} NAME_WE)
    add_executable(${_name} ${_src})
    target_link_libraries(${_name} PRIVATE ${lib} tendril_test_support
                          tendril_options GTest::gtest GTest::gtest_main)
    target_compile_definitions(${_name} PRIVATE
      TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    if(_name IN_LIST TENDRIL_ONE_PROCESS_TESTS)
      # One ctest for the whole program: its suite set-up is costly and
      # would otherwise run again in every test case's process.
      add_test(NAME ${_name} COMMAND ${_name})
      set_tests_properties(${_name} PROPERTIES ENVIRONMENT
                           "TENDRIL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
    else()
      gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60
                           PROPERTIES ENVIRONMENT
                           "TENDRIL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
    endif()
  endforeach()
endfunction()

# tendril_add_benchmarks(<lib> <dir>): one Google Benchmark program per
# <dir>/*_bench.cc. Benchmarks are built but never run by ctest.
function(tendril_add_benchmarks lib dir)
  file(GLOB _benches CONFIGURE_DEPENDS ${dir}/*_bench.cc)
  foreach(_src ${_benches})
    get_filename_component(_name ${_src} NAME_WE)
    add_executable(${_name} ${_src})
    target_link_libraries(${_name} PRIVATE ${lib} tendril_options
                          benchmark::benchmark)
    target_compile_definitions(${_name} PRIVATE
      TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
endfunction()
