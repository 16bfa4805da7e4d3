#include "services/runtime/flags.h"

#include <cstdlib>
#include <set>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace signmap::runtime {
namespace {

bool ParseBool(const std::string& text, bool* out) {
  const std::string v = absl::AsciiStrToLower(text);
  if (v == "true" || v == "1" || v == "yes" || v == "on") {
    *out = true;
    return true;
  }
  if (v == "false" || v == "0" || v == "no" || v == "off") {
    *out = false;
    return true;
  }
  return false;
}

struct ParsedArg {
  std::string name;
  std::optional<std::string> value;  // nullopt: bare `--name`
};

}  // namespace

EnvLookup ProcessEnv() {
  return [](const std::string& name) -> std::optional<std::string> {
    const char* v = std::getenv(name.c_str());
    if (v == nullptr) return std::nullopt;
    return std::string(v);
  };
}

FlagSet::FlagSet(std::string program, std::string description, std::string env_prefix)
    : program_(std::move(program)),
      description_(std::move(description)),
      env_prefix_(std::move(env_prefix)) {}

void FlagSet::Add(const std::string& name, Flag flag) { flags_[name] = std::move(flag); }

void FlagSet::AddString(const std::string& name, std::string* value, const std::string& help) {
  Add(name, Flag{"string", help, absl::StrCat("\"", *value, "\""), [value](const std::string& s) {
                   *value = s;
                   return true;
                 }});
}

void FlagSet::AddInt64(const std::string& name, int64_t* value, const std::string& help) {
  Add(name, Flag{"int64", help, absl::StrCat(*value),
                 [value](const std::string& s) { return absl::SimpleAtoi(s, value); }});
}

void FlagSet::AddInt(const std::string& name, int* value, const std::string& help) {
  Add(name, Flag{"int", help, absl::StrCat(*value),
                 [value](const std::string& s) { return absl::SimpleAtoi(s, value); }});
}

void FlagSet::AddDouble(const std::string& name, double* value, const std::string& help) {
  Add(name, Flag{"double", help, absl::StrCat(*value),
                 [value](const std::string& s) { return absl::SimpleAtod(s, value); }});
}

void FlagSet::AddBool(const std::string& name, bool* value, const std::string& help) {
  Add(name, Flag{"bool", help, *value ? "true" : "false",
                 [value](const std::string& s) { return ParseBool(s, value); }});
}

std::string FlagSet::EnvName(const std::string& name) const {
  if (env_prefix_.empty()) return "";
  return env_prefix_ + absl::AsciiStrToUpper(name);
}

absl::Status FlagSet::Set(const std::string& name, const Flag& flag, const std::string& value,
                          const std::string& source) const {
  if (!flag.set(value)) {
    return absl::InvalidArgumentError(absl::StrFormat("%s: \"%s\" is not a valid %s value for --%s",
                                                      source, value, flag.type, name));
  }
  return absl::OkStatus();
}

absl::Status FlagSet::Parse(int argc, const char* const* argv, const EnvLookup& env) {
  help_requested_ = false;
  positional_.clear();

  // Pass 1: split argv into flags and positional arguments.
  std::vector<ParsedArg> args;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") {
      for (++i; i < argc; ++i) positional_.emplace_back(argv[i]);
      break;
    }
    if (arg == "--help" || arg == "-h" || arg == "-help") {
      help_requested_ = true;
      continue;
    }
    if (arg.size() < 2 || arg[0] != '-') {
      positional_.push_back(arg);
      continue;
    }
    // Accept both `--name` and `-name`, as gflags does.
    std::string body = arg.substr(arg[1] == '-' ? 2 : 1);
    ParsedArg parsed;
    const size_t eq = body.find('=');
    if (eq == std::string::npos) {
      parsed.name = body;
    } else {
      parsed.name = body.substr(0, eq);
      parsed.value = body.substr(eq + 1);
    }
    auto it = flags_.find(parsed.name);
    if (it == flags_.end()) {
      if (help_requested_) continue;
      return absl::InvalidArgumentError(
          absl::StrFormat("unknown flag --%s (see %s --help)", parsed.name, program_));
    }
    if (!parsed.value.has_value() && it->second.type != "bool") {
      if (i + 1 >= argc) {
        return absl::InvalidArgumentError(absl::StrFormat("flag --%s needs a value", parsed.name));
      }
      parsed.value = argv[++i];
    }
    args.push_back(std::move(parsed));
  }

  // Pass 2: environment for flags absent from the command line, so that a
  // bad variable is still reported unless the command line overrides it.
  std::set<std::string> on_command_line;
  for (const ParsedArg& a : args) on_command_line.insert(a.name);
  if (!env_prefix_.empty() && env) {
    for (const auto& [name, flag] : flags_) {
      if (on_command_line.count(name) > 0) continue;
      const std::string var = EnvName(name);
      const std::optional<std::string> value = env(var);
      if (!value.has_value()) continue;
      absl::Status status = Set(name, flag, *value, absl::StrCat("environment ", var));
      if (!status.ok() && !help_requested_) return status;
    }
  }

  // Pass 3: the command line, in order (a repeated flag: the last one wins).
  for (const ParsedArg& a : args) {
    const Flag& flag = flags_.at(a.name);
    absl::Status status = Set(a.name, flag, a.value.value_or("true"), "command line");
    if (!status.ok() && !help_requested_) return status;
  }
  return absl::OkStatus();
}

std::string FlagSet::Usage() const {
  std::string out = absl::StrCat("Usage: ", program_, " [flags]\n");
  if (!description_.empty()) absl::StrAppend(&out, description_, "\n");
  absl::StrAppend(&out, "\nFlags (command line > environment > default):\n");
  for (const auto& [name, flag] : flags_) {
    absl::StrAppend(&out, "  --", name, " (", flag.type, ", default ", flag.default_value);
    if (!env_prefix_.empty()) absl::StrAppend(&out, ", env ", EnvName(name));
    absl::StrAppend(&out, ")\n      ", flag.help, "\n");
  }
  absl::StrAppend(&out, "  --help\n      Print this text and exit.\n");
  return out;
}

}  // namespace signmap::runtime
