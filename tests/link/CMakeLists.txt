# colav_link_tests: the link's codec, its filter and keys, and the robot side's safety rules.
find_package(ZLIB REQUIRED)
add_executable(colav_link_tests link_test.cpp)
target_link_libraries(colav_link_tests PRIVATE colav_link ZLIB::ZLIB GTest::gtest_main colav_warnings)
gtest_discover_tests(colav_link_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS link)

# colav_attack_tests: the link under attack over real loopback UDP (a relay that holds back,
# re-sources and replays; floods from many ports; strangers), against the simulated robot.
add_executable(colav_attack_tests attack_test.cpp)
target_link_libraries(colav_attack_tests PRIVATE colav_sim colav_link colav_test_fixtures GTest::gtest_main
                      colav_warnings)
gtest_discover_tests(colav_attack_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS link TIMEOUT 120)
