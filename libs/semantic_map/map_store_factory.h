// OpenMapStore — picks the MapStore engine from one string, so binaries and
// tools take a single `--db` / `--db_url` / `--db_path` value:
//
//   "postgresql://user@host:5432/signmap"  → PostgresMapStore (also "postgres://")
//   "/var/lib/signmap/map.db", "map.db"    → SqliteMapStore (a file path)
//
// Thread safety: the returned store is thread-safe (see each engine).
#pragma once

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "libs/semantic_map/map_store.h"

namespace signmap::semantic_map {

// True for "postgresql://…" and "postgres://…" (libpq's URI prefixes).
bool IsPostgresUrl(absl::string_view url_or_path);

struct OpenMapStoreOptions {
  // SQLite only: run PRAGMA integrity_check at open.
  bool check_integrity = true;
};

// Opens (creating and migrating as needed) the store named by `url_or_path`.
// Errors: those of SqliteMapStore::Open or PostgresMapStore::Open;
// INVALID_ARGUMENT for an empty string.
absl::StatusOr<std::unique_ptr<MapStore>> OpenMapStore(const std::string& url_or_path,
                                                       const OpenMapStoreOptions& options = {});

}  // namespace signmap::semantic_map
