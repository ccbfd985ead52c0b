# Command-line tools over the pure libraries (no middleware). The tip camera
# observer lives here: it joins perception to the planner's KnotObserver.
add_library(tendril_plan_tool STATIC tendril_plan/plan_runner.cc
  tendril_plan/tip_camera_observer.cc)
if(TENDRIL_HAVE_FUSION)
  # --simulate: the tip camera rendered from a world scene and fused.
  target_sources(tendril_plan_tool PRIVATE tendril_plan/fusion_observer.cc)
endif()
target_include_directories(tendril_plan_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tendril_plan_tool
  PUBLIC tendril_planner tendril_perception
  PRIVATE tendril_options)

add_executable(tendril-plan tendril_plan/tendril_plan_main.cc)
target_link_libraries(tendril-plan PRIVATE tendril_plan_tool tendril_viz
                      tendril_scene_view tendril_options)

add_executable(tendril-table tendril_plan/tendril_table_main.cc)
target_link_libraries(tendril-table PRIVATE tendril_plan_tool tendril_options)

if(TENDRIL_BUILD_TESTS)
  add_test(NAME tendril_plan_cli
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tendril_plan/test/cli_test.sh
                   $<TARGET_FILE:tendril-plan> ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE:mcap_dump>)
  tendril_add_tests(tendril_plan_tool ${CMAKE_CURRENT_SOURCE_DIR}/tendril_plan/test)
  target_link_libraries(plan_result_json_test PRIVATE nlohmann_json::nlohmann_json)
endif()

# Procedural scenes for the generality suite (issue 8).
add_library(tendril_scenegen STATIC
  tendril_scenes/mesh_shapes.cc
  tendril_scenes/scene_generator.cc)
target_include_directories(tendril_scenegen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tendril_scenegen
  PUBLIC tendril_planner
  PRIVATE tendril_options Qhull::qhull_r)

add_executable(tendril-scenes tendril_scenes/tendril_scenes_main.cc)
target_link_libraries(tendril-scenes PRIVATE tendril_scenegen tendril_options)

# The generality suite runner. Its validity check includes the brute-force
# test headers (tendril_test_support), which include gtest.h, so it is built
# with the tests.
if(TENDRIL_BUILD_TESTS)
  find_package(Threads REQUIRED)
  add_library(tendril_suite_lib STATIC tendril_suite/suite_runner.cc)
  target_include_directories(tendril_suite_lib
    PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(tendril_suite_lib
    PUBLIC tendril_plan_tool tendril_scenegen Threads::Threads
    PRIVATE tendril_viz tendril_test_support tendril_options GTest::gtest)
  add_executable(tendril-suite tendril_suite/tendril_suite_main.cc)
  target_link_libraries(tendril-suite PRIVATE tendril_suite_lib tendril_options)

  tendril_add_tests(tendril_scenegen ${CMAKE_CURRENT_SOURCE_DIR}/tendril_scenes/test)
  tendril_add_tests(tendril_suite_lib ${CMAKE_CURRENT_SOURCE_DIR}/tendril_suite/test)
  # The --simulate plans are judged by the suite's brute-force check.
  target_link_libraries(simulate_plan_test PRIVATE tendril_suite_lib)
  # 24 scenes, nearest strategy, tip camera: 100% valid and a force-closure
  # rate of at least the last argument (percent; the rate measured when the
  # test was set, rounded down; raise it as the planner improves). Measured
  # 22/24 (91.7 %) with the second round of regrasps (2026-12-25); the
  # planner is deterministic (seeded, no time budgets), so load cannot move
  # it.
  add_test(NAME generality_suite_24
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tendril_suite/test/generality_suite_test.sh
                   $<TARGET_FILE:tendril-suite>
                   ${CMAKE_CURRENT_BINARY_DIR}/generality_suite_24 90)
  set_tests_properties(generality_suite_24 PROPERTIES TIMEOUT 1200)
endif()

# Planning cost against mesh resolution (issue 12): a bench program, not a
# test. Run: resolution_bench <source dir> <out dir> [max triangles].
add_executable(resolution_bench tendril_suite/bench/resolution_bench.cc)
target_link_libraries(resolution_bench PRIVATE tendril_scenegen tendril_planner
                      tendril_options)
if(TENDRIL_BUILD_TESTS)
  # What the bench measures that does not depend on the machine: closure at
  # every resolution, bounded checks per knot, ε, parallel load = serial.
  add_test(NAME resolution_bench_counts
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tendril_suite/test/resolution_bench_test.sh
                   $<TARGET_FILE:resolution_bench> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/resolution_bench_counts)
  set_tests_properties(resolution_bench_counts PROPERTIES TIMEOUT 300)
endif()

# How deep arm commands press into a scene's target (a measuring aid for
# the fused-target plans, docs/perception.md). Uses the brute-force test
# headers, so it is built with the tests.
if(TENDRIL_BUILD_TESTS)
  add_executable(penetration_report tendril_plan/bench/penetration_report.cc)
  target_link_libraries(penetration_report PRIVATE tendril_test_support
                        tendril_planner nlohmann_json::nlohmann_json
                        tendril_options GTest::gtest)
endif()

# Why a fused plan's observed vertices miss the true surface (issue 9's
# 3 mm; a measuring aid for docs/perception.md, not a test).
if(TENDRIL_HAVE_FUSION)
  add_executable(fused_accuracy_report
                 tendril_plan/bench/fused_accuracy_report.cc)
  target_link_libraries(fused_accuracy_report PRIVATE tendril_plan_tool
                        tendril_perception tendril_planner tendril_geometry
                        nlohmann_json::nlohmann_json)
endif()
