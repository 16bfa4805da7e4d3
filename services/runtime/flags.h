// flags.h — a small command-line flag parser with environment mirrors.
//
// Every signmap binary reads its configuration the same way: each flag
// `--max_message_bytes` may also come from the environment variable
// `SIGNMAP_MAX_MESSAGE_BYTES` (prefix + upper-cased name). Precedence is
//
//   command line  >  environment  >  the default already in the variable.
//
// Flags are bound to caller-owned variables (usually fields of an Options
// struct), so the defaults documented on that struct are the defaults shown
// by `--help`:
//
//   signmap::runtime::FlagSet flags("ocr_server", "Reads signs in images.");
//   OcrOptions options;
//   flags.AddInt64("max_image_pixels", &options.max_image_pixels, "Pixel cap");
//   absl::Status status = flags.Parse(argc, argv);
//   if (flags.help_requested()) { std::cout << flags.Usage(); return 0; }
//   if (!status.ok()) { std::cerr << status << "\n"; return 1; }
//
// Syntax: `--name=value`, `--name value`, a bare `--name` for booleans
// (`--name=false` to clear), `--` ends the flags; other non-flag arguments are
// collected in positional(). `--help` / `-h` sets help_requested() instead of
// failing. An unknown flag, a missing value or an unparsable value (on the
// command line or in the environment) is INVALID_ARGUMENT naming the flag or
// the variable.
//
// Thread safety: a FlagSet is configured and parsed from one thread (main)
// before other threads read the bound variables.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace signmap::runtime {

// Looks up an environment variable; std::nullopt when unset. Injected so
// tests do not have to mutate the process environment.
using EnvLookup = std::function<std::optional<std::string>(const std::string& name)>;

// The process environment (getenv).
EnvLookup ProcessEnv();

class FlagSet {
 public:
  // `program` is shown in the usage line, `description` under it.
  // `env_prefix` is prepended to the upper-cased flag name to form the
  // environment variable; an empty prefix disables environment mirrors.
  FlagSet(std::string program, std::string description, std::string env_prefix = "SIGNMAP_");

  FlagSet(const FlagSet&) = delete;
  FlagSet& operator=(const FlagSet&) = delete;

  // Bind a flag `name` (lower_snake, unique) to `*value`, which must outlive
  // Parse(). The current value of `*value` is the default shown in Usage().
  void AddString(const std::string& name, std::string* value, const std::string& help);
  void AddInt64(const std::string& name, int64_t* value, const std::string& help);
  void AddInt(const std::string& name, int* value, const std::string& help);
  void AddDouble(const std::string& name, double* value, const std::string& help);
  void AddBool(const std::string& name, bool* value, const std::string& help);

  // Applies the environment (for flags not given on the command line) and
  // then argv[1..argc). Returns INVALID_ARGUMENT on the first error; the bound
  // variables may then be partly assigned. With `--help` it returns OK after
  // parsing the remaining arguments leniently and sets help_requested().
  absl::Status Parse(int argc, const char* const* argv, const EnvLookup& env = ProcessEnv());

  // True when `--help` or `-h` was given.
  bool help_requested() const { return help_requested_; }

  // Arguments that are not flags, in order.
  const std::vector<std::string>& positional() const { return positional_; }

  // Multi-line usage text: every flag with its type, default, environment
  // variable and help, sorted by name.
  std::string Usage() const;

  // The environment variable mirroring flag `name` ("" without a prefix).
  std::string EnvName(const std::string& name) const;

 private:
  struct Flag {
    std::string type;  // "string", "int64", "int", "double", "bool"
    std::string help;
    std::string default_value;  // rendered at Add time
    // Parses text into the bound variable; returns false when malformed.
    std::function<bool(const std::string&)> set;
  };

  void Add(const std::string& name, Flag flag);
  absl::Status Set(const std::string& name, const Flag& flag, const std::string& value,
                   const std::string& source) const;

  std::string program_;
  std::string description_;
  std::string env_prefix_;
  std::map<std::string, Flag> flags_;
  bool help_requested_ = false;
  std::vector<std::string> positional_;
};

}  // namespace signmap::runtime
