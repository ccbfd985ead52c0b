# tendril_test_support: header-only helpers every test suite shares -
# brute-force oracles (geometry, path checks), test arms and scenes, and
# analytic test meshes. Tests link it; nothing else may.
add_library(tendril_test_support INTERFACE)
target_include_directories(tendril_test_support INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tendril_test_support INTERFACE tendril_planner
                      GTest::gtest)
