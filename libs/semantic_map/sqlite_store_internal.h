// Internal helpers shared by the SqliteMapStore translation units. Not a
// public API: include only from sqlite_map_store*.cc.
#pragma once

#include <algorithm>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "libs/semantic_map/map_types.h"
#include "libs/semantic_map/page_token.h"

namespace signmap::semantic_map::sqlite_internal {

// Times are stored as Unix microseconds.
inline int64_t Micros(absl::Time t) { return absl::ToUnixMicros(t); }
inline absl::Time FromMicros(int64_t us) { return absl::FromUnixMicros(us); }

inline absl::Status NotFound(absl::string_view map_id) {
  return absl::NotFoundError(absl::StrCat("map '", map_id, "' not found"));
}

// Rows per page + 1 probe row telling whether another page follows.
inline int64_t Limit(const PageRequest& page) { return std::max(1, page.page_size) + 1; }

// Trims the probe row and sets the next token from the last item's key.
template <typename T, typename KeyFn>
inline Page<T> FinishPage(std::vector<T> items, const PageRequest& page, absl::string_view scope,
                          KeyFn key) {
  Page<T> out;
  const size_t size = static_cast<size_t>(std::max(1, page.page_size));
  if (items.size() > size) {
    items.resize(size);
    out.next_page_token = EncodePageToken(scope, key(items.back()));
  }
  out.items = std::move(items);
  return out;
}

inline std::string PackBow(const std::vector<std::pair<uint32_t, double>>& bow) {
  std::string out(bow.size() * 12, '\0');
  for (size_t i = 0; i < bow.size(); ++i) {
    std::memcpy(&out[12 * i], &bow[i].first, 4);
    std::memcpy(&out[12 * i + 4], &bow[i].second, 8);
  }
  return out;
}

inline std::vector<std::pair<uint32_t, double>> UnpackBow(absl::string_view blob) {
  std::vector<std::pair<uint32_t, double>> out(blob.size() / 12);
  for (size_t i = 0; i < out.size(); ++i) {
    std::memcpy(&out[i].first, &blob[12 * i], 4);
    std::memcpy(&out[i].second, &blob[12 * i + 4], 8);
  }
  return out;
}

}  // namespace signmap::semantic_map::sqlite_internal
