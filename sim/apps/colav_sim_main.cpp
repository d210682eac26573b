// colav-sim: the command-line runner. Each subcommand lives in apps/<name>_command.{hpp,cpp}
// and provides add<Name>Command (registers its options) and run<Name>Command (returns the exit
// code); colav_sim_cli.cpp puts them together.
#include "colav/sim/process_memory.hpp"
#include "colav_sim_cli.hpp"

int main(int argc, char** argv) {
  // batch and tune run drive after drive: each reuses the memory the one before it freed.
  colav::sim::keepFreedMemoryForReuse();
  auto cli = colav::sim::makeColavSimCli();
  return colav::sim::runColavSim(*cli, argc, argv);
}
