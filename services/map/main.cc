// signmap-map-service — serves signmap.v1.MapService over a SQLite file or,
// for several replicas, a PostgreSQL database.
//
//   signmap-map-service --db_path /var/lib/signmap/map.db --listen_address 0.0.0.0:50053
//   signmap-map-service --db_url postgresql://signmap@db:5432/signmap
//
// --db_url, when set, wins over --db_path. Every flag has an environment
// mirror (SIGNMAP_DB_URL, SIGNMAP_DB_PATH, SIGNMAP_LISTEN_ADDRESS,
// …; see --help). SIGTERM/SIGINT shut down gracefully. Exit codes: 0 after a
// clean shutdown, 1 for bad flags, 2 when the database cannot be opened
// (including a failed integrity check), 3 when the server cannot start.
#include <algorithm>
#include <memory>
#include <optional>
#include <string>

#include "absl/strings/str_cat.h"
#include "libs/semantic_map/map_store_factory.h"
#include "libs/semantic_map/postgres_map_store.h"
#include "libs/semantic_map/semantic_map.h"
#include "libs/semantic_map/sqlite_map_store.h"
#include "services/map/map_service.h"
#include "services/runtime/flags.h"
#include "services/runtime/json_logger.h"
#include "services/runtime/serve.h"
#include "services/runtime/server_options.h"
#include "services/runtime/service_host.h"

namespace {

// The URL with any password replaced by "***", for logs.
std::string RedactUrl(const std::string& url) {
  const size_t scheme = url.find("://");
  const size_t at = url.find('@');
  if (scheme == std::string::npos || at == std::string::npos) return url;
  const size_t colon = url.find(':', scheme + 3);
  if (colon == std::string::npos || colon > at) return url;
  return url.substr(0, colon + 1) + "***" + url.substr(at);
}

}  // namespace

int main(int argc, char** argv) {
  namespace rt = signmap::runtime;
  namespace sm = signmap::semantic_map;

  rt::ServerOptions server;
  server.listen_address = "0.0.0.0:50053";
  sm::SqliteMapStoreOptions store_options;
  store_options.path = "signmap-map.db";
  std::string db_url;
  sm::SemanticMapOptions map_options;
  std::string port_file;
  int64_t max_keyframe_page_bytes =
      static_cast<int64_t>(signmap::map_service::MapServiceOptions{}.max_keyframe_page_bytes);

  rt::FlagSet flags(
      "signmap-map-service",
      "The semantic map: text landmarks, search, topology, grids (SQLite or PostgreSQL).");
  rt::RegisterServerFlags(&flags, &server);
  flags.AddString("db_path", &store_options.path, "SQLite database file (created if missing).");
  flags.AddString("db_url", &db_url,
                  "PostgreSQL URL (postgresql://user@host:port/db); wins over --db_path. "
                  "Put the password in ~/.pgpass or PGPASSWORD.");
  flags.AddBool("check_integrity", &store_options.check_integrity,
                "Run PRAGMA integrity_check at start; refuse a corrupt file.");
  flags.AddInt("max_batch_size", &map_options.max_batch_size, "Most items per batch write.");
  flags.AddDouble("merge_radius_m", &map_options.merge.radius_m,
                  "Observations closer than this may merge [m] (paper 001: 0.5).");
  flags.AddInt("merge_min_score", &map_options.merge.min_score,
               "Least alignment score for a merge (paper 001: 4).");
  flags.AddInt("merge_end_gap_score", &map_options.merge.alignment.end_gap_score,
               "Score per end-gap character: 0 = paper 001's text (partial reads merge), "
               "-2 = its footnote 5.");
  flags.AddString("port_file", &port_file, "If set, the bound gRPC port is written here.");
  flags.AddInt64("max_keyframe_page_bytes", &max_keyframe_page_bytes,
                 "ListKeyframes pages end before passing this encoded size [bytes] (at least "
                 "one keyframe each); the default 3 MiB fits gRPC's default 4 MiB limit.");
  if (std::optional<int> exit_code =
          rt::ParseCommandLine(&flags, "signmap-map-service", argc, argv)) {
    return *exit_code;
  }

  rt::JsonLogger log("map");
  if (absl::Status s = map_options.Validate(); !s.ok()) {
    log.Error("invalid options", {{"error", std::string(s.message())}});
    return 1;
  }
  const bool postgres = !db_url.empty();
  const std::string db_target = postgres ? RedactUrl(db_url) : store_options.path;
  if (postgres && !sm::IsPostgresUrl(db_url)) {
    log.Error("invalid options", {{"error", "--db_url must start with postgresql://"}});
    return 1;
  }
  sm::OpenMapStoreOptions open_options;
  open_options.check_integrity = store_options.check_integrity;
  absl::StatusOr<std::unique_ptr<sm::MapStore>> store =
      sm::OpenMapStore(postgres ? db_url : store_options.path, open_options);
  if (!store.ok()) {
    log.Error("cannot open the database",
              {{"db", db_target}, {"error", store.status().ToString()}});
    return 2;
  }
  absl::StatusOr<std::unique_ptr<sm::SemanticMap>> map =
      sm::SemanticMap::Create(store->get(), map_options);
  if (!map.ok()) {
    log.Error("invalid options", {{"error", map.status().ToString()}});
    return 1;
  }
  signmap::map_service::MapServiceOptions service_options;
  service_options.max_keyframe_page_bytes =
      static_cast<size_t>(std::max<int64_t>(0, max_keyframe_page_bytes));
  if (absl::Status s = service_options.Validate(); !s.ok()) {
    log.Error("invalid options", {{"error", std::string(s.message())}});
    return 1;
  }
  signmap::map_service::MapServiceImpl service(map->get(), service_options);

  // Logged before ServiceHost::Start() (which then logs "serving" with the
  // bound port), so apply --log_level now; Start() rejects a bad value.
  if (absl::StatusOr<rt::LogLevel> level = rt::ParseLogLevel(server.log_level); level.ok()) {
    log.set_min_level(*level);
  }
  log.Info("map database open",
           {{"db", db_target},
            {"engine", postgres ? "postgresql" : "sqlite"},
            {"schema_version", absl::StrCat(postgres ? sm::PostgresMapStore::SchemaVersion()
                                                     : sm::SqliteMapStore::SchemaVersion())}});
  rt::ServiceHost host(server, &log);
  host.AddService(&service, signmap::v1::MapService::service_full_name());
  return rt::ServeUntilSignal(&host, port_file, &log);
}
