// The tools' minimal command line (tools/train_vocab, tools/vision_eval):
// "--name value" and "--name=value" into a name → value map, no positional
// arguments, no boolean flags. Each tool checks the names it accepts and the
// values itself. (The services use services/runtime/flags.h, the `signmap`
// CLI clients/cli/args.h.)
#pragma once

#include <map>
#include <string>

namespace signmap {

// Parses argv[1..argc) into `flags` (a repeated name keeps the last value).
// False for an argument not starting with "--" or a trailing "--name"
// without a value.
inline bool ParseFlagMap(int argc, char** argv, std::map<std::string, std::string>* flags) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) return false;
    arg = arg.substr(2);
    const size_t eq = arg.find('=');
    if (eq != std::string::npos) {
      (*flags)[arg.substr(0, eq)] = arg.substr(eq + 1);
    } else if (i + 1 < argc) {
      (*flags)[arg] = argv[++i];
    } else {
      return false;
    }
  }
  return true;
}

}  // namespace signmap
