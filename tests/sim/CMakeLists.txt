# colav_sim_tests: the world, the robot, scenario files, the runner, and colav-sim end to end.
find_package(nlohmann_json 3 REQUIRED)

add_executable(colav_sim_tests
  world_test.cpp
  robot_test.cpp
  runner_test.cpp
  scenario_test.cpp
  cli_test.cpp
  link_drive_test.cpp
  recording_test.cpp
  mcap_chunked_test.cpp
  robot_teleop_test.cpp
  foxglove_server_test.cpp
  tf_geometry_test.cpp
  bad_input_test.cpp
  dynamic_test.cpp
  door_test.cpp
)
find_package(ZLIB REQUIRED)
# bad_input_test.cpp tests the map image reader, private to colav_sim (sim/src/map_image.hpp).
target_include_directories(colav_sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
target_link_libraries(colav_sim_tests PRIVATE colav_sim colav_foxglove_server colav_io colav_test_fixtures
                      nlohmann_json::nlohmann_json ZLIB::ZLIB GTest::gtest_main colav_warnings)
target_compile_definitions(colav_sim_tests PRIVATE COLAV_SIM_EXE="$<TARGET_FILE:colav-sim>"
                           COLAV_ROBOT_EXE="$<TARGET_FILE:colav-robot>")
add_dependencies(colav_sim_tests colav-sim colav-robot)
gtest_discover_tests(colav_sim_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS sim TIMEOUT 600)

# colav_help_tests: every program's --help (colav-sim and its subcommands, colav-robot, and when
# built colav-studio and colav-bench), their usage errors, colav-bench's data lookup, and that
# resources/guide/parameters.md is what `colav-sim params --reference` prints now.
add_executable(colav_help_tests help_test.cpp)
target_link_libraries(colav_help_tests PRIVATE colav_sim_apps colav_test_fixtures GTest::gtest_main
                      colav_warnings)
target_compile_definitions(colav_help_tests PRIVATE COLAV_SIM_EXE="$<TARGET_FILE:colav-sim>"
                           COLAV_ROBOT_EXE="$<TARGET_FILE:colav-robot>")
add_dependencies(colav_help_tests colav-sim colav-robot)
if(TARGET colav-studio)
  target_compile_definitions(colav_help_tests PRIVATE COLAV_STUDIO_EXE="$<TARGET_FILE:colav-studio>")
  add_dependencies(colav_help_tests colav-studio)
endif()
if(COLAV_BUILD_BENCHMARKS)  # tests/bench comes after this folder: the target is not there yet
  target_compile_definitions(colav_help_tests PRIVATE COLAV_BENCH_EXE="$<TARGET_FILE:colav-bench>")
  add_dependencies(colav_help_tests colav-bench)
endif()
gtest_discover_tests(colav_help_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS sim TIMEOUT 300)

# colav_cli_tests: every program's numbers (NaN and infinity refused by every numeric option,
# walked in CLI11 itself where the command line is a library, read from --help elsewhere) and
# its outputs (nothing written until the end, a failed run leaves the old ones as they were,
# every write checked).
add_executable(colav_cli_tests cli_numbers_test.cpp outputs_test.cpp)
target_link_libraries(colav_cli_tests PRIVATE colav_sim_apps colav_test_fixtures GTest::gtest_main
                      colav_warnings)
target_compile_definitions(colav_cli_tests PRIVATE COLAV_SIM_EXE="$<TARGET_FILE:colav-sim>"
                           COLAV_ROBOT_EXE="$<TARGET_FILE:colav-robot>")
add_dependencies(colav_cli_tests colav-sim colav-robot)
if(TARGET colav-studio)
  target_compile_definitions(colav_cli_tests PRIVATE COLAV_STUDIO_EXE="$<TARGET_FILE:colav-studio>")
  add_dependencies(colav_cli_tests colav-studio)
endif()
if(COLAV_BUILD_BENCHMARKS)  # tests/bench comes after this folder: the target is not there yet
  target_compile_definitions(colav_cli_tests PRIVATE COLAV_BENCH_EXE="$<TARGET_FILE:colav-bench>")
  add_dependencies(colav_cli_tests colav-bench)
endif()
gtest_discover_tests(colav_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS sim TIMEOUT 600)

# colav_tune_tests: colav-sim merge (a sharded batch put back together) and colav-sim tune.
add_executable(colav_tune_tests merge_test.cpp tune_test.cpp)
target_link_libraries(colav_tune_tests PRIVATE colav_sim_apps colav_sim colav_test_fixtures
                      nlohmann_json::nlohmann_json GTest::gtest_main colav_warnings)
target_compile_definitions(colav_tune_tests PRIVATE COLAV_SIM_EXE="$<TARGET_FILE:colav-sim>")
add_dependencies(colav_tune_tests colav-sim)
gtest_discover_tests(colav_tune_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS sim TIMEOUT 300)

# colav_slurm_tests: a one-node Slurm on this machine (root, Debian's slurm-wlm and munge; skipped
# with the reason otherwise): a batch as an array job of shards, and a tune of array jobs.
add_executable(colav_slurm_tests slurm_test.cpp)
target_link_libraries(colav_slurm_tests PRIVATE colav_test_fixtures nlohmann_json::nlohmann_json
                      GTest::gtest_main colav_warnings)
target_compile_definitions(colav_slurm_tests PRIVATE COLAV_SIM_EXE="$<TARGET_FILE:colav-sim>")
add_dependencies(colav_slurm_tests colav-sim)
gtest_discover_tests(colav_slurm_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slurm
                     TIMEOUT 600)

# The live view (colav-sim run --foxglove) through the official Foxglove WebSocket client
# (@foxglove/ws-protocol over ws, tests/mcap/check_ws.mjs): channels, schemas, scans and
# transforms at the laser's rate, their latency. Skipped (77) without node or its packages,
# failed then under CI=true; about 6 s (the drive in real time).
find_program(COLAV_NODE node)
if(COLAV_NODE)
  add_test(NAME LiveView.FoxgloveClientSeesScansAndTransformsLive
           COMMAND ${COLAV_NODE} ${PROJECT_SOURCE_DIR}/tests/mcap/check_ws.mjs $<TARGET_FILE:colav-sim>
                   ${PROJECT_SOURCE_DIR}/resources/scenarios/empty_room.yaml)
  set_tests_properties(LiveView.FoxgloveClientSeesScansAndTransformsLive PROPERTIES
                       LABELS sim TIMEOUT 60 SKIP_RETURN_CODE 77)
endif()
# Driving from the live view (a Twist on /cmd_vel, as Foxglove's Teleop panel sends it): the
# robot turns as told through Planner::limit and is stopped within 0.5 s of the last Twist.
if(COLAV_NODE)
  add_test(NAME LiveView.ATwistFromTheClientDrivesAndItsAbsenceStopsTheRobot
           COMMAND ${COLAV_NODE} ${PROJECT_SOURCE_DIR}/tests/mcap/check_ws_teleop.mjs
                   $<TARGET_FILE:colav-sim> ${PROJECT_SOURCE_DIR}/resources/scenarios/empty_room.yaml)
  set_tests_properties(LiveView.ATwistFromTheClientDrivesAndItsAbsenceStopsTheRobot PROPERTIES
                       LABELS sim TIMEOUT 60 SKIP_RETURN_CODE 77)
endif()
# The robot side's live view (colav-robot --foxglove): the same channels from the robot's own
# scans, a Twist that drives it through the robot's Planner::limit and stops within 0.5 s, SIGTERM
# exit 0. About 8 s (real time).
if(COLAV_NODE)
  add_test(NAME LiveView.RobotSideServesItsScansAndATwistDrivesItThroughTheLimit
           COMMAND ${COLAV_NODE} ${PROJECT_SOURCE_DIR}/tests/mcap/check_ws_robot.mjs
                   $<TARGET_FILE:colav-robot> ${PROJECT_SOURCE_DIR}/resources/scenarios/empty_room.yaml)
  set_tests_properties(LiveView.RobotSideServesItsScansAndATwistDrivesItThroughTheLimit PROPERTIES
                       LABELS sim TIMEOUT 60 SKIP_RETURN_CODE 77)
endif()
# A live view that cannot listen (192.0.2.1, TEST-NET-1, is no address of this machine) is bad
# input: named, exit 2.
add_test(NAME LiveView.AnAddressItCannotListenOnIsExitTwo
         COMMAND sh -c "out=$(\"$1\" run \"$2\" --foxglove 0 --foxglove-host 192.0.2.1 -q 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q 'the Foxglove WebSocket server on 192.0.2.1:0: '" sh
                 $<TARGET_FILE:colav-sim> ${PROJECT_SOURCE_DIR}/resources/scenarios/empty_room.yaml)
set_tests_properties(LiveView.AnAddressItCannotListenOnIsExitTwo PROPERTIES LABELS sim TIMEOUT 30)

# The drive runtime without the simulator: colav_runtime alone links into a program (it would not
# if the runtime called into the Bullet world), no Bullet library or symbol is in it, and it
# drives the planner on a CARMEN log's first 300 scans, records the drive and re-plans it bit for
# bit (tests/sim/runtime_only.cmake; about 2 s).
add_executable(colav_runtime_only runtime_only_main.cpp)
target_link_libraries(colav_runtime_only PRIVATE colav_runtime colav_warnings)
add_test(NAME runtime.links_without_bullet
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:colav_runtime_only>
                 -DLOG=${PROJECT_SOURCE_DIR}/tests/data/benchmarks/carmen/intel-corrected.log.gz
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runtime_only.mcap
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/runtime_only.cmake)
set_tests_properties(runtime.links_without_bullet PROPERTIES LABELS sim TIMEOUT 60)
