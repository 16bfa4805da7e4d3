// json_logger.h — structured JSON-lines logging for signmap services.
//
// Each record is one JSON object on one line:
//
//   {"ts":"2024-05-01T12:00:00.123Z","level":"info","service":"ocr",
//    "msg":"listening","port":"50051"}
//
// `ts` is RFC 3339 in UTC with milliseconds; `level` is one of debug, info,
// warn, error; extra fields follow in the order given (values are strings —
// callers format numbers with absl::StrCat). Keys named ts, level, service or
// msg in the extra fields are written as given, after the fixed ones; avoid
// them. Strings are escaped per RFC 8259 (quotes, backslash, control
// characters as \uXXXX); bytes >= 0x80 are passed through, so valid UTF-8 in
// stays valid UTF-8 out.
//
// Usage:
//   JsonLogger log("ocr_server", LogLevel::kInfo);
//   log.Info("listening", {{"port", absl::StrCat(port)}});
//
// Thread safety: all methods may be called concurrently; each record is
// written with one fwrite under a mutex, so lines never interleave.
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace signmap::runtime {

// Severity, in increasing order.
enum class LogLevel { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };

// Parses "debug", "info", "warn"/"warning", "error" (case-insensitive);
// INVALID_ARGUMENT otherwise.
absl::StatusOr<LogLevel> ParseLogLevel(absl::string_view text);

// "debug", "info", "warn" or "error".
absl::string_view LogLevelName(LogLevel level);

// Extra key/value fields of one record, written in this order.
using LogFields = std::vector<std::pair<std::string, std::string>>;

// Appends `text` to `*out` as a quoted JSON string.
void AppendJsonString(absl::string_view text, std::string* out);

class JsonLogger {
 public:
  // Receives one complete line including the trailing '\n'. Used by tests;
  // the default sink writes to stderr.
  using Sink = std::function<void(const std::string& line)>;

  // `service` is written in every record; records below `min_level` are
  // dropped. `sink` defaults to stderr (unbuffered fwrite + fflush).
  explicit JsonLogger(std::string service, LogLevel min_level = LogLevel::kInfo,
                      Sink sink = nullptr);

  JsonLogger(const JsonLogger&) = delete;
  JsonLogger& operator=(const JsonLogger&) = delete;

  void Debug(absl::string_view msg, const LogFields& fields = {}) {
    Log(LogLevel::kDebug, msg, fields);
  }
  void Info(absl::string_view msg, const LogFields& fields = {}) {
    Log(LogLevel::kInfo, msg, fields);
  }
  void Warn(absl::string_view msg, const LogFields& fields = {}) {
    Log(LogLevel::kWarn, msg, fields);
  }
  void Error(absl::string_view msg, const LogFields& fields = {}) {
    Log(LogLevel::kError, msg, fields);
  }

  // Writes one record stamped with absl::Now() if `level` >= min_level().
  void Log(LogLevel level, absl::string_view msg, const LogFields& fields);

  // Formats a record without writing it (exposed for tests).
  std::string Format(absl::Time ts, LogLevel level, absl::string_view msg,
                     const LogFields& fields) const;

  void set_min_level(LogLevel level) ABSL_LOCKS_EXCLUDED(mu_);
  LogLevel min_level() const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  const std::string service_;
  const Sink sink_;
  mutable absl::Mutex mu_;
  LogLevel min_level_ ABSL_GUARDED_BY(mu_);
};

}  // namespace signmap::runtime
