# Tests of colav_core: they link the core and GoogleTest only.
add_executable(colav_core_tests
  params_test.cpp
  geometry_test.cpp
  grid_builder_test.cpp
  hit_memory_test.cpp
  grid_astar_test.cpp
  jump_point_astar_test.cpp
  path_tools_test.cpp
  triangle_test.cpp
  motion_search_test.cpp
  footprint_check_test.cpp
  planner_test.cpp
  planner_drive_test.cpp
  planner_parts_test.cpp
  prediction_test.cpp
  wedge_guard_test.cpp
  evasion_test.cpp
  alloc_test.cpp
)
target_link_libraries(colav_core_tests PRIVATE colav_core colav_test_fixtures GTest::gtest_main
                      colav_warnings)
gtest_discover_tests(colav_core_tests DISCOVERY_TIMEOUT 60)
# The counting operator new/delete pair is matched; GCC's inliner cannot see that.
set_source_files_properties(alloc_test.cpp PROPERTIES
                            COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-mismatched-new-delete>")
# The tracker's tests are a binary of their own: like alloc_test.cpp, they replace the global
# operator new to count allocations.
add_executable(colav_tracker_tests tracker_test.cpp)
target_link_libraries(colav_tracker_tests PRIVATE colav_core colav_test_fixtures GTest::gtest_main
                      colav_warnings)
gtest_discover_tests(colav_tracker_tests DISCOVERY_TIMEOUT 60)
set_source_files_properties(tracker_test.cpp PROPERTIES
                            COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-mismatched-new-delete>")
