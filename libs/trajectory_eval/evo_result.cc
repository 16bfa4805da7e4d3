#include "libs/trajectory_eval/evo_result.h"

#include <zlib.h>

#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/datasets/text_io.h"

namespace signmap::trajectory_eval {
namespace {

uint32_t Le(const std::string& b, size_t at, int bytes) {
  uint32_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(b[at + k]);
  return v;
}

absl::StatusOr<std::string> Inflate(const std::string& data, size_t size) {
  std::string out(size, '\0');
  z_stream zs{};
  if (inflateInit2(&zs, -MAX_WBITS) != Z_OK) return absl::DataLossError("inflateInit2 failed");
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int rc = inflate(&zs, Z_FINISH);
  inflateEnd(&zs);
  if (rc != Z_STREAM_END || zs.total_out != size)
    return absl::DataLossError("corrupt deflate data");
  return out;
}

// Python json.dump escapes: \" \\ \/ \b \f \n \r \t \uXXXX (ASCII only here).
absl::StatusOr<std::string> ParseJsonString(const std::string& t, size_t* pos) {
  std::string out;
  ++*pos;  // opening quote
  while (*pos < t.size() && t[*pos] != '"') {
    char c = t[(*pos)++];
    if (c != '\\') {
      out += c;
      continue;
    }
    if (*pos >= t.size()) break;
    c = t[(*pos)++];
    switch (c) {
      case 'n':
        out += '\n';
        break;
      case 't':
        out += '\t';
        break;
      case 'r':
        out += '\r';
        break;
      case 'b':
        out += '\b';
        break;
      case 'f':
        out += '\f';
        break;
      case 'u': {
        if (*pos + 4 > t.size()) return absl::DataLossError("bad \\u escape in JSON");
        const long code = std::strtol(t.substr(*pos, 4).c_str(), nullptr, 16);
        *pos += 4;
        out += code < 0x80 ? static_cast<char>(code) : '?';
        break;
      }
      default:
        out += c;
    }
  }
  if (*pos >= t.size()) return absl::DataLossError("unterminated JSON string");
  ++*pos;  // closing quote
  return out;
}

void SkipSpace(const std::string& t, size_t* pos) {
  while (*pos < t.size() && std::isspace(static_cast<unsigned char>(t[*pos]))) ++*pos;
}

}  // namespace

absl::StatusOr<std::map<std::string, std::string>> ReadZipEntries(const std::string& b) {
  // End of central directory: signature PK\5\6, at least 22 bytes from the end.
  if (b.size() < 22) return absl::DataLossError("not a zip archive (too short)");
  size_t eocd = std::string::npos;
  for (size_t i = b.size() - 22 + 1; i-- > 0;) {
    if (Le(b, i, 4) == 0x06054b50) {
      eocd = i;
      break;
    }
  }
  if (eocd == std::string::npos) return absl::DataLossError("not a zip archive (no directory)");
  const uint32_t count = Le(b, eocd + 10, 2);
  size_t at = Le(b, eocd + 16, 4);
  std::map<std::string, std::string> entries;
  for (uint32_t k = 0; k < count; ++k) {
    if (at + 46 > b.size() || Le(b, at, 4) != 0x02014b50) {
      return absl::DataLossError("corrupt zip central directory");
    }
    const uint32_t method = Le(b, at + 10, 2), csize = Le(b, at + 20, 4), usize = Le(b, at + 24, 4),
                   nlen = Le(b, at + 28, 2), xlen = Le(b, at + 30, 2), clen = Le(b, at + 32, 2),
                   local = Le(b, at + 42, 4);
    if (at + 46 + nlen > b.size()) return absl::DataLossError("corrupt zip entry name");
    const std::string name = b.substr(at + 46, nlen);
    at += 46 + nlen + xlen + clen;
    if (local + 30 > b.size() || Le(b, local, 4) != 0x04034b50) {
      return absl::DataLossError(absl::StrCat("corrupt zip local header of ", name));
    }
    const size_t data = local + 30 + Le(b, local + 26, 2) + Le(b, local + 28, 2);
    if (data + csize > b.size()) return absl::DataLossError(absl::StrCat("truncated ", name));
    const std::string raw = b.substr(data, csize);
    if (method == 0) {
      entries[name] = raw;
    } else if (method == 8) {
      ASSIGN_OR_RETURN(entries[name], Inflate(raw, usize));
    } else {
      return absl::DataLossError(absl::StrCat(name, ": unsupported zip method ", method));
    }
  }
  return entries;
}

absl::StatusOr<std::vector<double>> ParseNpyFloat64(const std::string& b) {
  if (b.size() < 10 || b.compare(0, 6, "\x93NUMPY") != 0) return absl::DataLossError("not .npy");
  const int major = static_cast<unsigned char>(b[6]);
  const size_t hlen_bytes = major == 1 ? 2 : 4;
  const size_t header_len = Le(b, 8, static_cast<int>(hlen_bytes));
  const size_t start = 8 + hlen_bytes + header_len;
  if (start > b.size()) return absl::DataLossError(".npy header truncated");
  const std::string header = b.substr(8 + hlen_bytes, header_len);
  if (header.find("'<f8'") == std::string::npos ||
      header.find("'fortran_order': False") == std::string::npos) {
    return absl::DataLossError(absl::StrCat("unsupported .npy array: ", header));
  }
  const size_t shape = header.find("'shape': (");
  if (shape == std::string::npos) return absl::DataLossError(".npy header without shape");
  const size_t close = header.find(')', shape);
  if (close == std::string::npos) return absl::DataLossError(".npy header: bad shape");
  // "(353,)" is 1-D; "(3, 4)" has a second dimension after the comma.
  const std::string dims = header.substr(shape + 10, close - shape - 10);
  const size_t comma = dims.find(',');
  if (comma == std::string::npos || comma == 0 ||
      dims.find_first_not_of(' ', comma + 1) != std::string::npos) {
    return absl::DataLossError(absl::StrCat(".npy array is not 1-D: (", dims, ")"));
  }
  const size_t n = std::strtoull(dims.c_str(), nullptr, 10);
  if (start + 8 * n > b.size()) return absl::DataLossError(".npy data truncated");
  std::vector<double> out(n);
  std::memcpy(out.data(), b.data() + start, 8 * n);  // x86-64 / ARM64 are little-endian
  return out;
}

absl::StatusOr<FlatJson> ParseFlatJson(const std::string& t) {
  FlatJson out;
  size_t pos = 0;
  SkipSpace(t, &pos);
  if (pos >= t.size() || t[pos] != '{') return absl::DataLossError("JSON: expected '{'");
  ++pos;
  for (;;) {
    SkipSpace(t, &pos);
    if (pos < t.size() && t[pos] == '}') break;
    if (pos >= t.size() || t[pos] != '"') return absl::DataLossError("JSON: expected a key");
    ASSIGN_OR_RETURN(const std::string key, ParseJsonString(t, &pos));
    SkipSpace(t, &pos);
    if (pos >= t.size() || t[pos] != ':') return absl::DataLossError("JSON: expected ':'");
    ++pos;
    SkipSpace(t, &pos);
    if (pos < t.size() && t[pos] == '"') {
      ASSIGN_OR_RETURN(out.strings[key], ParseJsonString(t, &pos));
    } else {
      const size_t end = t.find_first_of(",}", pos);
      if (end == std::string::npos) return absl::DataLossError("JSON: unterminated value");
      std::string token(t, pos, end - pos);
      while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) {
        token.pop_back();
      }
      double v = 0;
      if (token == "NaN") {
        v = std::numeric_limits<double>::quiet_NaN();
      } else if (token == "Infinity" || token == "-Infinity") {
        v = (token[0] == '-' ? -1 : 1) * std::numeric_limits<double>::infinity();
      } else {
        char* stop = nullptr;
        v = std::strtod(token.c_str(), &stop);
        if (token.empty() || *stop != '\0') {
          return absl::DataLossError(absl::StrCat("JSON: bad number '", token, "' for ", key));
        }
      }
      out.numbers[key] = v;
      pos = end;
    }
    SkipSpace(t, &pos);
    if (pos < t.size() && t[pos] == ',') {
      ++pos;
      continue;
    }
    if (pos < t.size() && t[pos] == '}') break;
    return absl::DataLossError("JSON: expected ',' or '}'");
  }
  return out;
}

absl::StatusOr<EvoResult> ReadEvoResult(const std::string& zip_path) {
  ASSIGN_OR_RETURN(const std::string bytes, datasets::ReadFileToString(zip_path));
  ASSIGN_OR_RETURN(auto entries, ReadZipEntries(bytes));
  EvoResult result;
  for (const char* name : {"info.json", "stats.json"}) {
    if (!entries.count(name)) {
      return absl::DataLossError(absl::StrCat(zip_path, ": no ", name));
    }
  }
  auto info = ParseFlatJson(entries["info.json"]);
  if (!info.ok())
    return absl::DataLossError(absl::StrCat(zip_path, ": info.json: ", info.status().message()));
  result.info = info->strings;
  auto stats = ParseFlatJson(entries["stats.json"]);
  if (!stats.ok())
    return absl::DataLossError(absl::StrCat(zip_path, ": stats.json: ", stats.status().message()));
  result.stats = stats->numbers;
  std::string array;
  if (entries.count("error_array.npy")) array = entries["error_array.npy"];
  if (entries.count("error_array.npz")) array = entries["error_array.npz"];
  if (!array.empty()) {
    if (array.compare(0, 2, "PK") == 0) {  // a real .npz: a zip of .npy files
      ASSIGN_OR_RETURN(auto inner, ReadZipEntries(array));
      if (inner.empty()) return absl::DataLossError(absl::StrCat(zip_path, ": empty .npz"));
      array = inner.count("error_array.npy") ? inner["error_array.npy"] : inner.begin()->second;
    }
    auto values = ParseNpyFloat64(array);
    if (!values.ok())
      return absl::DataLossError(
          absl::StrCat(zip_path, ": error_array: ", values.status().message()));
    result.error_array = *std::move(values);
  }
  return result;
}

}  // namespace signmap::trajectory_eval
