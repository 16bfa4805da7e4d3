// Minimal command-line flags for the `signmap` subcommands: "--key value",
// "--key=value" and bare boolean "--flag". Each subcommand declares the flags
// it accepts, so a typo is a usage error instead of being ignored.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace signmap::cli {

// Exit codes of the CLI.
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;  // the command failed
inline constexpr int kExitUsage = 2;  // bad command line

class Args {
 public:
  // Parses `argv` (flags only, no positional arguments). INVALID_ARGUMENT for
  // an unknown flag, a missing value, or a value given to a boolean flag.
  static absl::StatusOr<Args> Parse(const std::vector<std::string>& argv,
                                    const std::set<std::string>& value_flags,
                                    const std::set<std::string>& bool_flags);

  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  std::optional<std::string> Get(const std::string& name) const;
  std::string GetOr(const std::string& name, const std::string& fallback) const;

  // Typed accessors; INVALID_ARGUMENT naming the flag on a malformed value.
  absl::StatusOr<std::string> Required(const std::string& name) const;
  absl::StatusOr<double> Double(const std::string& name, double fallback) const;
  absl::StatusOr<long long> Integer(const std::string& name, long long fallback) const;

 private:
  std::map<std::string, std::string> values_;  // bool flags map to "true"
};

}  // namespace signmap::cli
