// Internal helpers shared by the PostgresMapStore translation units. Not a
// public API: include only from postgres_map_store*.cc.
#pragma once

#include <algorithm>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "libs/common/status_macros.h"
#include "libs/semantic_map/map_types.h"
#include "libs/semantic_map/page_token.h"
#include "libs/semantic_map/pg_conn.h"

namespace signmap::semantic_map::pg_internal {

// Times are stored as Unix microseconds (BIGINT), as in SQLite.
inline int64_t Micros(absl::Time t) { return absl::ToUnixMicros(t); }
inline absl::Time FromMicros(int64_t us) { return absl::FromUnixMicros(us); }

inline absl::Status NotFound(absl::string_view map_id) {
  return absl::NotFoundError(absl::StrCat("map '", map_id, "' not found"));
}

// Rows per page + 1 probe row telling whether another page follows.
inline int64_t Limit(const PageRequest& page) { return std::max(1, page.page_size) + 1; }

// Trims the probe row and sets the next token from the last item's key.
template <typename T, typename KeyFn>
Page<T> FinishPage(std::vector<T> items, const PageRequest& page, absl::string_view scope,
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

// Runs "<head> VALUES (…), (…) <tail>" for rows [0, n) in chunks that stay
// far below PostgreSQL's 65,535 parameters per statement: one round trip per
// chunk instead of per row. `bind(i, params)` appends row i's `cols`
// parameters; `on_result` (may be null) sees each chunk's result.
template <typename BindFn>
absl::Status InsertRows(pg::Conn* conn, absl::string_view head, int cols, size_t n,
                        absl::string_view tail, absl::string_view what, BindFn bind,
                        const std::function<void(const pg::Result&)>& on_result = nullptr) {
  const size_t chunk = std::max<size_t>(1, 16000 / static_cast<size_t>(cols));
  for (size_t begin = 0; begin < n; begin += chunk) {
    const size_t end = std::min(n, begin + chunk);
    pg::Params params;
    for (size_t i = begin; i < end; ++i) bind(i, params);
    const std::string sql = absl::StrCat(
        head, " VALUES ", pg::ValuesPlaceholders(static_cast<int>(end - begin), cols), " ", tail);
    ASSIGN_OR_RETURN(pg::Result result, conn->Exec(sql, params, what));
    if (on_result) on_result(result);
  }
  return absl::OkStatus();
}

}  // namespace signmap::semantic_map::pg_internal
