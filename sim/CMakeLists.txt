# The simulator and its runner. For now only the runner, colav-sim, with its subcommands;
# the simulator library (worlds, robot, laser model) will join here as colav_sim.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# colav-sim: one program, one source file per subcommand (apps/<name>_command.{hpp,cpp}).
add_executable(colav-sim
  apps/colav_sim_main.cpp
  apps/pathfind_command.cpp
  apps/demo_command.cpp
  apps/params_options.cpp
)
target_link_libraries(colav-sim PRIVATE colav_core colav_io CLI11::CLI11
                      nlohmann_json::nlohmann_json colav_warnings)
