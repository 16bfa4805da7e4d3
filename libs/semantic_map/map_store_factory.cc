#include "libs/semantic_map/map_store_factory.h"

#include "absl/strings/match.h"
#include "libs/semantic_map/postgres_map_store.h"
#include "libs/semantic_map/sqlite_map_store.h"

namespace signmap::semantic_map {

bool IsPostgresUrl(absl::string_view url_or_path) {
  return absl::StartsWith(url_or_path, "postgresql://") ||
         absl::StartsWith(url_or_path, "postgres://");
}

absl::StatusOr<std::unique_ptr<MapStore>> OpenMapStore(const std::string& url_or_path,
                                                       const OpenMapStoreOptions& options) {
  if (url_or_path.empty()) return absl::InvalidArgumentError("database: empty path or URL");
  if (IsPostgresUrl(url_or_path)) {
    PostgresMapStoreOptions pg;
    pg.url = url_or_path;
    absl::StatusOr<std::unique_ptr<PostgresMapStore>> store = PostgresMapStore::Open(pg);
    if (!store.ok()) return store.status();
    return std::unique_ptr<MapStore>(std::move(*store));
  }
  SqliteMapStoreOptions sqlite;
  sqlite.path = url_or_path;
  sqlite.check_integrity = options.check_integrity;
  absl::StatusOr<std::unique_ptr<SqliteMapStore>> store = SqliteMapStore::Open(sqlite);
  if (!store.ok()) return store.status();
  return std::unique_ptr<MapStore>(std::move(*store));
}

}  // namespace signmap::semantic_map
