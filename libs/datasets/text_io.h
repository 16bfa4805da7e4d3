// Shared plumbing for the data-set readers and writers: whole-file reading
// (gzip-transparent), line splitting with line numbers, strict number parsing
// and error messages of the form "<file>:<line>: <field>: <problem>".
//
// These helpers are used by every reader in signmap::datasets so that all of
// them report malformed input the same way; they are public so that later
// evaluation tools reading small ad-hoc formats can do the same.
// All functions are thread-compatible (no shared state).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace signmap::datasets {

// One line of a text file: 1-based line number and the content without the
// line terminator ('\n', "\r\n") and, for line 1, without a UTF-8 BOM.
struct TextLine {
  int number = 0;
  absl::string_view text;
};

// Reads the whole file into memory. Files starting with the gzip magic are
// decompressed transparently (CARMEN logs ship as .log.gz). Errors: NOT_FOUND
// when the file does not exist, DATA_LOSS for a truncated or corrupt gzip
// stream, RESOURCE_EXHAUSTED above `max_bytes` (after decompression).
absl::StatusOr<std::string> ReadFileToString(const std::string& path,
                                             int64_t max_bytes = int64_t{1} << 31);

// Splits `content` into lines (views into `content`, which must outlive them).
// A final line without a terminator is kept; a final empty line is not.
std::vector<TextLine> SplitLines(absl::string_view content);

// Splits on runs of spaces and tabs, dropping empty fields.
std::vector<absl::string_view> SplitWhitespace(absl::string_view text);

// "<path>:<line>: <field>: <message>" as INVALID_ARGUMENT. `line` <= 0 omits the
// line number, an empty `field` omits the field.
absl::Status ParseError(const std::string& path, int line, absl::string_view field,
                        absl::string_view message);

// Parses a whole token as a finite double (locale independent). NaN, inf,
// trailing garbage and empty tokens are errors naming path, line and field.
absl::StatusOr<double> ParseFiniteDouble(absl::string_view token, const std::string& path, int line,
                                         absl::string_view field);

// Parses a whole token as a base-10 int (no sign other than '-').
absl::StatusOr<int> ParseInt(absl::string_view token, const std::string& path, int line,
                             absl::string_view field);

// An angle [rad] wrapped to (-pi, pi]. Values already in range are returned
// bit-identical (Pose2D::NormalizeAngle's fmod round trip moves them by an
// ulp or so, which would break exact comparisons against the file's numbers).
double WrapAngleRad(double angle_rad);

// Shortest text that parses back to exactly `value` ("%.17g" would also round
// trip but is longer). Used by all writers so that write → read is lossless.
std::string FormatDouble(double value);

// Writes `content` to `path` via a temporary file in the same folder and a
// rename, so a reader never sees a half-written file. Errors name the path.
absl::Status WriteStringToFile(const std::string& path, absl::string_view content);

// The folder part of `path` ("." when there is none).
std::string DirName(const std::string& path);

// `relative` resolved against `base_dir` unless it is already absolute.
std::string JoinPath(const std::string& base_dir, const std::string& relative);

}  // namespace signmap::datasets
