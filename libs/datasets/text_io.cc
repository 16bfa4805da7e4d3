#include "libs/datasets/text_io.h"

#include <zlib.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "libs/common/sensor_types.h"

namespace signmap::datasets {
namespace {

constexpr absl::string_view kUtf8Bom = "\xEF\xBB\xBF";

std::string Printable(absl::string_view token) {
  // Error messages quote the offending token; keep them short and one line.
  std::string out(token.substr(0, 40));
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  }
  if (token.size() > 40) out += "...";
  return out;
}

}  // namespace

absl::StatusOr<std::string> ReadFileToString(const std::string& path, int64_t max_bytes) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  }
  if (std::filesystem::is_directory(path, ec)) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": is a directory, expected a file"));
  }
  // gzopen/gzread read plain files unchanged, so one code path serves both.
  gzFile file = gzopen(path.c_str(), "rb");
  if (file == nullptr) {
    return absl::PermissionDeniedError(absl::StrCat(path, ": cannot open for reading"));
  }
  std::string content;
  char buffer[1 << 16];
  while (true) {
    const int n = gzread(file, buffer, sizeof(buffer));
    if (n < 0) break;
    if (n == 0) break;
    if (static_cast<int64_t>(content.size()) + n > max_bytes) {
      gzclose(file);
      return absl::ResourceExhaustedError(
          absl::StrCat(path, ": larger than the limit of ", max_bytes, " bytes"));
    }
    content.append(buffer, static_cast<size_t>(n));
  }
  int errnum = Z_OK;
  const char* message = gzerror(file, &errnum);
  const std::string error_text = message != nullptr ? message : "";
  gzclose(file);
  if (errnum != Z_OK && errnum != Z_STREAM_END) {
    return absl::DataLossError(
        absl::StrCat(path, ": corrupt or truncated compressed data (", error_text, ")"));
  }
  return content;
}

std::vector<TextLine> SplitLines(absl::string_view content) {
  std::vector<TextLine> lines;
  if (content.substr(0, kUtf8Bom.size()) == kUtf8Bom) content.remove_prefix(kUtf8Bom.size());
  int number = 0;
  while (!content.empty()) {
    const size_t end = content.find('\n');
    absl::string_view line = content.substr(0, end);
    content.remove_prefix(end == absl::string_view::npos ? content.size() : end + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back({++number, line});
  }
  return lines;
}

std::vector<absl::string_view> SplitWhitespace(absl::string_view text) {
  std::vector<absl::string_view> fields;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
    const size_t start = i;
    while (i < text.size() && text[i] != ' ' && text[i] != '\t') ++i;
    if (i > start) fields.push_back(text.substr(start, i - start));
  }
  return fields;
}

absl::Status ParseError(const std::string& path, int line, absl::string_view field,
                        absl::string_view message) {
  std::string text = path;
  if (line > 0) absl::StrAppend(&text, ":", line);
  absl::StrAppend(&text, ": ");
  if (!field.empty()) absl::StrAppend(&text, field, ": ");
  absl::StrAppend(&text, message);
  return absl::InvalidArgumentError(text);
}

absl::StatusOr<double> ParseFiniteDouble(absl::string_view token, const std::string& path, int line,
                                         absl::string_view field) {
  if (token.empty()) return ParseError(path, line, field, "missing value");
  absl::string_view digits = token;
  if (digits.front() == '+') digits.remove_prefix(1);  // from_chars rejects '+'
  double value = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc() || end != digits.data() + digits.size()) {
    return ParseError(path, line, field,
                      absl::StrCat("expected a number, got '", Printable(token), "'"));
  }
  if (!std::isfinite(value)) {
    return ParseError(path, line, field,
                      absl::StrCat("expected a finite number, got '", Printable(token), "'"));
  }
  return value;
}

absl::StatusOr<int> ParseInt(absl::string_view token, const std::string& path, int line,
                             absl::string_view field) {
  if (token.empty()) return ParseError(path, line, field, "missing value");
  int value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) {
    return ParseError(path, line, field,
                      absl::StrCat("expected an integer, got '", Printable(token), "'"));
  }
  return value;
}

double WrapAngleRad(double angle_rad) {
  if (angle_rad > -M_PI && angle_rad <= M_PI) return angle_rad;
  return Pose2D::NormalizeAngle(angle_rad);
}

std::string FormatDouble(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (ec != std::errc()) return "nan";  // cannot happen with 64 bytes
  return std::string(buffer, end);
}

absl::Status WriteStringToFile(const std::string& path, absl::string_view content) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) return absl::PermissionDeniedError(absl::StrCat(path, ": cannot open for writing"));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      return absl::DataLossError(absl::StrCat(path, ": write failed"));
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::remove(temporary.c_str());
    return absl::InternalError(absl::StrCat(path, ": rename failed: ", ec.message()));
  }
  return absl::OkStatus();
}

std::string DirName(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

std::string JoinPath(const std::string& base_dir, const std::string& relative) {
  const std::filesystem::path rel(relative);
  if (rel.is_absolute()) return relative;
  return (std::filesystem::path(base_dir) / rel).lexically_normal().string();
}

}  // namespace signmap::datasets
