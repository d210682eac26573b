# Two libraries. colav_runtime, the drive runtime: scenario files, the robot-backend interface
# (robot_backend.hpp) and the drive session (runner), the backends that need no simulator (the
# UDP link robot, a recording replayed), recordings, reports and replan; no Bullet. colav_simulator,
# the simulator: the world (Bullet's broadphase, exact 2D geometry), the laser, the robot's
# kinematics, the simulated robot and drive, and the robot side of the link (colav-robot's
# RobotNode). Bullet types stay in src/ (pimpl); the public headers need only colav_core.
# colav_sim is both. The test runtime.links_without_bullet (tests/sim) links colav_runtime alone
# into a program and checks that no Bullet is in it.
find_package(Bullet REQUIRED)
find_package(PNG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
# NLopt: the derivative-free optimisers of colav-sim tune (Debian: libnlopt-cxx-dev).
find_package(NLopt REQUIRED)

add_library(colav_runtime
  src/scenario.cpp
  src/map_image.cpp
  src/runner.cpp
  src/report.cpp
  src/output_file.cpp
  src/resources.cpp
  src/process_memory.cpp
  src/udp_transport.cpp
  src/link_robot.cpp
  src/live_teleop.cpp
  src/recording.cpp
  src/mcap_chunked.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_schemas.cpp
  src/replan.cpp
  src/replay_robot.cpp
)
target_include_directories(colav_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The recordings' message schemas (resources/schemas), embedded; recordings are zstd-compressed
# (libzstd) with zlib's CRC-32.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)
file(GLOB COLAV_SCHEMA_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/resources/schemas/*/*.json)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_schemas.cpp
  COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/resources/schemas
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_schemas.cpp -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_schemas.cmake
  DEPENDS ${COLAV_SCHEMA_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_schemas.cmake
  COMMENT "Embedding resources/schemas" VERBATIM)
target_include_directories(colav_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The source tree's resources (the default scenario), for programs run from the build tree.
target_compile_definitions(colav_runtime PRIVATE COLAV_RESOURCE_DIR="${PROJECT_SOURCE_DIR}/resources"
                          COLAV_SOURCE_LOGS_DIR="${PROJECT_SOURCE_DIR}/logs")
target_link_libraries(colav_runtime
  PUBLIC colav_core colav_link colav_io
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json PNG::PNG PkgConfig::ZSTD ZLIB::ZLIB colav_warnings)

add_library(colav_simulator
  src/world.cpp
  src/laser.cpp
  src/robot_model.cpp
  src/simulated_robot.cpp
  src/simulated_drive.cpp
  src/robot_node.cpp
)
target_include_directories(colav_simulator PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(colav_simulator SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(colav_simulator
  PUBLIC colav_runtime colav_core colav_link
  PRIVATE ${BULLET_COLLISION_LIBRARY} ${BULLET_MATH_LIBRARY} colav_warnings)

# Both: what the studio, colav-sim and most tests link.
add_library(colav_sim INTERFACE)
target_link_libraries(colav_sim INTERFACE colav_simulator colav_runtime)

# The live view's Foxglove WebSocket server, on WebSocket++ (libwebsocketpp-dev) and standalone
# Asio (libasio-dev): a packaged, maintained WebSocket rather than our own. WebSocket++ 0.8.2
# does not compile as C++20, so this one file is C++17 in a library of its own; its header
# needs only core's result.hpp.
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
add_library(colav_foxglove_server STATIC src/foxglove_server.cpp)
set_target_properties(colav_foxglove_server PROPERTIES CXX_STANDARD 17)
target_include_directories(colav_foxglove_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           ${PROJECT_SOURCE_DIR}/core/include)
target_include_directories(colav_foxglove_server SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR} ${ASIO_INCLUDE_DIR})
target_compile_definitions(colav_foxglove_server PRIVATE ASIO_STANDALONE)
target_link_libraries(colav_foxglove_server PRIVATE nlohmann_json::nlohmann_json Threads::Threads
                      colav_warnings)

# colav-sim: one program, one source file per subcommand (apps/<name>_command.{hpp,cpp}). The
# command lines of colav-sim and colav-robot are a library of their own, so the test of their
# --help (tests/sim/help_test.cpp) walks the very options the programs parse.
add_library(colav_sim_apps STATIC
  apps/colav_sim_cli.cpp
  apps/pathfind_command.cpp
  apps/demo_command.cpp
  apps/params_options.cpp
  apps/run_command.cpp
  apps/scenario_setup.cpp
  apps/batch_command.cpp
  apps/merge_command.cpp
  apps/tune_command.cpp
  apps/replan_command.cpp
  apps/export_command.cpp
  apps/generate_command.cpp
  apps/robot_cli.cpp
  apps/cli_checks.cpp
)
target_include_directories(colav_sim_apps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(colav_sim_apps PUBLIC colav_sim colav_foxglove_server colav_core colav_io CLI11::CLI11
                      PRIVATE nlohmann_json::nlohmann_json yaml-cpp Threads::Threads NLopt::nlopt colav_warnings)
add_executable(colav-sim apps/colav_sim_main.cpp)
target_link_libraries(colav-sim PRIVATE colav_sim_apps colav_warnings)

# colav-robot: a simulated robot on the UDP link (and the example of a robot side).
add_executable(colav-robot apps/colav_robot_main.cpp)
target_link_libraries(colav-robot PRIVATE colav_sim_apps colav_sim colav_link CLI11::CLI11
                      colav_warnings)

# The parameter reference of the user's guide, from the parameter table: regenerate it with
# `cmake --build build --target param-reference` whenever the table changes (a test fails
# while the checked-in file is stale).
add_custom_target(param-reference
  COMMAND colav-sim params --reference --output ${PROJECT_SOURCE_DIR}/resources/guide/parameters.md
  DEPENDS colav-sim
  COMMENT "Writing resources/guide/parameters.md (colav-sim params --reference)"
  VERBATIM)
