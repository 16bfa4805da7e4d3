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
#include "libs/semantic_map/store_rows.h"

namespace signmap::semantic_map::pg_internal {

// The helpers and row readers both stores share (store_rows.h).
using namespace store_internal;  // NOLINT: internal helpers

// One row of a pg::Result as a store_internal row view (store_rows.h).
struct PgRow {
  const pg::Result& result;
  int row;
  int64_t Int(int col) const { return result.Int(row, col); }
  double Double(int col) const { return result.Double(row, col); }
  std::string Text(int col) const { return result.Text(row, col); }
  std::string Blob(int col) const { return result.Bytes(row, col); }
};

// The page of id-keyed items (T has an `id`) in `result` (one page's query,
// store_rows.h Limit), each made by `read(const PgRow&)`.
template <typename T, typename ReadFn>
Page<T> ReadIdPage(const pg::Result& result, const PageRequest& page, absl::string_view scope,
                   ReadFn read) {
  std::vector<T> items;
  items.reserve(result.rows());
  for (int i = 0; i < result.rows(); ++i) items.push_back(read(PgRow{result, i}));
  return FinishPage(std::move(items), page, scope, [](const T& item) { return item.id; });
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
