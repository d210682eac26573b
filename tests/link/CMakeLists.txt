# colav_link_tests: the link's codec, its filter and keys, and the robot side's safety rules.
find_package(ZLIB REQUIRED)
add_executable(colav_link_tests link_test.cpp)
target_link_libraries(colav_link_tests PRIVATE colav_link ZLIB::ZLIB GTest::gtest_main colav_warnings)
gtest_discover_tests(colav_link_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS link)
