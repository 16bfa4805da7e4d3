// `signmap sim …`: the simulator commands (list, world, render, drive).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace signmap::cli {

// Runs `signmap sim <args…>` (args start after "sim"). Writes results to `out`
// and messages to `err`; returns kExitOk, kExitError or kExitUsage.
int RunSim(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// The usage text of `signmap sim`.
std::string SimUsage();

}  // namespace signmap::cli
