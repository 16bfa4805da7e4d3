#include "libs/semantic_map/page_token.h"

#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace signmap::semantic_map {

std::string EncodePageToken(absl::string_view scope, absl::string_view last_key) {
  return absl::WebSafeBase64Escape(absl::StrCat(scope, "\n", last_key));
}

std::string EncodePageToken(absl::string_view scope, int64_t last_key) {
  return EncodePageToken(scope, absl::StrCat(last_key));
}

absl::StatusOr<std::string> DecodePageToken(absl::string_view scope, absl::string_view token) {
  std::string plain;
  if (!absl::WebSafeBase64Unescape(token, &plain)) {
    return absl::InvalidArgumentError("page_token: malformed");
  }
  const size_t newline = plain.find('\n');
  if (newline == std::string::npos || absl::string_view(plain).substr(0, newline) != scope) {
    return absl::InvalidArgumentError("page_token: not issued for this list");
  }
  return plain.substr(newline + 1);
}

absl::StatusOr<int64_t> DecodeIntPageToken(absl::string_view scope, absl::string_view token) {
  absl::StatusOr<std::string> key = DecodePageToken(scope, token);
  if (!key.ok()) return key.status();
  int64_t value = 0;
  if (!absl::SimpleAtoi(*key, &value)) return absl::InvalidArgumentError("page_token: malformed");
  return value;
}

}  // namespace signmap::semantic_map
