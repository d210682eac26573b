# colav_io_tests: the file readers (parameters, CARMEN logs, MovingAI maps, MCAP), the parameter
# reference and colav-sim pathfind.
find_package(ZLIB REQUIRED)

add_executable(colav_io_tests
  params_file_test.cpp
  carmen_log_test.cpp
  movingai_test.cpp
  colav_sim_test.cpp
  param_reference_test.cpp
  mcap_test.cpp
  bad_input_test.cpp
  yaml_reader_test.cpp
)
target_link_libraries(colav_io_tests PRIVATE colav_io colav_core colav_test_fixtures ZLIB::ZLIB
                      GTest::gtest_main colav_warnings)
if(TARGET colav-sim)
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(colav_io_tests PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(colav_io_tests PRIVATE COLAV_SIM_EXE="$<TARGET_FILE:colav-sim>")
  add_dependencies(colav_io_tests colav-sim)
endif()
gtest_discover_tests(colav_io_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
