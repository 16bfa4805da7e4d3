// The `signmap` command-line tool. One file per command group; this file only
// dispatches on the first argument.
#include <iostream>
#include <string>
#include <vector>

#include "clients/cli/args.h"
#include "clients/cli/eval_commands.h"
#include "clients/cli/map_commands.h"
#include "clients/cli/sim_commands.h"

namespace {

void Usage(std::ostream& os) {
  os << "usage: signmap <group> <command> [flags]\n\n"
        "groups:\n"
        "  sim     the embedded simulator: worlds, renders, recorded data sets\n"
        "  eval    evaluations that reproduce the papers' tables\n"
        "  map     map stores: export grids, GeoJSON, trajectories, point clouds, pictures\n\n"
     << signmap::cli::SimUsage() << "\n"
     << signmap::cli::EvalUsage() << "\n"
     << signmap::cli::MapUsage();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    Usage(std::cerr);
    return signmap::cli::kExitUsage;
  }
  const std::string group = args[0];
  if (group == "help" || group == "--help" || group == "-h") {
    Usage(std::cout);
    return signmap::cli::kExitOk;
  }
  if (group == "sim") {
    return signmap::cli::RunSim({args.begin() + 1, args.end()}, std::cout, std::cerr);
  }
  if (group == "eval") {
    return signmap::cli::RunEval({args.begin() + 1, args.end()}, std::cout, std::cerr);
  }
  if (group == "map") {
    return signmap::cli::RunMap({args.begin() + 1, args.end()}, std::cout, std::cerr);
  }
  std::cerr << "signmap: unknown command group \"" << group << "\"\n\n";
  Usage(std::cerr);
  return signmap::cli::kExitUsage;
}
