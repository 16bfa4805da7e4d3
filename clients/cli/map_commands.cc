#include "clients/cli/map_commands.h"

#include <filesystem>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "clients/cli/args.h"
#include "libs/semantic_map/exports.h"
#include "libs/semantic_map/map_store_factory.h"

namespace signmap::cli {
namespace {

namespace fs = std::filesystem;
namespace sm = semantic_map;

int UsageError(std::ostream& err, const std::string& cmd, const std::string& msg) {
  err << "signmap map " << cmd << ": " << msg << "\n\n" << MapUsage();
  return kExitUsage;
}

int Failure(std::ostream& err, const std::string& cmd, const absl::Status& s) {
  err << "signmap map " << cmd << ": " << s.message() << "\n";
  return kExitError;
}

const std::set<std::string>& Formats() {
  static const auto* kFormats = new std::set<std::string>{"pgm", "geojson", "tum", "pcd", "png"};
  return *kFormats;
}

int CmdExport(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  auto args = Args::Parse(argv, {"db", "map", "format", "out", "grid_version", "pixels_per_m"},
                          {"graph_only"});
  if (!args.ok()) return UsageError(err, "export", std::string(args.status().message()));
  std::string db, map_id, format, out_path;
  for (const auto& [name, value] :
       {std::pair{"db", &db}, {"map", &map_id}, {"format", &format}, {"out", &out_path}}) {
    auto v = args->Required(name);
    if (!v.ok()) return UsageError(err, "export", std::string(v.status().message()));
    *value = *v;
  }
  if (!Formats().count(format)) {
    return UsageError(
        err, "export",
        absl::StrCat("--format: expected pgm|geojson|tum|pcd|png, got \"", format, "\""));
  }
  auto grid_version = args->Integer("grid_version", 0);
  auto pixels_per_m = args->Double("pixels_per_m", 0.0);
  if (!grid_version.ok())
    return UsageError(err, "export", std::string(grid_version.status().message()));
  if (!pixels_per_m.ok())
    return UsageError(err, "export", std::string(pixels_per_m.status().message()));
  if (*grid_version < 0 || *pixels_per_m < 0) {
    return UsageError(err, "export", "--grid_version and --pixels_per_m must be >= 0");
  }
  if (args->Has("graph_only") && format != "geojson") {
    return UsageError(err, "export", "--graph_only applies to --format geojson");
  }
  // Opening a missing SQLite path would create an empty database.
  if (!sm::IsPostgresUrl(db) && !fs::exists(db)) {
    return Failure(err, "export", absl::NotFoundError(absl::StrCat("no database file ", db)));
  }
  absl::StatusOr<std::unique_ptr<sm::MapStore>> store = sm::OpenMapStore(db);
  if (!store.ok()) return Failure(err, "export", store.status());
  sm::SnapshotOptions snapshot_options;
  snapshot_options.grid_version = *grid_version;
  snapshot_options.load_points = format == "pcd";
  absl::StatusOr<sm::MapSnapshot> map = sm::LoadMapSnapshot(store->get(), map_id, snapshot_options);
  if (!map.ok()) return Failure(err, "export", map.status());

  absl::Status written;
  std::vector<std::string> files = {out_path};
  if (format == "pgm") {
    if (!map->grid) {
      return Failure(err, "export",
                     absl::FailedPreconditionError(absl::StrCat("map '", map_id, "' has no grid")));
    }
    const std::string yaml =
        absl::EndsWith(out_path, ".yaml") ? out_path : absl::StrCat(out_path, ".yaml");
    files = {yaml, fs::path(yaml).replace_extension(".pgm").string()};
    written = sm::WriteMapServerMap(*map->grid, yaml);
  } else if (format == "geojson") {
    sm::GeoJsonOptions options;
    options.include_landmarks = !args->Has("graph_only");
    written = sm::WriteGeoJson(*map, out_path, options);
  } else if (format == "tum") {
    written = sm::WriteTumKeyframes(map->keyframes, out_path);
  } else if (format == "pcd") {
    written = sm::WritePcd(map->points, out_path);
  } else {
    sm::MapImageOptions options;
    options.pixels_per_m = *pixels_per_m;
    written = sm::WriteMapPng(*map, out_path, options);
  }
  if (!written.ok()) return Failure(err, "export", written);
  for (const std::string& f : files) out << f << "\n";
  return kExitOk;
}

}  // namespace

std::string MapUsage() {
  return "signmap map commands (read the store directly; no service needed):\n"
         "  export --db PATH_OR_URL --map MAP --format pgm|geojson|tum|pcd|png --out "
         "FILE_OR_PREFIX\n"
         "         [--grid_version N] [--graph_only] [--pixels_per_m X]\n"
         "      pgm: map_server PGM+YAML of the occupancy grid (--out is a prefix or the .yaml)\n"
         "      geojson: landmarks, graph nodes and edges (--graph_only: a Nav2 route graph)\n"
         "      tum: keyframe trajectory; pcd: map points (ASCII PCD v0.7)\n"
         "      png: picture with grid, trajectory, graph and landmark labels\n"
         "      --db: an SQLite file or postgresql://user@host:port/db. Prints the files "
         "written.\n";
}

int RunMap(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty()) {
    err << "signmap map: missing command\n\n" << MapUsage();
    return kExitUsage;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "export") return CmdExport(rest, out, err);
  if (args[0] == "help" || args[0] == "--help") {
    out << MapUsage();
    return kExitOk;
  }
  err << "signmap map: unknown command \"" << args[0] << "\"\n\n" << MapUsage();
  return kExitUsage;
}

}  // namespace signmap::cli
