# Tests that join the planner with the file readers and real data.
add_executable(colav_integration_tests intel_log_test.cpp)
target_link_libraries(colav_integration_tests PRIVATE colav_core colav_io colav_test_fixtures
                      GTest::gtest_main colav_warnings)
gtest_discover_tests(colav_integration_tests DISCOVERY_TIMEOUT 60)
