// Opaque page tokens for keyset pagination, shared by MapStore
// implementations so that every engine issues the same tokens.
//
// A token encodes which list it belongs to (e.g. "maps", "landmarks/hotel-5f")
// and the key of the last item returned; the next page starts after that key.
// Keyset pagination stays correct while items are added or deleted between
// calls (nothing is skipped or repeated apart from deleted items).
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace signmap::semantic_map {

// Web-safe base64 of "<scope>\n<last_key>".
std::string EncodePageToken(absl::string_view scope, absl::string_view last_key);
std::string EncodePageToken(absl::string_view scope, int64_t last_key);

// The last key inside `token`. INVALID_ARGUMENT ("page_token: …") when the
// token is malformed or was issued for another scope.
absl::StatusOr<std::string> DecodePageToken(absl::string_view scope, absl::string_view token);
absl::StatusOr<int64_t> DecodeIntPageToken(absl::string_view scope, absl::string_view token);

}  // namespace signmap::semantic_map
