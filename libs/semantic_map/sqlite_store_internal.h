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
#include "libs/common/status_macros.h"
#include "libs/semantic_map/map_types.h"
#include "libs/semantic_map/page_token.h"
#include "libs/semantic_map/sqlite_db.h"
#include "libs/semantic_map/store_rows.h"

namespace signmap::semantic_map::sqlite_internal {

// The helpers and row readers both stores share (store_rows.h).
using namespace store_internal;  // NOLINT: internal helpers

// A store_rows.h value sink that binds parameters 1, 2, … of `stmt` in the
// order the values are appended; id lists are packed into BLOBs.
class StmtValues {
 public:
  explicit StmtValues(sqlite::Stmt* stmt) : stmt_(stmt) {}
  StmtValues& Text(absl::string_view value) {
    stmt_->BindText(next_++, value);
    return *this;
  }
  StmtValues& Int(int64_t value) {
    stmt_->Bind(next_++, value);
    return *this;
  }
  StmtValues& Double(double value) {
    stmt_->Bind(next_++, value);
    return *this;
  }
  StmtValues& Bytes(absl::string_view value) {
    stmt_->BindBlob(next_++, value);
    return *this;
  }
  StmtValues& IntArray(const std::vector<int64_t>& values) {
    stmt_->BindBlob(next_++, sqlite::PackInt64s(values));
    return *this;
  }

 private:
  sqlite::Stmt* stmt_;
  int next_ = 1;
};

// Steps `stmt` (bound to one page's query, store_rows.h Limit) through its
// rows, makes an item of each with `read(const sqlite::Stmt&)`, and returns
// the page of id-keyed items (T has an `id`).
template <typename T, typename ReadFn>
absl::StatusOr<Page<T>> ReadIdPage(sqlite::Stmt* stmt, const PageRequest& page,
                                   absl::string_view scope, ReadFn read) {
  std::vector<T> items;
  while (true) {
    ASSIGN_OR_RETURN(const bool row, stmt->Step());
    if (!row) break;
    items.push_back(read(*stmt));
  }
  return FinishPage(std::move(items), page, scope, [](const T& item) { return item.id; });
}

// "(?, ?, …)" with `count` parameters, for one row of an INSERT.
inline std::string RowPlaceholders(int count) {
  std::string out = "(";
  for (int i = 0; i < count; ++i) out += i == 0 ? "?" : ", ?";
  return out + ")";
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
