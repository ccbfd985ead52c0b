# Tests that cross services or check shared deployment files.
if(TENDRIL_BUILD_TESTS AND TENDRIL_BUILD_DDS)
  add_executable(profiles_test profiles/profiles_test.cc)
  target_link_libraries(profiles_test PRIVATE fastrtps tendril_options
                        GTest::gtest GTest::gtest_main)
  target_compile_definitions(profiles_test PRIVATE
    TENDRIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(profiles_test DISCOVERY_TIMEOUT 60)
endif()
