#include "services/runtime/json_logger.h"

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace signmap::runtime {

absl::StatusOr<LogLevel> ParseLogLevel(absl::string_view text) {
  const std::string v = absl::AsciiStrToLower(text);
  if (v == "debug") return LogLevel::kDebug;
  if (v == "info") return LogLevel::kInfo;
  if (v == "warn" || v == "warning") return LogLevel::kWarn;
  if (v == "error") return LogLevel::kError;
  return absl::InvalidArgumentError(
      absl::StrCat("log_level must be debug, info, warn or error, got \"", text, "\""));
}

absl::string_view LogLevelName(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "debug";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kWarn:
      return "warn";
    case LogLevel::kError:
      return "error";
  }
  return "info";
}

void AppendJsonString(absl::string_view text, std::string* out) {
  out->push_back('"');
  for (const char c : text) {
    switch (c) {
      case '"':
        out->append("\\\"");
        break;
      case '\\':
        out->append("\\\\");
        break;
      case '\n':
        out->append("\\n");
        break;
      case '\r':
        out->append("\\r");
        break;
      case '\t':
        out->append("\\t");
        break;
      case '\b':
        out->append("\\b");
        break;
      case '\f':
        out->append("\\f");
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          absl::StrAppendFormat(out, "\\u%04x", static_cast<unsigned char>(c));
        } else {
          out->push_back(c);
        }
    }
  }
  out->push_back('"');
}

JsonLogger::JsonLogger(std::string service, LogLevel min_level, Sink sink)
    : service_(std::move(service)),
      sink_(sink ? std::move(sink) : Sink([](const std::string& line) {
        std::fwrite(line.data(), 1, line.size(), stderr);
        std::fflush(stderr);
      })),
      min_level_(min_level) {}

std::string JsonLogger::Format(absl::Time ts, LogLevel level, absl::string_view msg,
                               const LogFields& fields) const {
  std::string line = "{\"ts\":";
  AppendJsonString(absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", ts, absl::UTCTimeZone()), &line);
  line.append(",\"level\":");
  AppendJsonString(LogLevelName(level), &line);
  line.append(",\"service\":");
  AppendJsonString(service_, &line);
  line.append(",\"msg\":");
  AppendJsonString(msg, &line);
  for (const auto& [key, value] : fields) {
    line.push_back(',');
    AppendJsonString(key, &line);
    line.push_back(':');
    AppendJsonString(value, &line);
  }
  line.append("}\n");
  return line;
}

void JsonLogger::Log(LogLevel level, absl::string_view msg, const LogFields& fields) {
  absl::MutexLock lock(&mu_);
  if (level < min_level_) return;
  // Formatting under the lock keeps timestamps monotonic across lines.
  sink_(Format(absl::Now(), level, msg, fields));
}

void JsonLogger::set_min_level(LogLevel level) {
  absl::MutexLock lock(&mu_);
  min_level_ = level;
}

LogLevel JsonLogger::min_level() const {
  absl::MutexLock lock(&mu_);
  return min_level_;
}

}  // namespace signmap::runtime
