// colav-sim: the command-line runner. Each subcommand lives in apps/<name>_command.{hpp,cpp}
// and provides add<Name>Command (registers its options) and run<Name>Command (returns the exit
// code); colav_sim_cli.cpp puts them together.
#include "colav_sim_cli.hpp"

int main(int argc, char** argv) {
  auto cli = colav::sim::makeColavSimCli();
  return colav::sim::runColavSim(*cli, argc, argv);
}
